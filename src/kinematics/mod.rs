//! Prescribed motions of the generalized coordinates: constants, Fourier series of any order,
//! and cubic splines through samples. Each gives the value and its first two time derivatives
//! analytically, so inverse dynamics never differentiates numerically.

pub mod spline;

pub use spline::CubicSpline;

/// Value, rate and acceleration of one coordinate at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotionSample {
    /// q
    pub value: f64,
    /// dq/dt
    pub rate: f64,
    /// d^2q/dt^2
    pub accel: f64,
}

/// A prescribed motion q(t) in SI units (radians or metres).
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// q(t) = value.
    Constant(f64),
    /// q(t) = mean + sum_k [cos_k cos(k w t) + sin_k sin(k w t)], k = 1.., w = 2 pi f.
    Fourier {
        /// Mean value.
        mean: f64,
        /// Cosine coefficients of harmonics 1, 2, ...
        cos: Vec<f64>,
        /// Sine coefficients of harmonics 1, 2, ...
        sin: Vec<f64>,
        /// Fundamental angular frequency, rad/s.
        omega: f64,
    },
    /// A cubic spline through samples (periodic or natural).
    Spline(CubicSpline),
}

impl Motion {
    /// Evaluates the motion at time `t` (s).
    pub fn sample(&self, t: f64) -> MotionSample {
        match self {
            Motion::Constant(v) => MotionSample {
                value: *v,
                rate: 0.0,
                accel: 0.0,
            },
            Motion::Fourier {
                mean,
                cos,
                sin,
                omega,
            } => {
                let mut s = MotionSample {
                    value: *mean,
                    ..Default::default()
                };
                let harmonics = cos.len().max(sin.len());
                for k in 1..=harmonics {
                    let a = cos.get(k - 1).copied().unwrap_or(0.0);
                    let b = sin.get(k - 1).copied().unwrap_or(0.0);
                    let w = k as f64 * omega;
                    let (sn, cs) = (w * t).sin_cos();
                    s.value += a * cs + b * sn;
                    s.rate += w * (-a * sn + b * cs);
                    s.accel += -w * w * (a * cs + b * sn);
                }
                s
            }
            Motion::Spline(sp) => sp.sample(t),
        }
    }
}
