//! Camber of the wing for the vortex method: every chord bent into a circular arc through its
//! leading and trailing edge, of height `h c` at mid-chord, towards the dorsal side for `h > 0`.
//! Thin-aerofoil theory gives such a section (to first order in `h`, where the arc is the
//! parabola `z = 4 h c xi (1 - xi)`) a zero-lift angle of `-2 h` radians and a lift at zero
//! incidence of `C_L = 4 pi h` (Abbott & von Doenhoff 1959, Theory of Wing Sections, section
//! 4.3; Katz & Plotkin 2001, Low-Speed Aerodynamics, section 5.3): a positive pressure difference
//! across the wing with no incidence, which a flat lattice cannot give.
//!
//! The arc of a chord from `x_te` to `x_le` with height `H = h c`: radius
//! `r = (c^2 / 4 + H^2) / (2 H)`, `z(x) = sqrt(r^2 - (x - x_m)^2) - (r - H)` about the mid-chord
//! `x_m`; points behind the trailing edge (the closing ring row) continue along the arc's
//! tangent there. Hook: the lattice's shape at rest (applied once, before any mount incidence);
//! no effect on the strip models.

use super::{Effect, ParameterSpec};
use crate::aero::AeroModel;
use crate::aero::vortex::RestShape;
use glam::DVec3;

/// The effect.
pub struct Camber;

const PARAMETERS: [ParameterSpec; 1] = [ParameterSpec {
    name: "height_ratio",
    unit: "1",
    default: 0.02,
    min: -0.1,
    max: 0.1,
    doc: "camber height at mid-chord over the chord, positive towards the dorsal side",
}];

/// Height above the chord line of a circular-arc camber line of height `h c` at `x`, for the
/// chord from `te` to `le` (module documentation; beyond the edges along the arc's tangent).
pub fn arc_height(x: f64, le: f64, te: f64, h: f64) -> f64 {
    let c = le - te;
    let height = h.abs() * c;
    if height == 0.0 || c <= 0.0 {
        return 0.0;
    }
    let r = (0.25 * c * c + height * height) / (2.0 * height);
    let mid = 0.5 * (le + te);
    let on_arc = |x: f64| {
        let d = x - mid;
        let root = (r * r - d * d).sqrt();
        (root - (r - height), -d / root)
    };
    let edge = x.clamp(te, le);
    let (z, slope) = on_arc(edge);
    h.signum() * (z + slope * (x - edge))
}

impl Effect for Camber {
    fn name(&self) -> &'static str {
        "camber"
    }

    fn linear_strength(&self) -> Option<&'static str> {
        Some("height_ratio")
    }

    fn shapes_the_wing(&self) -> bool {
        true
    }

    fn description(&self) -> &'static str {
        "circular-arc camber line of height h c (thin-aerofoil zero-lift angle -2h)"
    }

    fn default_on(&self) -> bool {
        false
    }

    fn parameters(&self) -> &'static [ParameterSpec] {
        &PARAMETERS
    }

    fn applies(&self, model: &AeroModel) -> bool {
        matches!(model, AeroModel::Vortex)
    }

    fn rest_shape(&self, params: &[f64]) -> Option<RestShape> {
        let h = params[0];
        Some(Box::new(move |p: DVec3, le: f64, te: f64| {
            p + DVec3::Z * arc_height(p.x, le, te, h)
        }))
    }
}
