//! Switchable physical effects: mechanisms the base model may lack, each in one file, all behind
//! the [`Effect`] trait and listed once in [`registry`]. Scene loading, runs (and later the
//! comparison and the diagnosis) find them there; a user adds an effect by writing one file and
//! one line in [`registry`].
//!
//! An effect acts through hooks at the points of the step where it belongs:
//! - [`Effect::configure`]: switches of the model (the vortex method's boundary condition and
//!   induced velocities, the added mass on the left-hand side);
//! - [`Effect::loads`]: extra forces on the wing strips at the current state;
//! - [`Effect::rest_shape`]: the wings' shape at rest, given once to the lattices (vortex method);
//! - [`Effect::deformation`]: a change of the wings' shape in their own frames (vortex method).

pub mod added_mass;
pub mod camber;
pub mod damming;
pub mod incidence;
pub mod induced_inflow;
pub mod leading_edge_vortex;
pub mod peel;
pub mod rotational_circulation;
pub mod skin_friction;
pub mod tip_vortex_downwash;
pub mod twist;
pub mod wing_interaction;

use super::vortex::{Deformation, RestShape, VortexSettings};
use super::{AeroModel, Flow, StripKinematics};
use glam::DVec3;

/// A free parameter an effect declares (what generic code may read, set and fit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterSpec {
    /// Name as written in scenes.
    pub name: &'static str,
    /// Unit (`1` for dimensionless).
    pub unit: &'static str,
    /// Default value.
    pub default: f64,
    /// Smallest physical value.
    pub min: f64,
    /// Largest physical value.
    pub max: f64,
    /// What it means.
    pub doc: &'static str,
}

/// The model switches effects may set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelConfig {
    /// Strip added mass on the left-hand side.
    pub added_mass: bool,
    /// The vortex method's settings, when the model is the vortex method.
    pub vortex: Option<VortexSettings>,
    /// The strip models' induced inflow, when it is on.
    pub inflow: Option<induced_inflow::InflowSettings>,
    /// The vortex method's leading-edge vortex lift, its strength, when it is on.
    pub leading_edge_vortex: Option<f64>,
}

/// What a load hook sees.
#[derive(Debug, Clone, Copy)]
pub struct EffectContext<'a> {
    /// Strip kinematics of the aerodynamic wings (left wing first, then its mirror).
    pub strips: &'a [StripKinematics],
    /// The undisturbed air.
    pub flow: &'a Flow,
    /// Number of aerodynamic wings (1 or 2).
    pub wings: usize,
}

/// A force an effect puts on one strip (at its centroid), world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StripForce {
    /// Index into [`EffectContext::strips`].
    pub strip: usize,
    /// The force, N.
    pub force_world: DVec3,
}

/// Where the wingbeat is, for geometry effects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrokeContext {
    /// Time since the latest start of the downstroke (the flapping angle's maximum), s.
    pub since_downstroke: f64,
    /// Wingbeat period, s.
    pub period: f64,
    /// The wing's length, root to tip, m.
    pub span: f64,
}

