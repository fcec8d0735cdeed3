//! Why a run stopped early: the one error type of the time step (`run.rs`) and of free
//! flight's dynamics (`free.rs`), kept apart from both so that neither imports the other's
//! error (issue 42: the one circle between sibling files).

use crate::aero::backend::AeroError;
use crate::dynamics::solve::SolveError;

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A coordinate or rate became NaN or infinite.
    #[error("the state became non-finite at t = {time:.6} s in coordinate `{coordinate}`")]
    NonFinite {
        /// Time, s.
        time: f64,
        /// Coordinate name (with `_dot` for a rate).
        coordinate: String,
    },
    /// The mass matrix could not be factored.
    #[error("at t = {time:.6} s: {source}")]
    Solve {
        /// Time, s.
        time: f64,
        /// The solver's error.
        source: SolveError,
    },
    /// The adaptive integrator failed.
    #[error("integrator failed: {0}")]
    Integrator(String),
    /// The vortex method's ring strengths or wing forces blew up.
    #[error(
        "at t = {time:.6} s the vortex solution diverged: {quantity} = {largest:.3e} above {bound:.3e}"
    )]
    Diverged {
        /// Time, s.
        time: f64,
        /// What passed its bound, with its unit (`|Gamma| [m^2/s]`, `|wing force| [N]`).
        quantity: &'static str,
        /// Its largest value.
        largest: f64,
        /// The bound it passed.
        bound: f64,
    },
    /// The induced-velocity engine failed (and could not fall back).
    #[error("at t = {time:.6} s the induced-velocity engine failed: {source}")]
    Engine {
        /// Time, s.
        time: f64,
        /// The engine's error.
        source: crate::induced::EngineError,
    },
}

impl SimError {
    /// The aerodynamic backend's failure at time `time`.
    pub(super) fn aero(time: f64, e: AeroError) -> Self {
        match e {
            AeroError::Engine(source) => SimError::Engine { time, source },
            AeroError::Diverged(d) => SimError::Diverged {
                time,
                quantity: d.quantity,
                largest: d.largest,
                bound: d.bound,
            },
        }
    }
}
