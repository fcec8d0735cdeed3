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

/// The uncertainty of a least-squares Fourier fit's coefficients: the residual standard
/// deviation `sigma = sqrt(RSS / (N - p))` and the Cholesky factor `L` of the normal matrix
/// `AᵀA = L Lᵀ` (`A` the design matrix: 1, cos k w t, sin k w t), so that the coefficients'
/// covariance is `sigma^2 (AᵀA)^-1` (the Gauss-Markov estimate, e.g. Press et al., *Numerical
/// Recipes*, 3rd ed., 15.4) and `delta = sigma L^-T z`, `z` standard normal, is a draw of their
/// error. Coefficients in the order mean, cos 1, sin 1, cos 2, ...
#[derive(Debug, Clone)]
pub struct FitUncertainty {
    /// Residual standard deviation, in the channel's unit.
    pub sigma: f64,
    /// Cholesky factor of the normal matrix (`None`: singular, no uncertainty drawn).
    pub normal_cholesky: Option<DMatrix<f64>>,
}

impl FitUncertainty {
    /// A draw of the coefficients' error from standard normal `z` (one per coefficient).
    pub fn draw(&self, z: &[f64]) -> Option<Vec<f64>> {
        let l = self.normal_cholesky.as_ref()?;
        let rhs = DVector::from_iterator(z.len(), z.iter().map(|v| v * self.sigma));
        l.transpose()
            .solve_upper_triangular(&rhs)
            .map(|d| d.iter().copied().collect())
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
    let uncertainty = FitUncertainty {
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
