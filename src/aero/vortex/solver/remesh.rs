//! The old wake as remeshed vortex particles (issue 23): ring rows past `particle_after_rows`
//! become short straight vortex segments ("sticks") that are convected with the flow, and every few
//! steps the whole set is redistributed onto a regular grid, one particle per grid node that
//! receives vorticity.
//!
//! A free wake left as filaments stretches and tangles as it ages (docs/VORTEX.md: a tenth of the
//! butterfly's wake segments reach 20 mm whatever the resolution), and the treecode pays for every
//! long segment near a target. Remeshing bounds the number of elements by the volume the old wake
//! occupies and keeps them of one size, the grid spacing `h`, which is what the treecode's opening
//! angle wants. It is the standard cure for the distortion of Lagrangian particle sets
//! (Koumoutsakos 1997, J. Comput. Phys. 138:821; Cottet & Koumoutsakos 2000, *Vortex Methods:
//! Theory and Practice*, section 7.4).
//!
//! The interpolation kernel is Monaghan's M4' (Monaghan 1985, J. Comput. Phys. 60:253,
//! Eq. 4.3), applied as a tensor product in x, y and z:
//! `W(x) = 1 - 5/2 x^2 + 3/2 |x|^3` for `|x| < 1`, `(2 - |x|)^2 (1 - |x|) / 2` for
//! `1 <= |x| < 2`, zero beyond (`x` in grid spacings). It conserves a particle set's total
//! strength, its linear and its angular impulse (moments of order 0, 1 and 2) exactly, and it is
//! interpolating (`W(0) = 1`, `W(+-1) = W(+-2) = 0`): a particle on a node stays itself.
//!
//! A stick of circulation `Gamma` from `a` to `b` carries the vector strength `alpha = Gamma (b -
//! a)` of a vortex particle at its midpoint (the same far field; Winckelmans & Leonard 1993, J.
//! Comput. Phys. 109:247, for particles as the limit of filament elements). Sticks longer than `h`
//! are cut into pieces of at most `h` before they are spread, so a stretched segment is spread
//! along its length. Each node's particle is put back as a stick of length
//! [`STICK_LENGTH_OVER_SPACING`]` h` along its `alpha`, `Gamma = |alpha| / length`, with a core of
//! [`CORE_OVER_SPACING`]` h` (a Lamb-Oseen core `r_c = h` is a Gaussian blob of `sigma = r_c /
//! sqrt(2 alpha_LO) = 0.63 h`). Sticks rather than blobs, so that the treecode, its SIMD near
//! field and the GPU kernels serve them unchanged. A row's segments become sticks with the
//! remeshed core at once (a thin filament core among the particles flings those that pass it:
//! on U1 there were 3.8 times as many sticks before this). A stick moves with its midpoint's velocity
//! and keeps its strength, as the particles of `particle_after_rows` alone do: the old wake is
//! convected, not stretched. Convecting both ends (the stretching term `(alpha . grad) u` to
//! first order) was tried and blew up within 40 steps on the butterfly: at the rolled-up sheet
//! `|grad u| dt` is of order 1 at its 80 steps a wingbeat, beyond what the explicit step holds.
//! The divergence of the remeshed vorticity is not corrected (Cottet & Koumoutsakos, section
//! 6.6, discuss the reprojection; not done here).
//!
//! Each node's age is the strength-weighted mean of what it received, so the wake's length limit
//! (`max_wake_rows`, counted in steps) still applies: a stick whose age reaches it is dropped.
//! Nodes whose strength is below [`DROP_BELOW`] of the largest are dropped too.

use crate::induced::VortexSegment;
use glam::DVec3;
use rustc_hash::FxHashMap;

/// Remeshing the old wake: the grid spacing and how often.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleRemesh {
    /// Grid spacing `h`, m.
    pub spacing: f64,
    /// Remesh every this many steps (at least 1).
    pub every_steps: usize,
}

/// A short vortex segment of the remeshed wake standing for a vortex particle, and its age.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WakeStick {
    /// The segment (its circulation times its length is the particle's strength).
    pub segment: VortexSegment,
    /// Steps since its vorticity left the trailing edge (the strength-weighted mean after a
    /// remesh).
    pub age_steps: f64,
}

impl WakeStick {
    /// The vector strength `Gamma (b - a)`, m^3/s.
    pub fn strength(&self) -> DVec3 {
        self.segment.circulation * (self.segment.end - self.segment.start)
    }
}

/// A remeshed particle's stick length over the grid spacing: short against the core (the stick's
/// field is a blob's to about `(l / 2 r_c)^2 = 6 %` at the core's edge and closer beyond), long
/// enough that f32 positions 0.2 m from the origin resolve it to 1e-4 of its length.
pub const STICK_LENGTH_OVER_SPACING: f64 = 0.5;
/// A remeshed particle's core radius over the grid spacing.
pub const CORE_OVER_SPACING: f64 = 1.0;
/// Grid nodes whose strength is below this fraction of the largest are dropped.
pub const DROP_BELOW: f64 = 1e-4;

