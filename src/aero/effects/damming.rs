//! Damming (seed 000, section 4): as the wings close at the end of the upstroke, the air between
//! them is squeezed out; the momentum of that jet pushes back on the wings.
//!
//! flapsim's model (written here; the seed names the mechanism without a formula): pair each
//! left strip `j` with its mirror image, gap `g_j = |p_L - p_R|`, so the air between the wings
//! fills `V = sum_j A_j g_j` (A_j the strip area) and leaves at the flux `Q = -dV/dt =
//! -sum_j A_j g_j'` while the wings close (`Q > 0`; opening, the fling, is not this effect). It
//! leaves through the wedge's open leading and trailing edges, each of area
//! `A_e = sum_j dy_j max(g_j, g_min)`, a fraction `f` through the trailing edge (when part of
//! the span closes while the rest opens, only the net flux leaves). The momentum
//! fluxes of the two jets, `rho (f Q)^2 / A_e` and `rho ((1 - f) Q)^2 / A_e`, push the wings
//! forward and backward along their chords: the net force `C rho Q^2 (f^2 - (1 - f)^2) / A_e`,
//! shared among the closing strips in proportion to their part of `Q`, half on each wing. The
//! jet of clapping wings and its thrust are those of the clap-and-fling (Weis-Fogh 1973, J. Exp.
//! Biol. 59:169; Lehmann, Sane & Dickinson 2005, J. Exp. Biol. 208:3075).

use super::{Effect, EffectContext, ParameterSpec, StripForce};

/// The effect.
pub struct Damming;

const PARAMETERS: [ParameterSpec; 3] = [
    ParameterSpec {
        name: "coefficient",
        unit: "1",
        default: 1.0,
        min: 0.0,
        max: 10.0,
        doc: "amplitude C of the momentum flux",
    },
    ParameterSpec {
        name: "rear_fraction",
        unit: "1",
        default: 0.75,
        min: 0.0,
        max: 1.0,
        doc: "fraction f of the squeezed air leaving through the trailing edge",
    },
    ParameterSpec {
        name: "min_gap_m",
        unit: "m",
        default: 1.0e-3,
        min: 1.0e-5,
        max: 0.05,
        doc: "smallest gap between the wings (wing thickness and flexibility)",
    },
];

impl Effect for Damming {
    fn name(&self) -> &'static str {
        "damming"
    }
    fn description(&self) -> &'static str {
        "momentum of the air squeezed out between the closing wings (Senda et al., seed 000 section 4)"
    }
    fn default_on(&self) -> bool {
        false
    }
    fn parameters(&self) -> &'static [ParameterSpec] {
        &PARAMETERS
    }
    fn loads(&self, ctx: &EffectContext, params: &[f64]) -> Vec<StripForce> {
        if ctx.wings < 2 {
            return Vec::new();
        }
        let (c, f, g_min) = (params[0], params[1], params[2]);
        let n = ctx.strips.len() / 2;
        // net flux out of the wedge; strips that close share the jet in proportion to their part
        let mut q = 0.0;
        let mut closing_sum = 0.0;
        let mut exit = 0.0;
        let mut share = vec![0.0; n];
        for (j, s) in share.iter_mut().enumerate() {
            let (l, r) = (&ctx.strips[j], &ctx.strips[j + n]);
            let d = l.point_world - r.point_world;
            let g = d.length();
            exit += l.width * g.max(g_min);
            if g > 0.0 {
                let closing = -l.area * d.dot(l.velocity_world - r.velocity_world) / g;
                q += closing;
                if closing > 0.0 {
                    *s = closing;
                    closing_sum += closing;
                }
            }
        }
        if q <= 0.0 {
            return Vec::new();
        }
        let force = c * ctx.flow.density * q * q * (f * f - (1.0 - f) * (1.0 - f)) / exit;
        let mut out = Vec::with_capacity(2 * n);
        for (j, s) in share.iter().enumerate() {
            if *s > 0.0 {
                let part = 0.5 * force * s / closing_sum;
                out.push(StripForce {
                    strip: j,
                    force_world: part * ctx.strips[j].chord_dir_world,
                });
                out.push(StripForce {
                    strip: j + n,
                    force_world: part * ctx.strips[j + n].chord_dir_world,
                });
            }
        }
        out
    }
}
