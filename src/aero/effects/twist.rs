//! Spanwise twist of a flexible wing for the vortex method: the wing's sections turned about its
//! feathering axis (the wing frame's y axis) by an angle that grows linearly from the root to
//! the tip and follows the stroke,
//! `phi(y, t) = (|y| / R) (phi_0 + A sin(2 pi (t - t_d) / T + 2 pi p))`,
//! leading edge towards the dorsal side for `phi > 0` (wash-in), `t_d` the latest start of the
//! downstroke (the flapping angle's maximum), `R` the wing's length, `p` the phase as a fraction
//! of the wingbeat. The passive deformation seed 001 measures on the Dove's ribs (their angle
//! grows towards the tip and lags the flapping); Walker, Thomas & Taylor (2010, J. R. Soc.
//! Interface 7:131) and Ellington (1984, Phil. Trans. R. Soc. B 305:79) report insect wings
//! twisting by tens of degrees, most near stroke reversal.
//!
//! A point `(x, y, z)` goes to `(x cos phi - z sin phi, y, x sin phi + z cos phi)`, its
//! velocity relative to the wing frame `phi' (-x sin phi - z cos phi, 0, x cos phi - z sin phi)`.
//! Hook: the vortex method's shape change at each step; no effect on the strip models.

use super::incidence::turned_about_feathering_axis;
use super::{Effect, ParameterSpec, StrokeContext};
use crate::aero::AeroModel;
use crate::aero::vortex::Deformation;
use glam::DVec3;

/// The effect.
pub struct Twist;

const PARAMETERS: [ParameterSpec; 3] = [
    ParameterSpec {
        name: "amplitude_deg",
        unit: "deg",
        default: 10.0,
        min: -45.0,
        max: 45.0,
        doc: "amplitude of the twist at the tip over the wingbeat",
    },
    ParameterSpec {
        name: "phase",
        unit: "1",
        default: 0.0,
        min: 0.0,
        max: 1.0,
        doc: "phase of the twist's sine, a fraction of the wingbeat after the downstroke's start",
    },
    ParameterSpec {
        name: "mean_deg",
        unit: "deg",
        default: 0.0,
        min: -30.0,
        max: 30.0,
        doc: "steady twist at the tip (a wing built twisted)",
    },
];

/// The twist at the tip and its rate, rad and rad/s, at `ctx` for parameters `params`.
pub fn tip_twist(ctx: &StrokeContext, params: &[f64]) -> (f64, f64) {
    let (amplitude, phase, mean) = (params[0].to_radians(), params[1], params[2].to_radians());
    let w = 2.0 * std::f64::consts::PI / ctx.period;
    let arg = w * ctx.since_downstroke + 2.0 * std::f64::consts::PI * phase;
    (mean + amplitude * arg.sin(), amplitude * w * arg.cos())
}

impl Effect for Twist {
    fn name(&self) -> &'static str {
        "twist"
    }

    fn deforms_the_wing(&self) -> bool {
        true
    }

    fn description(&self) -> &'static str {
        "spanwise twist growing linearly to the tip, following the stroke (a flexible wing)"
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

    fn deformation(&self, ctx: &StrokeContext, params: &[f64]) -> Option<Deformation> {
        let (tip, tip_rate) = tip_twist(ctx, params);
        let span = ctx.span;
        if span <= 0.0 {
            return None;
        }
        Some(Box::new(move |p: DVec3, _: f64, _: f64| {
            let f = p.y.abs() / span;
            let (phi, rate) = (f * tip, f * tip_rate);
            let q = turned_about_feathering_axis(p, phi);
            let (s, c) = phi.sin_cos();
            let v = rate * DVec3::new(-p.x * s - p.z * c, 0.0, p.x * c - p.z * s);
            Some((q, v))
        }))
    }
}
