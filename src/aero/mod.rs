//! Aerodynamic models acting on the wings' spanwise strips.
//!
//! Owns the strip kinematics seen by the air ([`StripKinematics`]), the choice of force model
//! ([`AeroModel`]: the simple method of Senda et al. or a quasi-steady coefficient model), and
//! the added mass of the strips ([`added_mass`]). Every model sees the relative flow made of the
//! free stream and the full rigid-body velocity of each strip (thorax motion included).

pub mod added_mass;
pub mod backend;
pub mod effects;
pub mod quasi_steady;
pub mod simple;
pub mod vortex;

use glam::DVec3;
pub use quasi_steady::{QuasiSteady, TranslationalFit};
pub use simple::SimpleMethod;

/// The undisturbed air.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flow {
    /// Velocity of the air far from the animal, world frame, m/s.
    pub air_velocity_world: DVec3,
    /// Density, kg/m^3.
    pub density: f64,
}

/// One strip of one wing as the air sees it, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StripKinematics {
    /// 0 = left wing, 1 = right wing.
    pub wing: usize,
    /// Tree body the strip belongs to.
    pub body: usize,
    /// Strip centroid (mid-chord at mid-span of the strip).
    pub point_world: DVec3,
    /// Velocity of the centroid.
    pub velocity_world: DVec3,
    /// Angular velocity of the wing.
    pub omega_world: DVec3,
    /// Unit dorsal normal of the wing.
    pub normal_world: DVec3,
    /// Unit chord direction, towards the leading edge.
    pub chord_dir_world: DVec3,
    /// Unit span direction, towards the tip.
    pub span_dir_world: DVec3,
    /// Chord, m.
    pub chord: f64,
    /// Spanwise width, m.
    pub width: f64,
    /// Area, m^2.
    pub area: f64,
    /// Distance of the feathering axis behind the leading edge, as a fraction of the chord.
    pub pivot_fraction: f64,
}

impl StripKinematics {
    /// Velocity of the air relative to the strip, `V_air - v_strip`.
    pub fn relative_air_velocity(&self, flow: &Flow) -> DVec3 {
        flow.air_velocity_world - self.velocity_world
    }
}

/// A force formula evaluated strip by strip from the strip's instantaneous kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StripModel {
    /// No aerodynamic force (vacuum): for invariant tests and inertia-only studies.
    None,
    /// Senda et al.'s simple method (seed 000, Eqs. 2-4).
    Simple(SimpleMethod),
    /// Quasi-steady blade-element coefficients (PHYSICS.md section 3).
    QuasiSteady(QuasiSteady),
}

impl StripModel {
    /// Aerodynamic force on one strip (applied at its centroid), world frame.
    pub fn strip_force(&self, strip: &StripKinematics, flow: &Flow) -> DVec3 {
        match self {
            StripModel::None => DVec3::ZERO,
            StripModel::Simple(m) => m.strip_force(strip, flow),
            StripModel::QuasiSteady(m) => m.strip_force(strip, flow),
        }
    }

    /// Name as written in scene files.
    pub fn name(&self) -> &'static str {
        match self {
            StripModel::None => "none",
            StripModel::Simple(_) => "simple",
            StripModel::QuasiSteady(q) => match q.fit {
                TranslationalFit::Wang2004 => "wang2004",
                TranslationalFit::Dickinson1999 => "dickinson1999",
            },
        }
    }
}

/// The aerodynamic model of a scene (`aero.model`): a strip formula, or the vortex method
/// (whose settings are `Scene::vortex` and whose state lives in [`backend::VortexBackend`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AeroModel {
    /// A strip formula ([`backend::StripBackend`]).
    Strips(StripModel),
    /// The vortex method ([`vortex`]).
    Vortex,
}

impl AeroModel {
    /// Name as written in scene files.
    pub fn name(&self) -> &'static str {
        match self {
            AeroModel::Strips(m) => m.name(),
            AeroModel::Vortex => "vortex",
        }
    }
}
