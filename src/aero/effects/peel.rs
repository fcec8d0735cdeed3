//! Peel (seed 000, section 4): at the start of the downstroke the wings, pressed together at the
//! top of the stroke, peel apart from the leading edge; the seed models each wing as two plates
//! at an angle whose nodal line moves backward, and finds this effect the largest one on the
//! drag (thrust from the vortex method on the two-plate wing).
//!
//! flapsim's shape: over a fraction `d` of the period after the flapping angle's maximum, with
//! `s = (t - t_top) / (d T)` in [0, 1), the spanwise nodal line sits at
//! `x_n = x_le - s (x_le - x_te)` (from the leading edge to the trailing edge) and the part ahead
//! of it is turned about it towards the ventral side (away from the other wing) by
//! `psi = psi_max sin(pi s)`, which is zero at the start and at the end, so the wing is flat
//! again when the line reaches the trailing edge. A point at `r = x - x_n > 0` ahead of the line
//! moves to `(x_n + r cos psi, y, -r sin psi)` with the velocity
//! `(x_n' (1 - cos psi) - r psi' sin psi, 0, x_n' sin psi - r psi' cos psi)` relative to the wing
//! frame. Hook: the vortex method's geometry; no effect on strip models.

use super::{Effect, ParameterSpec, StrokeContext};
use crate::aero::vortex::Deformation;
use glam::DVec3;

/// The effect.
pub struct Peel;

const PARAMETERS: [ParameterSpec; 2] = [
    ParameterSpec {
        name: "duration",
        unit: "1",
        default: 0.15,
        min: 0.01,
        max: 0.5,
        doc: "fraction of the wingbeat the nodal line takes from the leading to the trailing edge",
    },
    ParameterSpec {
        name: "max_angle_deg",
        unit: "deg",
        default: 30.0,
        min: 0.0,
        max: 90.0,
        doc: "largest angle between the two plates",
    },
];

impl Effect for Peel {
    fn name(&self) -> &'static str {
        "peel"
    }

    fn deforms_the_wing(&self) -> bool {
        true
    }
    fn description(&self) -> &'static str {
        "the wings peel apart from the leading edge at the start of the downstroke: two plates with a nodal line moving backward (Senda et al., seed 000 section 4)"
    }
    fn default_on(&self) -> bool {
        false
    }
    fn parameters(&self) -> &'static [ParameterSpec] {
        &PARAMETERS
    }
    fn deformation(&self, ctx: &StrokeContext, params: &[f64]) -> Option<Deformation> {
        let duration = params[0] * ctx.period;
        let s = ctx.since_downstroke / duration;
        if !(0.0..1.0).contains(&s) {
            return None;
        }
        let psi_max = params[1].to_radians();
        let s_dot = 1.0 / duration;
        let (psi, psi_dot) = (
            psi_max * (std::f64::consts::PI * s).sin(),
            psi_max * std::f64::consts::PI * (std::f64::consts::PI * s).cos() * s_dot,
        );
        Some(Box::new(move |p: DVec3, x_le: f64, x_te: f64| {
            let x_n = x_le - s * (x_le - x_te);
            let r = p.x - x_n;
            if r <= 0.0 {
                return None;
            }
            let xn_dot = -s_dot * (x_le - x_te);
            let (sn, cs) = psi.sin_cos();
            let q = DVec3::new(x_n + r * cs, p.y, p.z - r * sn);
            let v = DVec3::new(
                xn_dot * (1.0 - cs) - r * psi_dot * sn,
                0.0,
                xn_dot * sn - r * psi_dot * cs,
            );
            Some((q, v))
        }))
    }
}
