//! Uniform cubic B-spline curves: `q(t) = sum_j c_j B_j(t)` on equally spaced knots, with
//! analytic first and second derivatives. The curve a penalised smoothing fit of measured angles
//! gives (`crate::measure::smoothing`): unlike a Fourier series it need not repeat from one
//! wingbeat to the next.
//!
//! On the interval `[t0 + i h, t0 + (i + 1) h)`, with `u = (t - t0) / h - i`, the four
//! non-zero basis functions are those of coefficients `i .. i + 3`:
//! `(1 - u)^3 / 6`, `(3u^3 - 6u^2 + 4) / 6`, `(-3u^3 + 3u^2 + 3u + 1) / 6`, `u^3 / 6`
//! (de Boor, *A Practical Guide to Splines*, 1978, ch. IX; the uniform case, e.g. Eilers & Marx
//! 1996, Statistical Science 11:89, appendix). Outside `[t0, t1]` the curve continues as the
//! straight line tangent at the nearer end (no cubic runs away beyond the data).

use super::MotionSample;

/// A cubic B-spline on uniform knots over `[t0, t0 + intervals h]`.
#[derive(Debug, Clone, PartialEq)]
pub struct BSplineCurve {
    /// Start of the curve, s.
    pub t0: f64,
    /// Knot spacing, s.
    pub spacing: f64,
    /// Coefficients, `intervals + 3` of them.
    pub coefficients: Vec<f64>,
}

/// The four basis values, first and second derivatives (in `u`) at local coordinate `u`.
fn basis(u: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (u2, u3, v) = (u * u, u * u * u, 1.0 - u);
    (
        [
            v * v * v / 6.0,
            (3.0 * u3 - 6.0 * u2 + 4.0) / 6.0,
            (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) / 6.0,
            u3 / 6.0,
        ],
        [
            -v * v / 2.0,
            (3.0 * u2 - 4.0 * u) / 2.0,
            (-3.0 * u2 + 2.0 * u + 1.0) / 2.0,
            u2 / 2.0,
        ],
        [v, 3.0 * u - 2.0, 1.0 - 3.0 * u, u],
    )
}

impl BSplineCurve {
    /// Number of knot intervals.
    pub fn intervals(&self) -> usize {
        self.coefficients.len().saturating_sub(3)
    }

    /// End of the curve, s.
    pub fn t1(&self) -> f64 {
        self.t0 + self.intervals() as f64 * self.spacing
    }

    /// The interval of `t` (clamped to the curve) and the local coordinate in it.
    fn locate(&self, t: f64) -> (usize, f64) {
        let x = ((t - self.t0) / self.spacing).clamp(0.0, self.intervals() as f64);
        let i = (x.floor() as usize).min(self.intervals() - 1);
        (i, x - i as f64)
    }

    /// The first coefficient and the four basis weights of the value at `t` (inside the curve):
    /// a row of a design matrix.
    pub fn weights(&self, t: f64) -> (usize, [f64; 4]) {
        let (i, u) = self.locate(t);
        (i, basis(u).0)
    }

    /// Value, rate and acceleration at `t`.
    pub fn sample(&self, t: f64) -> MotionSample {
        let (lo, hi) = (self.t0, self.t1());
        let edge = t.clamp(lo, hi);
        let (i, u) = self.locate(edge);
        let (b, db, ddb) = basis(u);
        let c = &self.coefficients[i..i + 4];
        let dot = |w: &[f64; 4]| w.iter().zip(c).map(|(a, b)| a * b).sum::<f64>();
        let (value, rate, accel) = (
            dot(&b),
            dot(&db) / self.spacing,
            dot(&ddb) / (self.spacing * self.spacing),
        );
        if t == edge {
            MotionSample { value, rate, accel }
        } else {
            MotionSample {
                value: value + rate * (t - edge),
                rate,
                accel: 0.0,
            }
        }
    }
}
