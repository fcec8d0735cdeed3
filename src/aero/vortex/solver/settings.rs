//! What the solver is given: the method's settings, the run's options, and the wings' motion over
//! one step.

use super::super::lattice::{Deformation, WingFrame};
use super::{LAMB_OSEEN_ALPHA, ParticleRemesh, VortexSolver};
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

/// The run's options, set one by one (or all at once by [`VortexSolver::configure`]).
impl VortexSolver {
    /// Applies a run's options.
    pub fn configure(&mut self, options: VortexRunOptions) {
        self.set_mirror_shortcut(options.mirror_shortcut);
        self.set_far_field_theta(options.far_field_theta);
        self.set_far_field(options.far_field);
        self.set_relative_closure(options.relative_closure);
        self.set_leading_edge_vortex(options.leading_edge_vortex);
        self.set_wake_core_growth(options.wake_core_growth);
        self.set_particle_remesh(options.particle_remesh);
    }

    /// The old wake as remeshed vortex particles (`None`, the default: rows past
    /// `particle_after_rows` become particles summed directly, as before). With it, those rows
    /// become sticks (short segments standing for particles, both ends convected) that join the
    /// wake's segments wherever the engine sums them (the treecode when it is on), and every
    /// `every_steps` steps they are remeshed onto a grid of spacing `spacing` with the M4'
    /// kernel (see `remesh`'s module docs for the formulas and their sources). Without
    /// `particle_after_rows` it does nothing.
    pub fn set_particle_remesh(&mut self, remesh: Option<ParticleRemesh>) {
        self.options.particle_remesh =
            remesh.filter(|r| r.spacing > 0.0 && r.spacing.is_finite() && r.every_steps > 0);
    }

    /// The wake's cores grow with age as a viscous line vortex's does by diffusion,
    /// `r_c(tau)^2 = r_0^2 + 4 alpha nu_eff tau`: the Lamb-Oseen vortex's radius of peak swirl
    /// grows as `sqrt(4 alpha nu t)`, `alpha` = 1.25643 ([`LAMB_OSEEN_ALPHA`], Lamb 1932, art.
    /// 334a), and free-vortex wake methods replace `nu` by Squire's eddy viscosity `delta nu`
    /// and start from a core `r_0` (Leishman, Bhagwat & Bagai 2002, J. Aircraft 39:759, the
    /// core's growth with wake age). Here `r_0` is the settings' `wake_core_radius` (the
    /// trailing-edge line keeps it), `tau` the time since a node row left the trailing edge, and
    /// `nu_eff` in m^2/s (`None`, the default: every wake segment keeps `r_0`).
    pub fn set_wake_core_growth(&mut self, nu_eff: Option<f64>) {
        self.options.wake_core_growth = nu_eff.filter(|v| *v > 0.0);
    }

    /// The core radius of a wake node row of age `tau`, s ([`Self::set_wake_core_growth`]).
    pub fn wake_core_at_age(&self, tau: f64) -> f64 {
        let r0 = self.settings.wake_core_radius;
        match self.options.wake_core_growth {
            Some(nu) => (r0 * r0 + 4.0 * LAMB_OSEEN_ALPHA * nu * tau).sqrt(),
            None => r0,
        }
    }

    /// The leading-edge vortex lift of Polhamus's suction analogy at strength `k` (`None`, the
    /// default: attached flow): each strip's leading-edge suction is taken off its loads and
    /// put back, `k` times, as a force normal to the wing on its suction side, magnified by the
    /// local leading edge's sweep (`crate::aero::effects::leading_edge_vortex`).
    pub fn set_leading_edge_vortex(&mut self, k: Option<f64>) {
        self.options.leading_edge_vortex = k;
    }

    /// Whether the influence matrix's LU factors are reused while the wings keep their shape and
    /// relative poses (a rigid motion common to all wings leaves the matrix unchanged; on by
    /// default). Off, every step rebuilds them.
    pub fn set_reuse_factors(&mut self, on: bool) {
        self.cache.reuse_factors = on;
        self.cache.factors = None;
    }

    /// How many times the influence matrix was built and factorised.
    pub fn factorizations(&self) -> usize {
        self.stats.factorizations
    }

    /// Sums the wakes' segments through the treecode of opening angle `theta` (0 < theta < 1;
    /// `crate::induced::tree`) instead of directly (`None`, the default): at the wake nodes
    /// (the free wake's convection) and, at half the angle, at the wings' collocation and load
    /// points. At the wake nodes the bound rings go through a small tree of their own, walked
    /// with the wakes' (`tree::evaluate_trees`); at the wings' points they are summed directly
    /// in f64. Vortex particles are summed directly, the remeshed wake's sticks
    /// ([`Self::set_particle_remesh`]) with the wake's segments; GPU backends sum everything
    /// directly.
    pub fn set_far_field_theta(&mut self, theta: Option<f64>) {
        self.options.far_field_theta = theta;
    }

    /// Which far-field expansion the treecode may use ([`FarField`]; `Singular` by default):
    /// `Cored` also takes clusters of Lamb-Oseen cores within the singular expansion's
    /// clearance by the cored expansion, under the opening angle alone.
    pub fn set_far_field(&mut self, far_field: FarField) {
        self.options.far_field = far_field;
    }
}
