//! Cubic interpolating splines through samples, natural or periodic, with analytic first and
//! second derivatives (de Boor, *A Practical Guide to Splines*, 1978, ch. IV: the second-derivative
//! formulation, continuity of the first derivative at each knot).

use super::MotionSample;

/// A C2 cubic spline through `(t_i, y_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    t: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
    /// `Some(T)`: periodic with period T (the knots cover [t0, t0 + T)).
    period: Option<f64>,
}

impl CubicSpline {
    /// The same curve moved by `offset` (the knot values; the curvatures are unchanged).
    pub fn add_offset(&mut self, offset: f64) {
        for y in &mut self.y {
            *y += offset;
        }
    }

    /// Builds the spline. `t` must be strictly increasing with at least 3 points (checked by the
    /// scene loader; violations here are programming errors and give a natural spline anyway).
    /// With `period = Some(T)` the curve wraps: the point after the last knot is `(t0 + T, y0)`.
    pub fn new(t: Vec<f64>, y: Vec<f64>, period: Option<f64>) -> Self {
        let (tk, yk) = match period {
            Some(p) => {
                let mut tk = t.clone();
                let mut yk = y.clone();
                tk.push(t[0] + p);
                yk.push(y[0]);
                (tk, yk)
            }
            None => (t.clone(), y.clone()),
        };
        let n = tk.len();
        let h: Vec<f64> = (0..n - 1).map(|i| tk[i + 1] - tk[i]).collect();
        let slope = |i: usize| (yk[i + 1] - yk[i]) / h[i];
        let m = match period {
            None => {
                // natural: m_0 = m_{n-1} = 0, tridiagonal system for the interior (Thomas)
                let mut m = vec![0.0; n];
                if n > 2 {
                    let k = n - 2;
                    let mut diag = vec![0.0; k];
                    let mut rhs = vec![0.0; k];
                    let mut upper = vec![0.0; k];
                    for j in 0..k {
                        let i = j + 1;
                        diag[j] = 2.0 * (h[i - 1] + h[i]);
                        upper[j] = h[i];
                        rhs[j] = 6.0 * (slope(i) - slope(i - 1));
                    }
                    for j in 1..k {
                        let w = h[j] / diag[j - 1];
                        diag[j] -= w * upper[j - 1];
                        rhs[j] -= w * rhs[j - 1];
                    }
                    for j in (0..k).rev() {
                        let next = if j + 1 < k { m[j + 2] } else { 0.0 };
                        m[j + 1] = (rhs[j] - upper[j] * next) / diag[j];
                    }
                }
                m
            }
            Some(_) => {
                // periodic: m_0 = m_{n-1}; cyclic system of size n-1, solved densely
                let k = n - 1;
                let mut a = nalgebra::DMatrix::<f64>::zeros(k, k);
                let mut b = nalgebra::DVector::<f64>::zeros(k);
                for i in 0..k {
                    let hp = h[(i + k - 1) % k];
                    let hi = h[i];
                    a[(i, (i + k - 1) % k)] += hp;
                    a[(i, i)] += 2.0 * (hp + hi);
                    a[(i, (i + 1) % k)] += hi;
                    b[i] = 6.0 * (slope(i) - slope((i + k - 1) % k));
                }
                let sol = a
                    .lu()
                    .solve(&b)
                    .unwrap_or_else(|| nalgebra::DVector::zeros(k));
                let mut m: Vec<f64> = sol.iter().copied().collect();
                m.push(m[0]);
                m
            }
        };
        Self {
            t: tk,
            y: yk,
            m,
            period,
        }
    }

    /// Value and derivatives at `t`; periodic splines wrap, natural ones extrapolate linearly.
    pub fn sample(&self, t: f64) -> MotionSample {
        let n = self.t.len();
        let t0 = self.t[0];
        let tt = match self.period {
            Some(p) => t0 + (t - t0).rem_euclid(p),
            None => t,
        };
        if self.period.is_none() && (tt < t0 || tt > self.t[n - 1]) {
            let (i, tb) = if tt < t0 {
                (0, t0)
            } else {
                (n - 2, self.t[n - 1])
            };
            let edge = self.segment(i, tb);
            return MotionSample {
                value: edge.value + edge.rate * (tt - tb),
                rate: edge.rate,
                accel: 0.0,
            };
        }
        let i = match self.t.partition_point(|&k| k <= tt) {
            0 => 0,
            p => (p - 1).min(n - 2),
        };
        self.segment(i, tt)
    }

    fn segment(&self, i: usize, t: f64) -> MotionSample {
        let h = self.t[i + 1] - self.t[i];
        let a = (self.t[i + 1] - t) / h;
        let b = (t - self.t[i]) / h;
        let (m0, m1, y0, y1) = (self.m[i], self.m[i + 1], self.y[i], self.y[i + 1]);
        MotionSample {
            value: a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0,
            rate: (y1 - y0) / h - (3.0 * a * a - 1.0) * h * m0 / 6.0
                + (3.0 * b * b - 1.0) * h * m1 / 6.0,
            accel: a * m0 + b * m1,
        }
    }
}
