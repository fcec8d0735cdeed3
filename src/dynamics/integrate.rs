//! Time integrators for the free coordinates: classical fixed-step RK4 and the adaptive
//! Dormand-Prince 5(4) pair with error control (Dormand & Prince, J. Comput. Appl. Math. 6, 1980;
//! coefficients as in Hairer, Norsett & Wanner, *Solving ODEs I*, 2nd ed., Table 5.2; step-size
//! control as in their section II.4 with safety factor 0.9 and growth limited to [0.2, 5]).

/// Which integrator a run uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Classical 4th-order Runge-Kutta with the run's fixed step.
    Rk4,
    /// Dormand-Prince 5(4), error per step below `atol + rtol |y|` (RMS norm).
    Adaptive {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

/// Why integration stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrationError<E> {
    /// The right-hand side failed (its own error).
    #[error("{0}")]
    Rhs(E),
    /// The adaptive step fell below the smallest step that still advances time.
    #[error("step size underflow at t = {time:.6e} s (step {step:.3e} s)")]
    StepSizeUnderflow {
        /// Time reached.
        time: f64,
        /// Last attempted step.
        step: f64,
    },
}

/// One classical RK4 step of `dy/dt = f(t, y)`.
pub fn rk4_step<E>(
    f: &mut impl FnMut(f64, &[f64]) -> Result<Vec<f64>, E>,
    t: f64,
    y: &[f64],
    h: f64,
) -> Result<Vec<f64>, E> {
    let add = |y: &[f64], k: &[f64], s: f64| -> Vec<f64> {
        y.iter().zip(k).map(|(a, b)| a + s * b).collect()
    };
    let k1 = f(t, y)?;
    let k2 = f(t + 0.5 * h, &add(y, &k1, 0.5 * h))?;
    let k3 = f(t + 0.5 * h, &add(y, &k2, 0.5 * h))?;
    let k4 = f(t + h, &add(y, &k3, h))?;
    Ok((0..y.len())
        .map(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect())
}

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order weights minus 4th-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Advances `y` from `t0` to `t1` with Dormand-Prince 5(4); `h` is the first trial step and is
/// updated to the last accepted step's successor. Returns the number of accepted steps.
pub fn dopri5_advance<E2>(
    f: &mut impl FnMut(f64, &[f64]) -> Result<Vec<f64>, E2>,
    t0: f64,
    t1: f64,
    y: &mut Vec<f64>,
    h: &mut f64,
    rtol: f64,
    atol: f64,
) -> Result<usize, IntegrationError<E2>> {
    let n = y.len();
    let mut t = t0;
    let mut steps = 0;
    let mut k: Vec<Vec<f64>> = vec![vec![0.0; n]; 7];
    k[0] = f(t, y).map_err(IntegrationError::Rhs)?;
    while t < t1 {
        let last = t + *h >= t1;
        let step = if last { t1 - t } else { *h };
        let min_step = 1e-14 * t.abs().max(1e-3);
        if step < min_step {
            return Err(IntegrationError::StepSizeUnderflow { time: t, step });
        }
        let mut ytmp = vec![0.0; n];
        for s in 1..7 {
            for i in 0..n {
                ytmp[i] = y[i] + step * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>();
            }
            k[s] = f(t + C[s] * step, &ytmp).map_err(IntegrationError::Rhs)?;
        }
        // ytmp now holds the 5th-order solution (row 7 of A equals the 5th-order weights)
        let mut err2 = 0.0;
        for i in 0..n {
            let e = step * (0..7).map(|j| E[j] * k[j][i]).sum::<f64>();
            let scale = atol + rtol * y[i].abs().max(ytmp[i].abs());
            err2 += (e / scale).powi(2);
        }
        let err = (err2 / n.max(1) as f64).sqrt();
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        if err <= 1.0 && err.is_finite() {
            t = if last { t1 } else { t + step };
            *y = ytmp;
            k[0] = k[6].clone(); // first-same-as-last
            steps += 1;
            if !last {
                *h = step * factor;
            }
        } else {
            *h = step
                * if err.is_finite() {
                    factor.min(1.0)
                } else {
                    0.2
                };
        }
    }
    Ok(steps)
}
