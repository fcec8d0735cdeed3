//! What the solver is given: the method's settings, the run's options, and the wings' motion over
//! one step.

use super::super::lattice::{Deformation, WingFrame};
use crate::induced::kernels::CoreModel;
use crate::induced::tree::FarField;
use glam::DVec3;

/// Settings of the vortex method (the scene's `[aero.vortex]` and effect switches).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VortexSettings {
    /// Free wake (nodes move with the local velocity) or prescribed (with the free stream).
    pub free_wake: bool,
    /// Core radius of wake segments, m.
    pub wake_core_radius: f64,
    /// Core model of every segment.
    pub core: CoreModel,
    /// Each wing's boundary condition sees the other wing and its wake (wing-wing interaction).
    pub interaction: bool,
    /// The chordwise legs of rings and wake (the trailing tip vortices) induce velocity: 3-D strips.
    /// Off: only spanwise vorticity acts, i.e. 2-D strips without tip-vortex downwash.
    pub trailing_legs: bool,
    /// Oldest wake rows beyond this count are dropped (ring and particle rows together).
    pub max_wake_rows: Option<usize>,
    /// Ring rows older than this many steps become vortex particles (none when `None`).
    pub particle_after_rows: Option<usize>,
    /// Air density, kg/m^3.
    pub density: f64,
}

impl VortexSettings {
    /// The core radius of the trailing-edge line, the last ring row's closing segment: the
    /// wake's. That line is two coincident segments, the bound rings' rear legs and the newest
    /// wake row's front legs; where the wake is steady their strengths cancel, and they cancel
    /// in the field only if both have the same core. With a singular bound leg and a cored
    /// wake leg, the singular line's field is left over within a core radius of the edge (a
    /// steady AR 4 rectangle at 16 x 8 with a 0.1-chord core lost half its lift that way:
    /// docs/VORTEX.md). The rest of the lattice stays singular, as in Katz & Plotkin 13.12.
    pub fn trailing_edge_core(&self) -> f64 {
        self.wake_core_radius
    }
}

/// The wings' motion over one step, handed to [`VortexSolver::solve`](super::VortexSolver::solve) and
/// [`VortexSolver::shed`](super::VortexSolver::shed) (the solver remembers none of it): their poses, the undisturbed
/// air, the step and the shape change of the geometry effects.
#[derive(Clone, Copy)]
pub struct StepMotion<'a> {
    /// Each wing's pose and motion (left first).
    pub frames: &'a [WingFrame],
    /// The undisturbed air's velocity, world, m/s.
    pub air_velocity: DVec3,
    /// The step since the previous solve (for `dGamma/dt`) and over which the wake is
    /// convected, s.
    pub dt: f64,
    /// The wings' shape change this step (`None`: rigid wings).
    pub deformation: Option<&'a Deformation>,
}

impl<'a> StepMotion<'a> {
    /// Rigid wings at `frames`.
    pub fn rigid(frames: &'a [WingFrame], air_velocity: DVec3, dt: f64) -> Self {
        StepMotion {
            frames,
            air_velocity,
            dt,
            deformation: None,
        }
    }
}

/// How a run drives the vortex solver beyond the method's settings (the scene's
/// `mirror_shortcut`, `far_field_theta` and `trailing_edge_closure`; see the setters of
/// [`VortexSolver`](super::VortexSolver) they call).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VortexRunOptions {
    /// [`VortexSolver::set_mirror_shortcut`](super::VortexSolver::set_mirror_shortcut).
    pub mirror_shortcut: bool,
    /// [`VortexSolver::set_far_field_theta`](super::VortexSolver::set_far_field_theta).
    pub far_field_theta: Option<f64>,
    /// [`VortexSolver::set_far_field`](super::VortexSolver::set_far_field).
    pub far_field: FarField,
    /// [`VortexSolver::set_relative_closure`](super::VortexSolver::set_relative_closure).
    pub relative_closure: bool,
    /// [`VortexSolver::set_leading_edge_vortex`](super::VortexSolver::set_leading_edge_vortex).
    pub leading_edge_vortex: Option<f64>,
    /// [`VortexSolver::set_wake_core_growth`](super::VortexSolver::set_wake_core_growth).
    pub wake_core_growth: Option<f64>,
    /// [`VortexSolver::set_particle_remesh`](super::VortexSolver::set_particle_remesh).
    pub particle_remesh: Option<super::ParticleRemesh>,
}
