//! Aerodynamic models acting on the wings' spanwise strips.
//!
//! Owns the strip kinematics seen by the air ([`StripKinematics`]), the choice of force model
//! ([`AeroModel`]: the simple method of Senda et al. or a quasi-steady coefficient model), and
//! the added mass of the strips ([`added_mass`]). Every model sees the relative flow made of the
//! free stream and the full rigid-body velocity of each strip (thorax motion included).

pub mod added_mass;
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

/// The aerodynamic force model of the strips (the scene's `aero.model`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AeroModel {
    /// No aerodynamic force (vacuum): for invariant tests and inertia-only studies.
    None,
    /// Senda et al.'s simple method (seed 000, Eqs. 2-4).
    Simple(SimpleMethod),
    /// Quasi-steady blade-element coefficients (PHYSICS.md section 3).
    QuasiSteady(QuasiSteady),
    /// The vortex method ([`vortex`]): its loads come from the stateful solver stepped by the
    /// run, not from a per-strip formula; its settings are `Scene::vortex`.
    Vortex,
}

impl AeroModel {
    /// Aerodynamic force on one strip (applied at its centroid), world frame.
    pub fn strip_force(&self, strip: &StripKinematics, flow: &Flow) -> DVec3 {
        match self {
            AeroModel::None | AeroModel::Vortex => DVec3::ZERO,
            AeroModel::Simple(m) => m.strip_force(strip, flow),
            AeroModel::QuasiSteady(m) => m.strip_force(strip, flow),
        }
    }

    /// Name as written in scene files.
    pub fn name(&self) -> &'static str {
        match self {
            AeroModel::None => "none",
            AeroModel::Simple(_) => "simple",
            AeroModel::Vortex => "vortex",
            AeroModel::QuasiSteady(q) => match q.fit {
                TranslationalFit::Wang2004 => "wang2004",
                TranslationalFit::Dickinson1999 => "dickinson1999",
            },
        }
    }
}
