//! f64 reference twins of the WGSL kernels in `shaders/biot_savart.wgsl`: same names, same
//! inputs (the packed f32 layouts, widened to f64), same loop order and the same cut-off
//! branches. They are the ground truth the GPU and the fast CPU path are tested against, and
//! their pair functions serve the f64 physics directly.
//!
//! Formulas: PHYSICS.md section 4 (segment: Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed.,
//! Eq. 10.115, regularised by a core factor; particles: the Rosenhead-Moore kernel, Winckelmans &
//! Leonard, J. Comput. Phys. 109, 1993).
//!
//! The segment kernel is regularised by a core factor of the distance `d` from the target to the
//! segment (to the nearest endpoint when the target lies beyond an end), not to the segment's
//! infinite line: on a curved filament the neighbouring segments' lines pass within `s^2 / 2R` of
//! a point on it, and a line-distance core would halve the logarithm of the self-induced speed.
//! With the segment distance, a thin ring of radius `R` moves at
//! `U = Gamma / (4 pi R) [ln(8 R / rc) - C_K]` as the segments shrink, with the kernel constant
//! `C_K = ln 2 - I_K`, `I_K = int_0^1 K(x^2) dx/x + int_1^inf (K(x^2) - 1) dx/x`
//! (the classical cut-off result `ln(4R/delta)` for the part outside `|s| < delta`, plus the
//! smooth core): Rankine `I = 1/2`, `C = ln 2 - 1/2 = 0.19315`; Lamb-Oseen
//! `I = (gamma_E + ln 1.25643) / 2`, `C = 0.29040`; Vatistas n = 2 `I = ln(2) / 2`,
//! `C = ln(2) / 2 = 0.34657` (derived here; checked in `tests/induced_engine.rs`). A physical ring
//! of core radius `a` and constant `C` (1/4 uniform core, 1/2 hollow, about 0.558 Gaussian;
//! PHYSICS.md section 4) is therefore reproduced with `rc = a exp(C_K - C)`.

use super::layout::{GpuParams, GpuParticle, GpuSegment, GpuVelocityGradient};
use glam::{DMat3, DVec3};

/// 1 / (4 pi).
pub const INV_FOUR_PI: f64 = 0.079_577_471_545_947_67;
/// The Lamb-Oseen core's exponent: `K = 1 - exp(-alpha d^2 / rc^2)` with `alpha = 1.25643`, so
/// that `rc` is the radius of the largest swirl speed (Lamb 1932, *Hydrodynamics*, art. 334a;
/// the value solves `1 + 2 alpha = exp(alpha)`).
pub const LAMB_OSEEN_ALPHA: f64 = 1.25643;
/// A target whose angle subtended by a segment has a sine below this is on the segment's line
/// and gets nothing from it (WGSL `SIN_CUTOFF`).
pub const SIN_CUTOFF: f64 = 1.0e-6;
/// A target this close to an endpoint gets nothing from the segment (WGSL `ENDPOINT_CUTOFF`).
pub const ENDPOINT_CUTOFF: f64 = 1.0e-12;

/// Vortex core model (regularisation of the segment kernel near its line).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoreModel {
    /// Solid-body rotation inside the core: `K = min(e^2, 1)`.
    Rankine,
    /// Lamb-Oseen (Gaussian vorticity): `K = 1 - exp(-1.25643 e^2)`.
    LambOseen,
    /// Vatistas n = 2: `K = e^2 / sqrt(1 + e^4)` (Vatistas, Kozel & Mih, Exp. Fluids 11, 1991).
    Vatistas2,
}

impl CoreModel {
    /// The ring constant `C_K` of this kernel (see the module docs).
    pub fn ring_constant(self) -> f64 {
        let ln2 = std::f64::consts::LN_2;
        match self {
            CoreModel::Rankine => ln2 - 0.5,
            CoreModel::LambOseen => ln2 - 0.5 * (0.577_215_664_901_532_9 + LAMB_OSEEN_ALPHA.ln()),
            CoreModel::Vatistas2 => 0.5 * ln2,
        }
    }
    /// How many core radii from a segment's line its core factor `K` is within 1.2e-4 of the
    /// singular line's 1 (the treecode takes a cluster by its singular expansion only beyond
    /// this many of its largest core radii): Rankine 1 (`K = 1` outside the core exactly),
    /// Lamb-Oseen 3 (`1 - K = exp(-1.25643 * 9) = 1.2e-5`), Vatistas n = 2 8 (`1 - K = 1 -
    /// 64 / sqrt(1 + 8^4) = 1.2e-4`, the slowest of the three).
    pub fn far_field_clearance(self) -> f64 {
        match self {
            CoreModel::Rankine => 1.0,
            CoreModel::LambOseen => 3.0,
            CoreModel::Vatistas2 => 8.0,
        }
    }
    /// The WGSL code of the model.
    pub fn code(self) -> u32 {
        match self {
            CoreModel::Rankine => 0,
            CoreModel::LambOseen => 1,
            CoreModel::Vatistas2 => 2,
        }
    }
    /// From the WGSL code (anything else reads as Vatistas, as the shader's last branch does).
    pub fn from_code(c: u32) -> Self {
        match c {
            0 => CoreModel::Rankine,
            1 => CoreModel::LambOseen,
            _ => CoreModel::Vatistas2,
        }
    }
}

