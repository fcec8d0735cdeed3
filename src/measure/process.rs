//! Processing of measured series: the wingbeat cycles, phase averages with their spread, and
//! Fourier fits of the kinematics (smooth q, q', q'' for inverse dynamics: derivatives of noisy
//! video data need a fit, not finite differences; PHYSICS.md section 6).

use crate::kinematics::Motion;
use nalgebra::{DMatrix, DVector};

/// Why a series cannot be processed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProcessError {
    /// Fewer than one full wingbeat.
    #[error("the series holds {found:.2} wingbeats; at least one full wingbeat is needed")]
    TooShort {
        /// Wingbeats found.
        found: f64,
    },
    /// The signal never crosses its mean upwards twice.
    #[error("no wingbeat found: the signal does not cross its mean upwards twice")]
    NoCycle,
}

/// The wingbeats of a series: the times its signal crosses its mean upwards.
#[derive(Debug, Clone, PartialEq)]
pub struct Cycles {
    /// Upward mean-crossing times, s (linearly interpolated), at least two.
    pub starts: Vec<f64>,
    /// Mean period over the complete wingbeats, s (first to last crossing over their count: the
    /// crossing jitter divides by the whole span, not by one wingbeat).
    pub period: f64,
}

impl Cycles {
    /// Finds the wingbeats from a periodic signal (the flapping angle): upward crossings of its
    /// mean, at least half a median spacing apart (so that noise near a crossing does not count).
    pub fn detect(t: &[f64], y: &[f64]) -> Result<Self, ProcessError> {
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let mut raw = Vec::new();
        for k in 1..y.len() {
            let (a, b) = (y[k - 1] - mean, y[k] - mean);
            if a < 0.0 && b >= 0.0 {
                raw.push(t[k - 1] + (t[k] - t[k - 1]) * (-a) / (b - a));
            }
        }
        if raw.len() < 2 {
            return Err(ProcessError::NoCycle);
        }
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let guess = median(raw.windows(2).map(|w| w[1] - w[0]).collect());
        let mut starts = vec![raw[0]];
        for &c in &raw[1..] {
            if c - starts[starts.len() - 1] > 0.5 * guess {
                starts.push(c);
            }
        }
        if starts.len() < 2 {
            let span = t[t.len() - 1] - t[0];
            return Err(ProcessError::TooShort {
                found: span / guess,
            });
        }
        let period = (starts[starts.len() - 1] - starts[0]) / (starts.len() - 1) as f64;
        Ok(Self { starts, period })
    }

    /// Phase in [0, 1) of time `t` within its wingbeat (`None` outside the complete ones).
    pub fn phase(&self, t: f64) -> Option<f64> {
        let k = self.starts.windows(2).position(|w| t >= w[0] && t < w[1])?;
        Some((t - self.starts[k]) / (self.starts[k + 1] - self.starts[k]))
    }

    /// Number of complete wingbeats.
    pub fn count(&self) -> usize {
        self.starts.len() - 1
    }
}

/// Mean, standard deviation and count of the samples in each of `bins` phase bins.
pub fn phase_average(cycles: &Cycles, t: &[f64], y: &[f64], bins: usize) -> Vec<(f64, f64, usize)> {
    let mut acc = vec![(0.0, 0.0, 0usize); bins];
    for (&ti, &yi) in t.iter().zip(y) {
        if let Some(p) = cycles.phase(ti) {
            let b = ((p * bins as f64) as usize).min(bins - 1);
            acc[b].0 += yi;
            acc[b].1 += yi * yi;
            acc[b].2 += 1;
        }
    }
    acc.into_iter()
        .map(|(s, s2, n)| {
            if n == 0 {
                (f64::NAN, f64::NAN, 0)
            } else {
                let m = s / n as f64;
                (m, (s2 / n as f64 - m * m).max(0.0).sqrt(), n)
            }
        })
        .collect()
}

/// Least-squares Fourier series of order `order` at fundamental `frequency_hz`, as a
/// [`Motion`] (value, rate and acceleration analytic), in the same units as `y`.
pub fn fourier_fit(t: &[f64], y: &[f64], frequency_hz: f64, order: usize) -> Motion {
    fourier_fit_with_uncertainty(t, y, frequency_hz, order).0
}

