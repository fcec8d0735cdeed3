//! Prescribed motions of the generalized coordinates: constants, Fourier series of any order,
//! cubic splines through samples, smoothing B-splines of measured angles, and the neural-oscillator trajectory generator. Each gives the value and its first two time derivatives
//! analytically, so inverse dynamics never differentiates numerically.

pub mod bspline;
pub mod spline;

pub use bspline::BSplineCurve;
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
    /// A cubic B-spline on uniform knots (a smoothing fit of measured angles).
    BSpline(BSplineCurve),
    /// A neural oscillator with a layered-network modulator ([`NeuralOscillator`]).
    Oscillator(NeuralOscillator),
}

/// The trajectory generator of seed 000 section 5 (Senda's "dynamic associative memory": a
/// recurrent neural oscillator whose state drives a layered neural network) in its simplest
/// form: a two-unit recurrent oscillator in Hopf normal form,
/// `r' = mu r (1 - r^2)`, `phi' = omega` (Strogatz, *Nonlinear Dynamics and Chaos*, 1994,
/// section 7.3: a stable limit cycle of radius 1), started at radius `r0` and phase `phi0`,
/// whose outputs `(r cos phi, r sin phi)` feed one layer of `tanh` units:
/// `q = bias_out + sum_k w_out[k] tanh(w_cos[k] r cos phi + w_sin[k] r sin phi + bias[k])`.
/// The radius has the closed form `r = (1 + (1/r0^2 - 1) e^(-2 mu t))^(-1/2)`, so `q, q', q''`
/// are analytic. Started on the cycle (`r0 = 1`) the output is periodic with the wingbeat; the
/// weights are the generator's parameters (a vector a search can move, by dotted paths).
#[derive(Debug, Clone, PartialEq)]
pub struct NeuralOscillator {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// Phase at t = 0, rad.
    pub phase: f64,
    /// Attraction rate of the limit cycle, 1/s.
    pub mu: f64,
    /// Radius at t = 0.
    pub r0: f64,
    /// Input weights of the `cos` output, per hidden unit.
    pub w_cos: Vec<f64>,
    /// Input weights of the `sin` output, per hidden unit.
    pub w_sin: Vec<f64>,
    /// Hidden biases.
    pub bias: Vec<f64>,
    /// Output weights (SI: rad or m), per hidden unit.
    pub w_out: Vec<f64>,
    /// Output bias (SI).
    pub bias_out: f64,
}

impl NeuralOscillator {
    /// Value, rate and acceleration at `t` (module docs for the formulas).
    pub fn sample(&self, t: f64) -> MotionSample {
        let mu = self.mu;
        // r and its derivatives from the closed-form radius; E = (1/r0^2 - 1) e^(-2 mu t)
        let e = (1.0 / (self.r0 * self.r0) - 1.0) * (-2.0 * mu * t).exp();
        let r = (1.0 + e).powf(-0.5);
        let r1 = mu * e * (1.0 + e).powf(-1.5);
        let r2 = -2.0 * mu * mu * e * (1.0 + e).powf(-2.5) * (1.0 - 0.5 * e);
        let w = self.omega;
        let (sn, cs) = (w * t + self.phase).sin_cos();
        let x = [
            r * cs,
            r1 * cs - r * w * sn,
            r2 * cs - 2.0 * r1 * w * sn - r * w * w * cs,
        ];
        let y = [
            r * sn,
            r1 * sn + r * w * cs,
            r2 * sn + 2.0 * r1 * w * cs - r * w * w * sn,
        ];
        let mut out = MotionSample {
            value: self.bias_out,
            ..Default::default()
        };
        for k in 0..self.w_out.len() {
            let s = [0, 1, 2].map(|d| self.w_cos[k] * x[d] + self.w_sin[k] * y[d]);
            let h = (s[0] + self.bias[k]).tanh();
            let dh = 1.0 - h * h;
            out.value += self.w_out[k] * h;
            out.rate += self.w_out[k] * dh * s[1];
            out.accel += self.w_out[k] * dh * (s[2] - 2.0 * h * s[1] * s[1]);
        }
        out
    }
}

impl Motion {
    /// The same motion moved by a constant `offset` (rad or m): a mount or calibration offset
    /// of the angle. Every kind adds it exactly: a B-spline's basis sums to one, so adding it
    /// to every coefficient adds it to the curve.
    pub fn add_offset(&mut self, offset: f64) {
        match self {
            Motion::Constant(v) => *v += offset,
            Motion::Fourier { mean, .. } => *mean += offset,
            Motion::Spline(s) => s.add_offset(offset),
            Motion::BSpline(curve) => {
                for c in &mut curve.coefficients {
                    *c += offset;
                }
            }
            Motion::Oscillator(o) => o.bias_out += offset,
        }
    }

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
            Motion::BSpline(b) => b.sample(t),
            Motion::Oscillator(o) => o.sample(t),
        }
    }
}