/// One physical effect.
pub trait Effect: Sync {
    /// Name as written in scenes (`[aero.effects] name = true`).
    fn name(&self) -> &'static str;
    /// One line on the physics and its source.
    fn description(&self) -> &'static str;
    /// On when a scene does not mention it.
    fn default_on(&self) -> bool;
    /// Its free parameters.
    fn parameters(&self) -> &'static [ParameterSpec] {
        &[]
    }
    /// Whether the effect means anything on aerodynamic model `model` (a mechanism the model
    /// already resolves, or one for another model, does not): a scene may not switch on an
    /// effect that does not apply, and the diagnosis does not try it.
    fn applies(&self, _model: &AeroModel) -> bool {
        true
    }
    /// The effect is a setting of the rig rather than a mechanism (a mount angle): a diagnosis
    /// that selects it reports a calibration of the rig, not missing physics.
    fn is_rig_setting(&self) -> bool {
        false
    }
    /// The parameter the effect's force is proportional to (a `coefficient`; camber's height by
    /// thin-aerofoil theory, an incidence at small angles, a friction coefficient), if it has
    /// one: the error ladder adds the effect with it multiplied by the diagnosis's fitted
    /// amplitude, which scales the effect's signature.
    fn linear_strength(&self) -> Option<&'static str> {
        self.parameters()
            .iter()
            .find(|p| p.name == "coefficient")
            .map(|p| p.name)
    }
    /// The effect deforms a wing (a twist, a peel): a diagnosis of wings the measurement
    /// declares rigid (`[rig] rigid_wings = true`) does not offer it.
    fn deforms_the_wing(&self) -> bool {
        false
    }
    /// The effect gives a wing a shape at rest other than flat (a camber; a mount incidence is
    /// a rig setting, not a shape): a diagnosis of wings the measurement declares flat (`[rig]
    /// flat_wings = true`) does not offer it.
    fn shapes_the_wing(&self) -> bool {
        false
    }
    /// Sets model switches; called for every effect, on or off.
    fn configure(&self, _config: &mut ModelConfig, _on: bool, _params: &[f64]) {}
    /// Extra strip forces; called for effects that are on.
    fn loads(&self, _ctx: &EffectContext, _params: &[f64]) -> Vec<StripForce> {
        Vec::new()
    }
    /// The wings' shape at rest (vortex method: camber, a mount incidence), applied once to the
    /// lattices when the model is built, in the registry's order; called for effects that are
    /// on.
    fn rest_shape(&self, _params: &[f64]) -> Option<RestShape> {
        None
    }
    /// The wings' shape change now (vortex method); called for effects that are on. Several
    /// compose in the registry's order: each moves the point the one before placed, and their
    /// velocities add (exact while at most one of them moves at that instant; otherwise the
    /// later map's turning of the earlier velocity is left out, an error of the order of its
    /// angle times that velocity).
    fn deformation(&self, _ctx: &StrokeContext, _params: &[f64]) -> Option<Deformation> {
        None
    }
}

/// Every effect flapsim knows, in the order they are reported.
pub fn registry() -> &'static [&'static dyn Effect] {
    &[
        &wing_interaction::WingInteraction,
        &tip_vortex_downwash::TipVortexDownwash,
        &added_mass::AddedMass,
        &damming::Damming,
        &camber::Camber,
        &incidence::Incidence,
        &peel::Peel,
        &twist::Twist,
        &leading_edge_vortex::LeadingEdgeVortex,
        &skin_friction::SkinFriction,
        &rotational_circulation::RotationalCirculation,
        &induced_inflow::InducedInflow,
    ]
}

/// Finds an effect by name.
pub fn find(name: &str) -> Option<&'static dyn Effect> {
    registry().iter().copied().find(|e| e.name() == name)
}

/// An effect as a scene sets it.
#[derive(Clone, Copy)]
pub struct EffectSetting {
    /// The effect.
    pub effect: &'static dyn Effect,
    /// On or off.
    pub on: bool,
    /// Parameter values, in the order of [`Effect::parameters`].
    pub params: [f64; 8],
}

impl std::fmt::Debug for EffectSetting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.effect.parameters().len();
        f.debug_struct("EffectSetting")
            .field("name", &self.effect.name())
            .field("on", &self.on)
            .field("params", &&self.params[..n])
            .finish()
    }
}

impl PartialEq for EffectSetting {
    fn eq(&self, o: &Self) -> bool {
        self.effect.name() == o.effect.name() && self.on == o.on && self.params == o.params
    }
}

impl EffectSetting {
    /// The effect at its defaults.
    pub fn default_for(effect: &'static dyn Effect) -> Self {
        let mut params = [0.0; 8];
        for (p, spec) in params.iter_mut().zip(effect.parameters()) {
            *p = spec.default;
        }
        Self {
            effect,
            on: effect.default_on(),
            params,
        }
    }
    /// Its parameter values.
    pub fn values(&self) -> &[f64] {
        &self.params[..self.effect.parameters().len()]
    }
}
