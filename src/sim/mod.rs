//! Runs: the [`Model`] built from a scene, its free-flight dynamics ([`free`]) and the time
//! step that records it ([`run`]).

pub mod free;
pub mod model;
pub mod run;
pub mod summary;

pub use model::{AeroSummary, Model};
pub use run::{Row, RunOutput, SimError};
