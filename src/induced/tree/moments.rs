//! The multipole moments of a cluster of vortex segments and their far-field expansion, singular
//! and Lamb-Oseen-cored (the treecode's far field, [`super`]).

use crate::induced::VortexSegment;
use crate::induced::fast::CLUSTER_FLOATS;
use crate::induced::kernels::{INV_FOUR_PI, LAMB_OSEEN_ALPHA};
use glam::DVec3;

/// Multipole moments of a cluster of straight segments about its centre `c`, divided by 4 pi.
///
/// Biot-Savart (Katz & Plotkin 2001, Eq. 2.68): `u(x) = 1/(4 pi) sum_k Gamma_k
/// int (b_k - a_k) x (x - s) / |x - s|^3 dt` over each segment `s = a_k + t (b_k - a_k)`. With
/// `R = x - c`, `d = s - c` and `G(R) = R / |R|^3`, Taylor's expansion
/// `G(R - d) = G - d_m ∂_m G + 1/2 d_m d_n ∂_m ∂_n G - ...` gives
/// `u = Q0 x G - Q1_m x ∂_m G + 1/2 Q2_mn x ∂_m ∂_n G`, with the moments
/// `Q0 = sum Gamma l`, `Q1_m = sum Gamma l mid_m`, `Q2_mn = sum Gamma l (mid_m mid_n + l_m l_n / 12)`
/// (`l = b - a`, `mid` the midpoint relative to `c`; the 1/12 is the exact second moment of a
/// straight segment about its midpoint). With `∂_m G_j = delta_mj / r^3 - 3 R_j R_m / r^5` and
/// `∂_m ∂_n G_j = -3 (delta_mj R_n + delta_nj R_m + delta_mn R_j) / r^5 + 15 R_j R_m R_n / r^7`
/// this is
/// `u = W x R - A / r^3 - 3 F_n R_n / r^5`, `W = Q0 / r^3 + (3 Q1_m R_m - 3/2 Q2_mm) / r^5
/// + 15/2 Q2_mn R_m R_n / r^7`, where `A = sum_m Q1_m x e_m` and `F_n = sum_m Q2_mn x e_m` are
/// constants of the cluster (summation over repeated indices). The remainder is third order in
/// `|d| / r`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Moments {
    /// `Q0`, m^3/s over 4 pi.
    pub q0: DVec3,
    /// `Q1_m` for m = x, y, z.
    pub q1: [DVec3; 3],
    /// `Q2_mn` for mn = xx, yy, zz, xy, xz, yz (symmetric).
    pub q2: [DVec3; 6],
}

/// Index of `Q2_mn` in [`Moments::q2`].
fn q2_index(m: usize, n: usize) -> usize {
    match (m.min(n), m.max(n)) {
        (0, 0) => 0,
        (1, 1) => 1,
        (2, 2) => 2,
        (0, 1) => 3,
        (0, 2) => 4,
        _ => 5,
    }
}

const AXES: [DVec3; 3] = [DVec3::X, DVec3::Y, DVec3::Z];

/// The singular kernel's radial factors `[1/r^3, 1/r^5, 1/r^7]` at squared distance `r2`.
pub fn singular_factors(r2: f64) -> [f64; 3] {
    let ir2 = 1.0 / r2;
    let ir3 = ir2 * ir2.sqrt();
    [ir3, ir3 * ir2, ir3 * ir2 * ir2]
}

