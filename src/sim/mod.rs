//! Runs: the [`Model`] built from a scene, its free-flight dynamics ([`free`]) and the time
//! step that records it ([`run`]).

pub mod error;
pub mod free;
pub mod model;
pub mod run;
pub mod summary;

pub use error::SimError;
pub use model::{AeroSummary, Model};
pub use run::{Row, RunOutput};
