//! Skin friction on the wing strips, which the potential-flow models (strips and vortex
//! lattice alike) leave out: on each side of a strip a tangential force
//! `1/2 rho |u_t|^2 C_f A` along the tangential part `u_t` of the air's velocity relative to
//! the strip, so `rho C_f |u_t| u_t A` for both sides together. For a laminar flat plate the
//! mean coefficient per side is Blasius's `C_f = 1.328 / sqrt(Re)` (Blasius 1908,
//! Z. Math. Phys. 56:1; Schlichting & Gersten, Boundary-Layer Theory): 0.02 at Re = 4400, of
//! the order of a butterfly's chord Reynolds number. The worked example of `docs/EFFECTS.md`.

use super::{Effect, EffectContext, ParameterSpec, StripForce};

/// The effect.
pub struct SkinFriction;

const PARAMETERS: [ParameterSpec; 1] = [ParameterSpec {
    name: "c_f",
    unit: "1",
    default: 0.02,
    min: 0.0,
    max: 0.2,
    doc: "mean friction coefficient per side (laminar flat plate: 1.328 / sqrt(Re))",
}];

impl Effect for SkinFriction {
    fn name(&self) -> &'static str {
        "skin_friction"
    }

    fn linear_strength(&self) -> Option<&'static str> {
        Some("c_f")
    }

    fn description(&self) -> &'static str {
        "laminar skin friction on both sides of each strip"
    }

    fn default_on(&self) -> bool {
        false
    }

    fn parameters(&self) -> &'static [ParameterSpec] {
        &PARAMETERS
    }

    fn loads(&self, ctx: &EffectContext, params: &[f64]) -> Vec<StripForce> {
        let c_f = params[0];
        ctx.strips
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let w = s.relative_air_velocity(ctx.flow);
                let tangential = w - w.dot(s.normal_world) * s.normal_world;
                StripForce {
                    strip: i,
                    force_world: ctx.flow.density * c_f * tangential.length() * tangential * s.area,
                }
            })
            .collect()
    }
}