/// The radial factors of the Lamb-Oseen-cored kernel at squared distance `r2` from the
/// cluster's centre, its cores all of radius `rc` (`inv_rc2 = 1 / rc^2`).
///
/// Each segment is taken as the cored point kernel `G(R) = R g(|R|^2)`, `g(s) = K(s) s^(-3/2)`,
/// `K(s) = 1 - exp(-alpha s / rc^2)` (the Lamb-Oseen core factor of
/// [`crate::induced::kernels::core_factor`], `alpha = 1.25643`) integrated along the segment. Its
/// derivatives are `∂_m G_j = delta_mj g + 2 R_j R_m g'` and `∂_m ∂_n G_j = 2 (delta_mj R_n +
/// delta_nj R_m + delta_mn R_j) g' + 4 R_j R_m R_n g''`, the singular kernel's with `1/r^3 -> g`,
/// `-3/r^5 -> 2 g'` and `15/r^7 -> 4 g''`; so the expansion of [`Moments`] holds unchanged with
/// `c3 = g`, `c5 = -2 g' / 3` and `c7 = 4 g'' / 15`:
/// `c3 = K / r^3`, `c5 = K / r^5 - (2/3) a E / r^3`,
/// `c7 = K / r^7 - (4/5) a E / r^5 - (4/15) a^2 E / r^3`, with `a = alpha / rc^2` and
/// `E = exp(-a r^2)`. `g` is analytic but at `R = 0`, like the singular kernel, so the Taylor
/// series converges for `|d| < r` and its remainder is again third order in `|d| / r` at every
/// distance, inside the core as beyond it: the cluster needs the opening angle only, not the
/// clearance [`crate::induced::CoreModel::far_field_clearance`] that the singular expansion needs. (The
/// treecode of Lindsay & Krasny 2001 expands its regularised kernel the same way, there by
/// recurrence to higher order.)
///
/// What it neglects: the segment kernel takes its core factor at the segment's nearest point
/// ([`crate::induced::kernels::segment_pair`]), this one point by point along it. Inside the core
/// the two differ at first order in the segment's length over the distance (beyond the
/// segment's ends the nearest point is an endpoint, not the midpoint); on a sheet the cored
/// walk's error is therefore larger than the singular walk's at the same opening angle
/// (`tests/treecode.rs`, docs/VORTEX.md).
pub fn cored_factors(r2: f64, inv_rc2: f64) -> [f64; 3] {
    let a = LAMB_OSEEN_ALPHA * inv_rc2;
    let e = (-a * r2).exp();
    let k = -(-a * r2).exp_m1();
    let [ir3, ir5, ir7] = singular_factors(r2);
    [
        k * ir3,
        k * ir5 - 2.0 / 3.0 * a * e * ir3,
        k * ir7 - 0.8 * a * e * ir5 - 4.0 / 15.0 * a * a * e * ir3,
    ]
}