/// The uncertainty of a fitted motion's coefficients, as the fit's residual standard deviation
/// `sigma` and what turns standard normal draws into the coefficients' error.
///
/// A least-squares Fourier fit: the coefficients' covariance is `sigma^2 (AᵀA)^-1` with
/// `sigma = sqrt(RSS / (N - p))` and `A` the design matrix (1, cos k w t, sin k w t), so that
/// with the Cholesky factor `AᵀA = L Lᵀ`, `delta = sigma L^-T z`, `z` standard normal (one per
/// coefficient), is a draw of their error (the Gauss-Markov estimate, e.g. Press et al.,
/// *Numerical Recipes*, 3rd ed., 15.4). Coefficients in the order mean, cos 1, sin 1, cos 2, ...
///
/// A smoothing spline ([`super::smoothing`]): the fit is linear in the samples, so the error of
/// its coefficients is the fit of the noise itself, `sigma z` with one standard normal per
/// sample.
#[derive(Debug, Clone)]
pub enum FitUncertainty {
    /// Of a least-squares Fourier series.
    Fourier {
        /// Residual standard deviation, in the channel's unit.
        sigma: f64,
        /// Cholesky factor of the normal matrix (`None`: singular, no uncertainty drawn).
        normal_cholesky: Option<DMatrix<f64>>,
    },
    /// Of a smoothing spline.
    Smoothing {
        /// Residual standard deviation, in the channel's unit.
        sigma: f64,
        /// The fit's linear map from sample noise to coefficient error.
        smoother: super::smoothing::Smoother,
    },
}

impl FitUncertainty {
    /// The residual standard deviation, in the channel's unit.
    pub fn sigma(&self) -> f64 {
        match self {
            FitUncertainty::Fourier { sigma, .. } | FitUncertainty::Smoothing { sigma, .. } => {
                *sigma
            }
        }
    }

    /// How many standard normals one draw takes.
    pub fn normals(&self) -> usize {
        match self {
            FitUncertainty::Fourier {
                normal_cholesky, ..
            } => normal_cholesky.as_ref().map_or(0, |l| l.nrows()),
            FitUncertainty::Smoothing { smoother, .. } => smoother.samples(),
        }
    }

    /// A draw of the coefficients' error from standard normals `z` ([`Self::normals`] of them).
    pub fn draw(&self, z: &[f64]) -> Option<Vec<f64>> {
        match self {
            FitUncertainty::Fourier {
                sigma,
                normal_cholesky,
            } => {
                let l = normal_cholesky.as_ref()?;
                let rhs = DVector::from_iterator(z.len(), z.iter().map(|v| v * sigma));
                l.transpose()
                    .solve_upper_triangular(&rhs)
                    .map(|d| d.iter().copied().collect())
            }
            FitUncertainty::Smoothing { sigma, smoother } => {
                Some(smoother.coefficient_error(*sigma, z))
            }
        }
    }
}

/// How measured kinematics are fitted to drive the model.
///
/// The smoothing spline is the default because it is the better driver of a model on every rig
/// measured (issue 19; tools/tethered_rig.py's butterfly, 125 frames/s, 0.5 deg of marker noise,
/// no force noise, so that the error is the kinematics' alone): the true model's normalised
/// errors (lift, drag, moment) were 0.015 / 0.056 / 0.033 driven by the spline and 0.19 / 0.56 /
/// 0.46 driven by the order-8 Fourier series, with identical wingbeats and with 3 %
/// wingbeat-to-wingbeat variation alike. A Fourier series of order 8 leaves the noise in its
/// eighth harmonic, whose acceleration is 64 times the fundamental's, and the inertial forces
/// of the inverse dynamics follow the accelerations; cross-validation of the angle itself
/// prefers the Fourier series on identical wingbeats (it fits the angle better), which is why
/// the choice is not made by it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FitMethod {
    /// A penalised smoothing spline that follows each wingbeat ([`super::smoothing`]), its
    /// smoothing chosen by generalised cross-validation (the default).
    #[default]
    Spline,
    /// A periodic Fourier series of the found wingbeat frequency (`[fit] fourier_order`).
    Fourier,
}

