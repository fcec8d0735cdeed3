//! Rigid multibody dynamics in f64: a general tree of bodies and one-degree-of-freedom joints
//! ([`tree`]), generalized coordinates over it ([`model`]), the winged-animal layout of the
//! butterfly ([`winged`]), forward and inverse dynamics with aerodynamic loads ([`solve`]), and
//! the integrators ([`integrate`]).

pub mod integrate;
pub mod model;
pub mod solve;
pub mod tree;
pub mod winged;

pub use integrate::Integrator;
pub use model::Multibody;
pub use tree::{Body, BodyState, Joint, JointKind, RigidBodyTree, Wrench};
