//! The periodic-orbit search: parameters `p` (generator parameters and initial state) such that
//! every weighted state but `x` returns after one period, by minimising
//! `E = sum_i K_i (q_i(T) - q_i(0))^2` (seed 000, Eq. 5) with Levenberg-Marquardt (Levenberg
//! 1944, Marquardt 1963; Nocedal & Wright, *Numerical Optimization*, 2nd ed., section 10.3) on
//! the residuals `r_i = sqrt(K_i) (q_i(T) - q_i(0))`, the Jacobian by forward differences
//! evaluated in parallel (`crate::optimise`).

use crate::optimise::{self, Stop};

/// The residuals `r(p)` whose squares sum to `E`, or why they could not be computed.
pub type Residuals<'a, E> = dyn Fn(&[f64]) -> Result<Vec<f64>, E> + Sync + 'a;

/// Settings of the search.
#[derive(Debug, Clone)]
pub struct SearchOptions {
    /// Stop when `E` falls below this.
    pub tolerance: f64,
    /// Largest number of Levenberg-Marquardt iterations.
    pub max_iterations: usize,
    /// Finite-difference step of each parameter.
    pub steps: Vec<f64>,
}

/// What the search found.
#[derive(Debug, Clone)]
pub struct SearchResult {
    /// Final parameters.
    pub parameters: Vec<f64>,
    /// Residuals there.
    pub residuals: Vec<f64>,
    /// `E` there.
    pub error: f64,
    /// `E` at the start.
    pub initial_error: f64,
    /// Iterations taken.
    pub iterations: usize,
    /// `E` fell below the tolerance.
    pub converged: bool,
    /// Why it stopped.
    pub message: String,
}

/// Minimises `sum r_i(p)^2` from `p0` ([`crate::optimise::levenberg_marquardt`], unbounded:
/// λ from 1e-3, tenfold up after a rejected step, a third down after an accepted one, twelve
/// tries per iteration).
pub fn levenberg_marquardt<E: ToString + Send>(
    f: &Residuals<E>,
    p0: &[f64],
    opts: &SearchOptions,
) -> SearchResult {
    let settings = optimise::LevenbergMarquardt {
        max_iterations: opts.max_iterations,
        tolerance: opts.tolerance,
        steps: opts.steps.clone(),
        bounds: None,
        initial_damping: 1e-3,
        damping_up: 10.0,
        damping_down: 3.0,
        min_damping: 1e-12,
        curvature_floor: 1e-12,
        tries: 12,
        min_relative_gain: 0.0,
    };
    let evaluate = |p: &[f64]| {
        f(p).map(|residuals| optimise::Evaluation {
            residuals,
            payload: (),
        })
    };
    let found = optimise::levenberg_marquardt(&evaluate, p0, &settings);
    let message = match &found.stop {
        Stop::Converged => "converged".to_string(),
        Stop::Iterations => format!(
            "{} iterations without reaching the tolerance",
            opts.max_iterations
        ),
        Stop::Stalled | Stop::SmallGain => format!(
            "stalled at E = {:.3e}: no step lowers the error (a local minimum or a flat valley)",
            found.error
        ),
        Stop::BadStart(e) => format!("the starting point cannot be evaluated: {e}"),
        Stop::Jacobian(j, e) => format!("the Jacobian failed: parameter {j} perturbed: {e}"),
    };
    SearchResult {
        converged: found.stop == Stop::Converged,
        residuals: found.best.map_or_else(Vec::new, |b| b.residuals),
        parameters: found.parameters,
        error: found.error,
        initial_error: found.initial_error,
        iterations: found.iterations,
        message,
    }
}