/// A fitted coordinate: the motion, its uncertainty, and what was chosen.
#[derive(Debug, Clone)]
pub struct KinematicsFit {
    /// The fitted motion.
    pub motion: Motion,
    /// Its coefficients' uncertainty.
    pub uncertainty: FitUncertainty,
    /// The method used (a series of fewer than 4 samples is fitted by the Fourier series).
    pub method: FitMethod,
    /// Effective number of parameters (the hat matrix's trace).
    pub effective_dof: f64,
    /// Generalised cross-validation score, `n RSS / (n - dof)^2`, in the channel's unit squared.
    pub gcv: f64,
}

/// Knots of the smoothing spline per wingbeat, at most (and never closer than 1.5 samples).
pub const SPLINE_KNOTS_PER_WINGBEAT: f64 = 20.0;

/// Fits one measured coordinate `y(t)` by `method`, `frequency_hz` the wingbeat frequency and
/// `order` the Fourier series' order. The spline's knots are `T / 20` apart, or 1.5 median
/// sample intervals where the video is slower.
pub fn fit_kinematics(
    t: &[f64],
    y: &[f64],
    frequency_hz: f64,
    order: usize,
    method: FitMethod,
) -> KinematicsFit {
    let n = t.len() as f64;
    let fourier = || {
        let (motion, uncertainty) = fourier_fit_with_uncertainty(t, y, frequency_hz, order);
        let p = (1 + 2 * order) as f64;
        let rss = uncertainty.sigma().powi(2) * (n - p).max(1.0);
        KinematicsFit {
            motion,
            uncertainty,
            method: FitMethod::Fourier,
            effective_dof: p,
            gcv: n * rss / (n - p).max(1.0).powi(2),
        }
    };
    let spline = || {
        let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        steps.sort_by(f64::total_cmp);
        let dt = steps[steps.len() / 2];
        let spacing = (1.0 / (frequency_hz * SPLINE_KNOTS_PER_WINGBEAT)).max(1.5 * dt);
        let fit = super::smoothing::smoothing_spline(t, y, spacing);
        KinematicsFit {
            motion: Motion::BSpline(fit.curve),
            uncertainty: FitUncertainty::Smoothing {
                sigma: fit.sigma,
                smoother: fit.smoother,
            },
            method: FitMethod::Spline,
            effective_dof: fit.effective_dof,
            gcv: fit.gcv,
        }
    };
    match method {
        FitMethod::Spline if t.len() >= 4 => spline(),
        _ => fourier(),
    }
}

/// [`fourier_fit`] and its [`FitUncertainty`].
pub fn fourier_fit_with_uncertainty(
    t: &[f64],
    y: &[f64],
    frequency_hz: f64,
    order: usize,
) -> (Motion, FitUncertainty) {
    let omega = 2.0 * std::f64::consts::PI * frequency_hz;
    let cols = 1 + 2 * order;
    let mut a = DMatrix::<f64>::zeros(t.len(), cols);
    for (i, &ti) in t.iter().enumerate() {
        a[(i, 0)] = 1.0;
        for k in 1..=order {
            let (s, c) = (k as f64 * omega * ti).sin_cos();
            a[(i, 2 * k - 1)] = c;
            a[(i, 2 * k)] = s;
        }
    }
    let b = DVector::from_column_slice(y);
    let x = a
        .clone()
        .svd(true, true)
        .solve(&b, 1e-12)
        .unwrap_or_else(|_| DVector::zeros(cols));
    let rss = (&a * &x - &b).norm_squared();
    let dof = t.len().saturating_sub(cols).max(1) as f64;
    let uncertainty = FitUncertainty::Fourier {
        sigma: (rss / dof).sqrt(),
        normal_cholesky: (a.transpose() * &a).cholesky().map(|c| c.l()),
    };
    (
        Motion::Fourier {
            mean: x[0],
            cos: (1..=order).map(|k| x[2 * k - 1]).collect(),
            sin: (1..=order).map(|k| x[2 * k]).collect(),
            omega,
        },
        uncertainty,
    )
}