/// Monaghan's M4' kernel in grid spacings (see the module docs).
pub fn m4_prime(x: f64) -> f64 {
    let x = x.abs();
    if x < 1.0 {
        1.0 - 2.5 * x * x + 1.5 * x * x * x
    } else if x < 2.0 {
        0.5 * (2.0 - x) * (2.0 - x) * (1.0 - x)
    } else {
        0.0
    }
}

/// The mirror image across y = 0 of a stick: positions mirrored and circulation reversed, so that
/// a mirror-image wing pair's sticks map onto each other (see `VortexSolver::is_mirror_pair`).
fn mirrored(s: &WakeStick) -> WakeStick {
    let m = |p: DVec3| DVec3::new(p.x, -p.y, p.z);
    WakeStick {
        segment: VortexSegment {
            start: m(s.segment.start),
            end: m(s.segment.end),
            circulation: -s.segment.circulation,
            core_radius: s.segment.core_radius,
        },
        age_steps: s.age_steps,
    }
}

/// What a grid node has received.
#[derive(Default, Clone, Copy)]
struct NodeSum {
    strength: DVec3,
    /// Sum of `|w alpha| age` and of `|w alpha|` (the weights of the mean age).
    weighted_age: f64,
    weight: f64,
}

/// Remeshes `sticks` onto the grid of spacing `spacing` with nodes at integer multiples of it
/// (see the module docs). With `reflect` the set is remeshed as its mirror image across y = 0
/// and mirrored back, so that a mirror-image wing's sticks come out in the same order as its
/// twin's, each the exact image of its twin (the grid is symmetric about y = 0). The result is
/// ordered by grid node.
pub fn remesh_sticks(sticks: &[WakeStick], spacing: f64, reflect: bool) -> Vec<WakeStick> {
    let h = spacing;
    let mut nodes: FxHashMap<[i64; 3], NodeSum> = FxHashMap::default();
    for s in sticks {
        let s = if reflect { mirrored(s) } else { *s };
        let (a, b) = (s.segment.start, s.segment.end);
        let pieces = ((b - a).length() / h).ceil().max(1.0) as usize;
        let piece_strength = s.strength() / pieces as f64;
        let magnitude = piece_strength.length();
        // (a non-finite strength is spread like any other, so that the solver's divergence
        // check sees it rather than the remesh hiding it)
        if magnitude == 0.0 {
            continue;
        }
        for k in 0..pieces {
            let x = a + (b - a) * ((k as f64 + 0.5) / pieces as f64);
            let g = x / h;
            let base = [
                g.x.floor() as i64 - 1,
                g.y.floor() as i64 - 1,
                g.z.floor() as i64 - 1,
            ];
            let weights = |axis: usize, c: f64| -> [f64; 4] {
                std::array::from_fn(|i| m4_prime(c - (base[axis] + i as i64) as f64))
            };
            let (wx, wy, wz) = (weights(0, g.x), weights(1, g.y), weights(2, g.z));
            for (i, wxi) in wx.iter().enumerate() {
                for (j, wyj) in wy.iter().enumerate() {
                    for (l, wzl) in wz.iter().enumerate() {
                        let w = wxi * wyj * wzl;
                        if w == 0.0 {
                            continue;
                        }
                        let key = [base[0] + i as i64, base[1] + j as i64, base[2] + l as i64];
                        let n = nodes.entry(key).or_default();
                        n.strength += w * piece_strength;
                        n.weighted_age += (w * magnitude).abs() * s.age_steps;
                        n.weight += (w * magnitude).abs();
                    }
                }
            }
        }
    }
    let mut kept: Vec<([i64; 3], NodeSum)> = nodes.into_iter().collect();
    kept.sort_unstable_by_key(|(k, _)| *k);
    let largest = kept
        .iter()
        .map(|(_, n)| n.strength.length())
        .fold(0.0f64, f64::max);
    let length = STICK_LENGTH_OVER_SPACING * h;
    kept.into_iter()
        .filter(|(_, n)| n.strength.length() > DROP_BELOW * largest)
        .map(|(key, n)| {
            let centre = DVec3::new(key[0] as f64, key[1] as f64, key[2] as f64) * h;
            let magnitude = n.strength.length();
            let half = 0.5 * length * n.strength / magnitude;
            let stick = WakeStick {
                segment: VortexSegment {
                    start: centre - half,
                    end: centre + half,
                    circulation: magnitude / length,
                    core_radius: CORE_OVER_SPACING * h,
                },
                age_steps: n.weighted_age / n.weight,
            };
            if reflect { mirrored(&stick) } else { stick }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stick(a: DVec3, b: DVec3, g: f64, age: f64) -> WakeStick {
        WakeStick {
            segment: VortexSegment {
                start: a,
                end: b,
                circulation: g,
                core_radius: 1e-3,
            },
            age_steps: age,
        }
    }

    fn moments(s: &[WakeStick]) -> (DVec3, DVec3, f64) {
        let total: DVec3 = s.iter().map(WakeStick::strength).sum();
        // linear impulse 1/2 sum x x alpha (Saffman 1992, Vortex Dynamics, Eq. 3.2.5)
        let impulse: DVec3 = s
            .iter()
            .map(|w| 0.5 * (0.5 * (w.segment.start + w.segment.end)).cross(w.strength()))
            .sum();
        let second: f64 = s
            .iter()
            .map(|w| {
                let x = 0.5 * (w.segment.start + w.segment.end);
                x.length_squared() * w.strength().x
            })
            .sum();
        (total, impulse, second)
    }

    #[test]
    fn m4_prime_is_a_partition_of_unity_and_interpolates() {
        for k in 0..20 {
            let x = 0.05 * k as f64;
            let sum: f64 = (-2..=2).map(|i| m4_prime(x - i as f64)).sum();
            assert!((sum - 1.0).abs() < 1e-14, "x = {x}: {sum}");
            let first: f64 = (-2..=2).map(|i| (i as f64) * m4_prime(x - i as f64)).sum();
            assert!((first - x).abs() < 1e-14, "x = {x}: {first}");
        }
        assert_eq!(m4_prime(0.0), 1.0);
        assert_eq!(m4_prime(1.0), 0.0);
        assert_eq!(m4_prime(2.0), 0.0);
    }

    #[test]
    fn remeshing_keeps_strength_impulse_and_second_moment() {
        // sticks shorter than the spacing (not cut into pieces, which moves the second moment)
        let h = 8e-3;
        let sticks: Vec<WakeStick> = (0..40)
            .map(|i| {
                let t = i as f64 * 0.37;
                let a = DVec3::new(0.01 * t.cos(), 0.013 * t.sin(), 0.002 * t);
                let b = a + DVec3::new(0.003 * (2.0 * t).sin(), 0.004, -0.001 * t.cos());
                stick(a, b, 0.01 * (1.0 + 0.3 * t.sin()), i as f64)
            })
            .collect();
        let out = remesh_sticks(&sticks, h, false);
        let (t0, i0, s0) = moments(&sticks);
        let (t1, i1, s1) = moments(&out);
        assert!((t1 - t0).length() <= 1e-3 * t0.length(), "{t0} {t1}");
        assert!((i1 - i0).length() <= 1e-3 * i0.length(), "{i0} {i1}");
        assert!((s1 - s0).abs() <= 1e-3 * s0.abs(), "{s0} {s1}");
        // cut into pieces (h = 1 mm), the total strength and the impulse still hold
        let fine = remesh_sticks(&sticks, 1e-3, false);
        let (t2, i2, _) = moments(&fine);
        assert!((t2 - t0).length() <= 1e-3 * t0.length(), "{t0} {t2}");
        assert!((i2 - i0).length() <= 1e-3 * i0.length(), "{i0} {i2}");
        // every output stick has the grid's length and core, its age within the inputs'
        for s in &out {
            let l = (s.segment.end - s.segment.start).length();
            assert!((l - STICK_LENGTH_OVER_SPACING * h).abs() < 1e-12);
            assert_eq!(s.segment.core_radius, CORE_OVER_SPACING * h);
            assert!((0.0..=39.0).contains(&s.age_steps));
        }
    }

    #[test]
    fn a_particle_on_a_node_stays_itself() {
        let h = 1e-3;
        let c = DVec3::new(3.0, -2.0, 5.0) * h;
        let alpha = DVec3::new(1e-6, 2e-6, -0.5e-6);
        let s = stick(
            c - 0.1 * alpha / alpha.length() * h,
            c + 0.1 * alpha / alpha.length() * h,
            alpha.length() / (0.2 * h),
            7.0,
        );
        let out = remesh_sticks(&[s], h, false);
        assert_eq!(out.len(), 1);
        assert!((out[0].strength() - alpha).length() < 1e-15);
        assert!((0.5 * (out[0].segment.start + out[0].segment.end) - c).length() < 1e-15);
        assert!((out[0].age_steps - 7.0).abs() < 1e-12);
    }

    #[test]
    fn a_mirror_image_set_remeshes_to_the_mirror_image_in_the_same_order() {
        let h = 1.5e-3;
        let sticks: Vec<WakeStick> = (0..25)
            .map(|i| {
                let t = i as f64;
                let a = DVec3::new(0.002 * t, 0.001 + 0.0007 * t, 0.0003 * t * t);
                stick(a, a + DVec3::new(0.001, 0.002, 0.0005), 0.02 + 0.001 * t, t)
            })
            .collect();
        let twins: Vec<WakeStick> = sticks.iter().map(mirrored).collect();
        let left = remesh_sticks(&sticks, h, false);
        let right = remesh_sticks(&twins, h, true);
        assert_eq!(left.len(), right.len());
        for (l, r) in left.iter().zip(&right) {
            let m = mirrored(l);
            assert!((m.segment.start - r.segment.start).length() < 1e-15);
            assert!((m.segment.end - r.segment.end).length() < 1e-15);
            assert!((m.segment.circulation - r.segment.circulation).abs() < 1e-15);
        }
    }
}