/// Core factor `K(d^2 / rc^2)` of the distance `d` to the segment; `rc = 0` is the singular line
/// vortex (`K = 1`).
pub fn core_factor(d2: f64, rc: f64, model: CoreModel) -> f64 {
    if rc <= 0.0 {
        return 1.0;
    }
    let e2 = d2 / (rc * rc);
    match model {
        CoreModel::Rankine => e2.min(1.0),
        CoreModel::LambOseen => 1.0 - (-LAMB_OSEEN_ALPHA * e2).exp(),
        CoreModel::Vatistas2 => e2 / (1.0 + e2 * e2).sqrt(),
    }
}

/// Velocity at `p` induced by the infinite straight vortex line through `a` along `b - a`, of
/// circulation `gamma` (right-handed about `a -> b`) and core radius `rc`: the 2-D point vortex
/// of the plane normal to the line, `u = gamma / (2 pi d^2) (s x r_perp) K(d^2 / rc^2)`, `s` the
/// unit direction, `r_perp` the part of `p - a` normal to it, `d = |r_perp|`: the straight
/// segment's formula (Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed., Eq. 10.115, as
/// [`segment_pair`]) with both ends taken to infinity, `cos theta_1 - cos theta_2 -> 2`. The 2-D
/// strips of the vortex method use it. A target on the line
/// (within `SIN_CUTOFF` of the segment's length) gets nothing, as the segment kernel's cut-off.
pub fn line_pair(p: DVec3, a: DVec3, b: DVec3, rc: f64, gamma: f64, model: CoreModel) -> DVec3 {
    let axis = b - a;
    let len2 = axis.dot(axis);
    if len2 <= 0.0 {
        return DVec3::ZERO;
    }
    let s = axis / len2.sqrt();
    let r = p - a;
    let r_perp = r - r.dot(s) * s;
    let d2 = r_perp.dot(r_perp);
    if d2 <= SIN_CUTOFF * SIN_CUTOFF * len2 {
        return DVec3::ZERO;
    }
    gamma * 2.0 * INV_FOUR_PI / d2 * core_factor(d2, rc, model) * s.cross(r_perp)
}

/// Velocity at `p` induced by the segment `a -> b` of circulation `gamma` and core radius `rc`.
pub fn segment_pair(p: DVec3, a: DVec3, b: DVec3, rc: f64, gamma: f64, model: CoreModel) -> DVec3 {
    let r1 = p - a;
    let r2 = p - b;
    let n1 = r1.length();
    let n2 = r2.length();
    let c = r1.cross(r2);
    let c2 = c.dot(c);
    let n12 = n1 * n2;
    if n1 < ENDPOINT_CUTOFF || n2 < ENDPOINT_CUTOFF || c2 <= SIN_CUTOFF * SIN_CUTOFF * n12 * n12 {
        return DVec3::ZERO;
    }
    // squared distance to the segment: beyond an end, to that endpoint (see the module docs)
    let r0 = b - a;
    let d12 = r1.dot(r2);
    let n1s = r1.dot(r1);
    let n2s = r2.dot(r2);
    let d2 = if n1s < d12 {
        n1s
    } else if n2s < d12 {
        n2s
    } else {
        c2 / r0.dot(r0)
    };
    let k = core_factor(d2, rc, model);
    // n12 + r1.r2 = n12 (1 + cos) cancels catastrophically near the segment (cos -> -1); there it
    // equals |r1 x r2|^2 / (n12 - r1.r2), which does not (same branch as the shader)
    let (num, den) = if d12 < 0.0 {
        (n12 - d12, n12 * c2)
    } else {
        (1.0, n12 * (n12 + d12))
    };
    gamma * INV_FOUR_PI * (n1 + n2) * num / den * k * c
}

/// Velocity at `x` induced by a particle at `xj` of strength `alpha` and smoothing radius
/// `sigma` (without the `-1/(4 pi)` factor, as inside the kernel's sum).
fn particle_term(
    x: DVec3,
    xj: DVec3,
    alpha: DVec3,
    sigma: f64,
) -> Option<(DVec3, f64, f64, DVec3)> {
    let r = x - xj;
    let rho2 = r.dot(r) + sigma * sigma;
    (rho2 > 0.0).then(|| {
        let inv = 1.0 / rho2.sqrt();
        (r, inv * inv * inv, 3.0 * inv.powi(5), r.cross(alpha))
    })
}

