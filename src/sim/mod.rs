//! Runs: the [`Model`] built from a scene and the time loop that records it ([`run`]).

pub mod model;
pub mod run;

pub use model::{AeroSummary, Model};
pub use run::{Row, RunOutput, SimError};
