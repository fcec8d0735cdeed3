//! A mount incidence for the vortex method: the wing's surface turned by a constant angle about
//! its feathering axis (the wing frame's y axis), leading edge towards the dorsal side for a
//! positive angle, with the kinematics (and the inertia) left as they are: a wing built or
//! mounted at an angle to the hinge the kinematics are measured on. A point `(x, y, z)` goes to
//! `(x cos a - z sin a, y, x sin a + z cos a)`. Hook: the lattice's shape at rest (after
//! camber); no effect on the strip models (a feathering offset in `[calibrate]` turns the whole
//! wing, inertia included).

use super::{Effect, ParameterSpec};
use crate::aero::AeroModel;
use crate::aero::vortex::RestShape;
use glam::DVec3;

/// The effect.
pub struct Incidence;

/// `p` turned by `angle` about the wing frame's y axis (the feathering axis), leading edge
/// (`+x`) towards the dorsal side (`+z`) for a positive angle; shared with the twist.
pub fn turned_about_feathering_axis(p: DVec3, angle: f64) -> DVec3 {
    let (s, c) = angle.sin_cos();
    DVec3::new(p.x * c - p.z * s, p.y, p.x * s + p.z * c)
}

const PARAMETERS: [ParameterSpec; 1] = [ParameterSpec {
    name: "offset_deg",
    unit: "deg",
    default: 2.0,
    min: -20.0,
    max: 20.0,
    doc: "angle of the wing's surface to its feathering hinge, leading edge up (dorsal) positive",
}];

impl Effect for Incidence {
    fn name(&self) -> &'static str {
        "incidence"
    }

    fn linear_strength(&self) -> Option<&'static str> {
        Some("offset_deg")
    }

    fn description(&self) -> &'static str {
        "the wing's surface at a constant angle to its feathering hinge (mount incidence)"
    }

    fn default_on(&self) -> bool {
        false
    }

    fn parameters(&self) -> &'static [ParameterSpec] {
        &PARAMETERS
    }

    fn is_rig_setting(&self) -> bool {
        true
    }

    fn applies(&self, model: &AeroModel) -> bool {
        matches!(model, AeroModel::Vortex)
    }

    fn rest_shape(&self, params: &[f64]) -> Option<RestShape> {
        let angle = params[0].to_radians();
        Some(Box::new(move |p: DVec3, _: f64, _: f64| {
            turned_about_feathering_axis(p, angle)
        }))
    }
}
