//! The markers' motion in time (seed 001, section 2.4): the flapping period from the flap angle,
//! the phase origin at its maximum (the seed's t/T = 0, the start of the downstroke), and a
//! Fourier series of the seed's order (8) fitted to every marker coordinate by least squares,
//! so that positions, velocities and accelerations are analytic (PHYSICS.md section 6:
//! derivatives of tracked markers need a fit, not finite differences).

use super::markers::MarkerTracks;
use crate::kinematics::Motion;
use crate::measure::process::{Cycles, FitUncertainty, ProcessError, fourier_fit_with_uncertainty};
use glam::DVec3;
use nalgebra::{DMatrix, DVector};

/// Why the markers' motion cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// No flapping period in the flap angle.
    #[error("{file}: the flap angle gives no period: {source}")]
    NoPeriod {
        /// The markers file.
        file: String,
        /// Why.
        source: ProcessError,
    },
    /// Too few samples of a marker for the series.
    #[error(
        "{file}: marker `{marker}` is seen on {seen} rows; its order-{order} Fourier fit needs at least {needed}"
    )]
    TooFewSamples {
        /// The markers file.
        file: String,
        /// The marker.
        marker: String,
        /// Rows where it is seen.
        seen: usize,
        /// The series' order.
        order: usize,
        /// Rows needed (`2 order + 2`).
        needed: usize,
    },
    /// A marker is seen over less than one cycle.
    #[error(
        "{file}: marker `{marker}` is seen over {cycles:.2} cycles; a periodic fit needs at least one"
    )]
    ShortSpan {
        /// The markers file.
        file: String,
        /// The marker.
        marker: String,
        /// Cycles between its first and last sighting.
        cycles: f64,
    },
}

/// The stroke: period, phase origin and the fitted flap angle.
#[derive(Debug, Clone)]
pub struct Stroke {
    /// The flapping period, s.
    pub period_s: f64,
    /// The time of the flap angle's maximum (t/T = 0), s, in the markers file's clock.
    pub origin_s: f64,
    /// The fitted flap angle, rad, in the file's clock.
    pub flap: Motion,
    /// RMS residual of the flap angle's fit, rad.
    pub flap_residual_rad: f64,
}

impl Stroke {
    /// The file's time at phase `phase` (cycles after the origin).
    pub fn time_at(&self, phase: f64) -> f64 {
        self.origin_s + phase * self.period_s
    }
}

/// RMS residual of a least-squares Fourier series at `frequency_hz`.
fn residual(t: &[f64], y: &[f64], frequency_hz: f64, order: usize) -> (Motion, f64) {
    let (motion, _) = fourier_fit_with_uncertainty(t, y, frequency_hz, order);
    let rss: f64 = t
        .iter()
        .zip(y)
        .map(|(&t, &y)| (motion.sample(t).value - y).powi(2))
        .sum();
    (motion, (rss / t.len() as f64).sqrt())
}