impl Moments {
    /// The moments of `segments` about `centre`.
    pub fn of(segments: &[VortexSegment], centre: DVec3) -> Self {
        let mut m = Moments::default();
        for s in segments {
            let l = s.end - s.start;
            let g = s.circulation * INV_FOUR_PI * l;
            let mid = (0.5 * (s.start + s.end) - centre).to_array();
            let la = l.to_array();
            m.q0 += g;
            for (q1, mid_a) in m.q1.iter_mut().zip(mid) {
                *q1 += mid_a * g;
            }
            for (a, b) in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)] {
                m.q2[q2_index(a, b)] += (mid[a] * mid[b] + la[a] * la[b] / 12.0) * g;
            }
        }
        m
    }

    /// The same moments about `centre + shift` from `centre` (the parallel-axis rules of the
    /// definitions above, `mid' = mid - shift`): `Q0' = Q0`, `Q1'_m = Q1_m - s_m Q0`,
    /// `Q2'_mn = Q2_mn - s_m Q1_n - s_n Q1_m + s_m s_n Q0`.
    pub fn shifted(&self, shift: DVec3) -> Self {
        let sa = shift.to_array();
        let mut m = Moments {
            q0: self.q0,
            ..Moments::default()
        };
        for ((q1, old), s_a) in m.q1.iter_mut().zip(self.q1).zip(sa) {
            *q1 = old - s_a * self.q0;
        }
        for (a, b) in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)] {
            m.q2[q2_index(a, b)] =
                self.q2[q2_index(a, b)] - sa[a] * self.q1[b] - sa[b] * self.q1[a]
                    + sa[a] * sa[b] * self.q0;
        }
        m
    }

    /// The sum of two clusters' moments about the same centre.
    pub(super) fn add(&self, o: &Moments) -> Self {
        let mut m = *self;
        m.q0 += o.q0;
        for k in 0..3 {
            m.q1[k] += o.q1[k];
        }
        for k in 0..6 {
            m.q2[k] += o.q2[k];
        }
        m
    }

    /// `A = sum_m Q1_m x e_m`.
    fn a(&self) -> DVec3 {
        (0..3).map(|k| self.q1[k].cross(AXES[k])).sum()
    }

    /// `F_n = sum_m Q2_mn x e_m`.
    fn f(&self, n: usize) -> DVec3 {
        (0..3).map(|k| self.q2[q2_index(k, n)].cross(AXES[k])).sum()
    }

    /// `Tr = sum_m Q2_mm`.
    fn trace(&self) -> DVec3 {
        self.q2[0] + self.q2[1] + self.q2[2]
    }

    /// The far-field velocity at `x` of the cluster centred at `centre` (the formula above, f64),
    /// the singular expansion.
    pub fn velocity(&self, centre: DVec3, x: DVec3) -> DVec3 {
        let r2 = (x - centre).length_squared();
        self.velocity_with(centre, x, singular_factors(r2))
    }

    /// The far-field velocity at `x` of the cluster of Lamb-Oseen cores of one radius whose
    /// `1 / rc^2` is `inv_rc2` ([`cored_factors`], f64).
    pub fn velocity_cored(&self, centre: DVec3, x: DVec3, inv_rc2: f64) -> DVec3 {
        let r2 = (x - centre).length_squared();
        self.velocity_with(centre, x, cored_factors(r2, inv_rc2))
    }

    /// The expansion with the radial factors `[c3, c5, c7]` standing for `1/r^3`, `1/r^5` and
    /// `1/r^7` of the singular kernel ([`singular_factors`], [`cored_factors`]).
    fn velocity_with(&self, centre: DVec3, x: DVec3, [c3, c5, c7]: [f64; 3]) -> DVec3 {
        let r = x - centre;
        let ra = r.to_array();
        let b: DVec3 = (0..3).map(|m| ra[m] * self.q1[m]).sum();
        let d: DVec3 = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]
            .iter()
            .map(|&(m, n)| {
                let twice = if m == n { 1.0 } else { 2.0 };
                twice * ra[m] * ra[n] * self.q2[q2_index(m, n)]
            })
            .sum();
        let f: DVec3 = (0..3).map(|n| ra[n] * self.f(n)).sum();
        let w = self.q0 * c3 + (3.0 * b - 1.5 * self.trace()) * c5 + 7.5 * d * c7;
        w.cross(r) - self.a() * c3 - 3.0 * f * c5
    }

    /// The 49 floats of the fast path's far-field kernels ([`crate::induced::fast::multipole_velocities`]):
    /// centre, `q0`, `A`, `3 Q1_m`, `3 F_n`, `3/2 Tr`, `15/2 Q2_mm` and `15 Q2_mn` (m < n), then
    /// `alpha / rc^2` of the cluster's one core radius `uniform_core` for the cored kernel
    /// ([`cored_factors`]; 0 without one).
    pub fn packed(&self, centre: DVec3, uniform_core: Option<f64>) -> [f32; CLUSTER_FLOATS] {
        let mut out = [0f32; CLUSTER_FLOATS];
        let mut put = |k: usize, v: DVec3| {
            out[k] = v.x as f32;
            out[k + 1] = v.y as f32;
            out[k + 2] = v.z as f32;
        };
        put(0, centre);
        put(3, self.q0);
        put(6, self.a());
        for m in 0..3 {
            put(9 + 3 * m, 3.0 * self.q1[m]);
            put(18 + 3 * m, 3.0 * self.f(m));
        }
        put(27, 1.5 * self.trace());
        for k in 0..6 {
            let scale = if k < 3 { 7.5 } else { 15.0 };
            put(30 + 3 * k, scale * self.q2[k]);
        }
        out[48] = uniform_core.map_or(0.0, |rc| (LAMB_OSEEN_ALPHA / (rc * rc)) as f32);
        out
    }
}
