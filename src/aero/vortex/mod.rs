//! The vortex method: a ring lattice on each wing (one chordwise element per strip is the
//! lumped-vortex method of Senda et al., seed 000 section 2.2.2), the shed and trailing wakes of
//! both wings, and loads by unsteady Kutta-Joukowski / Bernoulli. Induced velocities come from
//! the engine in `src/induced/`.

pub mod lattice;
pub mod solver;

pub use lattice::{Deformation, Lattice, RestShape, TrailingEdgeClosure, WingFrame};
pub use solver::{
    Divergence, ParticleRemesh, StageTimings, StepMotion, VortexLoads, VortexRunOptions,
    VortexSettings, VortexSolver, WakeStick, lattice_warnings,
};