/// Velocity at `x` induced by one particle (Rosenhead-Moore).
pub fn particle_pair(x: DVec3, xj: DVec3, alpha: DVec3, sigma: f64) -> DVec3 {
    particle_term(x, xj, alpha, sigma).map_or(DVec3::ZERO, |(_, g, _, c)| -INV_FOUR_PI * g * c)
}

/// Velocity and velocity gradient `G[a][b] = du_a/dx_b` (as `DMat3` with rows in `x_axis..`
/// transposed: `G.col(b).a` is `du_a/dx_b`) induced at `x` by one particle.
pub fn particle_pair_gradient(x: DVec3, xj: DVec3, alpha: DVec3, sigma: f64) -> (DVec3, DMat3) {
    match particle_term(x, xj, alpha, sigma) {
        None => (DVec3::ZERO, DMat3::ZERO),
        Some((r, g, g5, c)) => {
            let rx = g * DVec3::new(0.0, alpha.z, -alpha.y) - g5 * c.x * r;
            let ry = g * DVec3::new(-alpha.z, 0.0, alpha.x) - g5 * c.y * r;
            let rz = g * DVec3::new(alpha.y, -alpha.x, 0.0) - g5 * c.z * r;
            (
                -INV_FOUR_PI * g * c,
                -INV_FOUR_PI * DMat3::from_cols(rx, ry, rz).transpose(),
            )
        }
    }
}

fn v3(a: &[f32; 4]) -> DVec3 {
    DVec3::new(f64::from(a[0]), f64::from(a[1]), f64::from(a[2]))
}

fn out4(v: DVec3) -> [f64; 4] {
    [v.x, v.y, v.z, 0.0]
}

/// Twin of WGSL `segment_velocity`.
pub fn segment_velocity(
    params: &GpuParams,
    targets: &[[f32; 4]],
    segments: &[GpuSegment],
) -> Vec<[f64; 4]> {
    let model = CoreModel::from_code(params.core_model);
    let n_s = params.n_sources as usize;
    targets[..params.n_targets as usize]
        .iter()
        .map(|t| {
            let p = v3(t);
            let mut u = DVec3::ZERO;
            for s in &segments[..n_s] {
                u += segment_pair(
                    p,
                    v3(&s.start_core),
                    v3(&s.end_circulation),
                    f64::from(s.start_core[3]),
                    f64::from(s.end_circulation[3]),
                    model,
                );
            }
            out4(u)
        })
        .collect()
}

/// Twin of WGSL `particle_velocity`.
pub fn particle_velocity(
    params: &GpuParams,
    targets: &[[f32; 4]],
    particles: &[GpuParticle],
) -> Vec<[f64; 4]> {
    let n_s = params.n_sources as usize;
    targets[..params.n_targets as usize]
        .iter()
        .map(|t| {
            let x = v3(t);
            let mut u = DVec3::ZERO;
            for p in &particles[..n_s] {
                u += particle_pair(
                    x,
                    v3(&p.position_radius),
                    v3(&p.strength),
                    f64::from(p.position_radius[3]),
                );
            }
            out4(u)
        })
        .collect()
}

/// Twin of WGSL `particle_velocity_gradient`: velocity and gradient rows per target, f64.
pub fn particle_velocity_gradient(
    params: &GpuParams,
    targets: &[[f32; 4]],
    particles: &[GpuParticle],
) -> Vec<[[f64; 4]; 4]> {
    let n_s = params.n_sources as usize;
    targets[..params.n_targets as usize]
        .iter()
        .map(|t| {
            let x = v3(t);
            let (mut u, mut g) = (DVec3::ZERO, DMat3::ZERO);
            for p in &particles[..n_s] {
                let (du, dg) = particle_pair_gradient(
                    x,
                    v3(&p.position_radius),
                    v3(&p.strength),
                    f64::from(p.position_radius[3]),
                );
                u += du;
                g += dg;
            }
            let gt = g.transpose(); // rows of du_a/dx_b
            [out4(u), out4(gt.x_axis), out4(gt.y_axis), out4(gt.z_axis)]
        })
        .collect()
}

/// The f32 layout of a gradient result widened to f64 rows (for comparisons).
pub fn widen_gradient(g: &GpuVelocityGradient) -> [[f64; 4]; 4] {
    let w = |a: &[f32; 4]| a.map(f64::from);
    [w(&g.velocity), w(&g.row_x), w(&g.row_y), w(&g.row_z)]
}