/// The stroke from the flap angle: the period first from its upward mean crossings
/// ([`Cycles::detect`]), then refined to the frequency whose order-`order` Fourier series fits
/// the flap angle best (golden-section search within `+-0.2 / (record length x order)` of the
/// first estimate, the width of the residual's valley), then to round-off by bisection on the
/// residual's slope; the origin at the fitted angle's
/// maximum in the first cycle (sampled at 1000 points, then Newton on the rate).
pub fn stroke(tracks: &MarkerTracks, order: usize) -> Result<Stroke, FitError> {
    let t = &tracks.t;
    let cycles = Cycles::detect(t, &tracks.flap).map_err(|source| FitError::NoPeriod {
        file: tracks.path.display().to_string(),
        source,
    })?;
    let f0 = 1.0 / cycles.period;
    let span = t[t.len() - 1] - t[0];
    let half_width = 0.2 / (span * order as f64);
    let (mut a, mut b) = (f0 - half_width, f0 + half_width);
    let golden = (5f64.sqrt() - 1.0) / 2.0;
    let score = |f: f64| residual(t, &tracks.flap, f, order).1;
    let (mut c, mut d) = (b - golden * (b - a), a + golden * (b - a));
    let (mut fc, mut fd) = (score(c), score(d));
    for _ in 0..40 {
        if fc < fd {
            b = d;
            (d, fd) = (c, fc);
            c = b - golden * (b - a);
            fc = score(c);
        } else {
            a = c;
            (c, fc) = (d, fd);
            d = a + golden * (b - a);
            fd = score(d);
        }
    }
    let mut frequency = 0.5 * (a + b);
    // Then the residual's slope to round-off: at the best coefficients dRSS/df is the partial
    // derivative alone (the envelope theorem), and the series depends on f through 2 pi f t,
    // so dRSS/df = (2 / f) sum_i r_i t_i y'(t_i), r the residual; bisection on its sign.
    let slope = |f: f64| {
        let (motion, _) = fourier_fit_with_uncertainty(t, &tracks.flap, f, order);
        t.iter()
            .zip(&tracks.flap)
            .map(|(&ti, &y)| {
                let s = motion.sample(ti);
                (s.value - y) * ti * s.rate
            })
            .sum::<f64>()
    };
    let (mut lo, mut hi) = (
        frequency - 4.0 * (b - a) - 1e-9 * f0,
        frequency + 4.0 * (b - a) + 1e-9 * f0,
    );
    let (s_lo, s_hi) = (slope(lo), slope(hi));
    if s_lo < 0.0 && s_hi > 0.0 {
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if slope(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        frequency = 0.5 * (lo + hi);
    }
    let (flap, flap_residual_rad) = residual(t, &tracks.flap, frequency, order);
    let period_s = 1.0 / frequency;
    let samples = 1000;
    let mut origin = t[0];
    let mut best = f64::NEG_INFINITY;
    for k in 0..samples {
        let tk = t[0] + period_s * k as f64 / samples as f64;
        let v = flap.sample(tk).value;
        if v > best {
            best = v;
            origin = tk;
        }
    }
    for _ in 0..8 {
        let s = flap.sample(origin);
        if s.accel < 0.0 {
            origin -= s.rate / s.accel;
        }
    }
    Ok(Stroke {
        period_s,
        origin_s: origin,
        flap,
        flap_residual_rad,
    })
}

/// One marker's fitted motion: a Fourier series per coordinate.
#[derive(Debug, Clone)]
pub struct MarkerMotion {
    /// x, y, z, m, in the file's clock.
    pub coordinates: [Motion; 3],
    /// RMS distance of the tracked positions from the fit, m.
    pub residual_m: f64,
    /// Residual standard deviation of each coordinate's fit, m (`sqrt(RSS / (N - p))`).
    pub sigma_m: [f64; 3],
    /// Cholesky factor `L` of the fit's normal matrix `AᵀA = L Lᵀ` (the three coordinates share
    /// the sample times); `None` where it is singular.
    pub normal_cholesky: Option<DMatrix<f64>>,
    /// Fundamental angular frequency, rad/s, and the series' order.
    pub omega_order: (f64, usize),
}

impl MarkerMotion {
    /// Position, velocity and acceleration at the file's time `t`.
    pub fn at(&self, t: f64) -> [DVec3; 3] {
        let s = self.coordinates.each_ref().map(|m| m.sample(t));
        [
            DVec3::new(s[0].value, s[1].value, s[2].value),
            DVec3::new(s[0].rate, s[1].rate, s[2].rate),
            DVec3::new(s[0].accel, s[1].accel, s[2].accel),
        ]
    }

    /// The variance of the fitted acceleration at the file's time `t`, per coordinate, m^2/s^4,
    /// from the samples' scatter about the fit: the coefficients' covariance is
    /// `sigma^2 (AᵀA)^-1` (Gauss-Markov; Press et al., *Numerical Recipes*, 3rd ed., 15.4), so
    /// `Var a(t) = sigma^2 |L^-1 g(t)|^2` with `g(t)` the basis' second derivatives
    /// `(0, -(k w)^2 cos k w t, -(k w)^2 sin k w t, ...)`. Zero without a factor.
    pub fn acceleration_variance(&self, t: f64) -> DVec3 {
        let Some(l) = &self.normal_cholesky else {
            return DVec3::ZERO;
        };
        let (omega, order) = self.omega_order;
        let mut g = DVector::<f64>::zeros(1 + 2 * order);
        for k in 1..=order {
            let kw = k as f64 * omega;
            let (sn, cs) = (kw * t).sin_cos();
            g[2 * k - 1] = -kw * kw * cs;
            g[2 * k] = -kw * kw * sn;
        }
        let q = l
            .solve_lower_triangular(&g)
            .map_or(0.0, |x| x.norm_squared());
        DVec3::from_array(self.sigma_m.map(|s| s * s * q))
    }
}

/// Fits the markers `names` (in that order) of `tracks`, each coordinate by a Fourier series of
/// order `order` at the stroke's frequency, on the rows where the marker is seen.
pub fn fit_markers(
    tracks: &MarkerTracks,
    names: &[String],
    stroke: &Stroke,
    order: usize,
) -> Result<Vec<MarkerMotion>, FitError> {
    let file = tracks.path.display().to_string();
    names
        .iter()
        .map(|name| {
            let track = tracks
                .marker(name)
                .expect("the caller matched the names to the file");
            let (t, p) = track.seen(&tracks.t);
            let needed = 2 * order + 2;
            if t.len() < needed {
                return Err(FitError::TooFewSamples {
                    file: file.clone(),
                    marker: name.clone(),
                    seen: t.len(),
                    order,
                    needed,
                });
            }
            let cycles = (t[t.len() - 1] - t[0]) / stroke.period_s;
            if cycles < 0.999 * (1.0 - 1.0 / t.len() as f64) {
                return Err(FitError::ShortSpan {
                    file: file.clone(),
                    marker: name.clone(),
                    cycles,
                });
            }
            let frequency = 1.0 / stroke.period_s;
            let fits = [0, 1, 2].map(|axis| {
                let y: Vec<f64> = p.iter().map(|p| p[axis]).collect();
                fourier_fit_with_uncertainty(&t, &y, frequency, order)
            });
            let normal_cholesky = match &fits[0].1 {
                FitUncertainty::Fourier {
                    normal_cholesky, ..
                } => normal_cholesky.clone(),
                FitUncertainty::Smoothing { .. } => None,
            };
            let sigma_m = [0, 1, 2].map(|a| fits[a].1.sigma());
            let motion = MarkerMotion {
                coordinates: fits.map(|f| f.0),
                residual_m: 0.0,
                sigma_m,
                normal_cholesky,
                omega_order: (2.0 * std::f64::consts::PI * frequency, order),
            };
            let rss: f64 = t
                .iter()
                .zip(&p)
                .map(|(&t, p)| (motion.at(t)[0] - DVec3::from_array(*p)).length_squared())
                .sum();
            Ok(MarkerMotion {
                residual_m: (rss / t.len() as f64).sqrt(),
                ..motion
            })
        })
        .collect()
}
