//! A Barnes-Hut treecode for the velocity that many vortex segments induce at many targets (the
//! free wake's convection, and the wakes seen at the wings' points): near segments are summed
//! exactly, with their cores, by the direct kernels; far clusters of segments by their multipole
//! expansion to second order.
//!
//! Sources go into a binary tree by recursive bisection of their midpoints along the longest
//! axis, each slice split at half (leaves of at most [`LEAF_SOURCES`]); targets into leaves the
//! same way, but split at multiples of [`LEAF_TARGETS`], so that every target leaf but one is full
//! and fills the fast path's SIMD lanes. Every target leaf walks the source tree once: a node
//! whose radius `rho_s` (about its
//! centre, enclosing every endpoint) and the target leaf's radius `rho_t` satisfy
//! `rho_s <= theta (d - rho_t)`, with `d` the distance between the centres, is taken by its
//! expansion (every target of the leaf then sees every point of the cluster within the opening
//! angle `theta`), provided the gap `d - rho_t - rho_s` is also at least
//! [`CoreModel::far_field_clearance`] of its largest core radius (the expansion is that of
//! singular lines, and beyond that gap every segment's core factor is within 1.2e-4 of a
//! singular line's); otherwise its children are
//! visited, and a leaf that fails is summed directly. With [`FarField::Cored`] and Lamb-Oseen
//! cores, a cluster that meets the opening angle but not the clearance, its segments of one core
//! radius, is taken by the expansion of the cored kernel instead ([`cored_factors`]), whose
//! remainder is third order inside the core as outside. The approach is that of Barnes & Hut
//! (1986, Nature 324, 446); its use for vortex filaments and particles follows Lindsay &
//! Krasny (2001, J. Comput. Phys. 172, 879), here with Cartesian moments of line segments.
//!
//! `theta` sets the error: the first term left out is octupole, relative size about `theta^3` of
//! a cluster's contribution (the tests measure the error against direct summation).

use super::VortexSegment;
use super::fast::{self, CLUSTER_FLOATS, SegmentsSoa, SimdLevel};
use super::kernels::{CoreModel, INV_FOUR_PI, LAMB_OSEEN_ALPHA};
use glam::DVec3;
use rayon::prelude::*;

/// Sources per leaf of the source tree.
pub const LEAF_SOURCES: usize = 32;
/// Targets per leaf of the target tree (two 16-lane blocks of the fast path, four of 8).
pub const LEAF_TARGETS: usize = 32;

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
/// [`super::kernels::core_factor`], `alpha = 1.25643`) integrated along the segment. Its
/// derivatives are `∂_m G_j = delta_mj g + 2 R_j R_m g'` and `∂_m ∂_n G_j = 2 (delta_mj R_n +
/// delta_nj R_m + delta_mn R_j) g' + 4 R_j R_m R_n g''`, the singular kernel's with `1/r^3 -> g`,
/// `-3/r^5 -> 2 g'` and `15/r^7 -> 4 g''`; so the expansion of [`Moments`] holds unchanged with
/// `c3 = g`, `c5 = -2 g' / 3` and `c7 = 4 g'' / 15`:
/// `c3 = K / r^3`, `c5 = K / r^5 - (2/3) a E / r^3`,
/// `c7 = K / r^7 - (4/5) a E / r^5 - (4/15) a^2 E / r^3`, with `a = alpha / rc^2` and
/// `E = exp(-a r^2)`. `g` is analytic but at `R = 0`, like the singular kernel, so the Taylor
/// series converges for `|d| < r` and its remainder is again third order in `|d| / r` at every
/// distance, inside the core as beyond it: the cluster needs the opening angle only, not the
/// clearance [`CoreModel::far_field_clearance`] that the singular expansion needs. (The
/// treecode of Lindsay & Krasny 2001 expands its regularised kernel the same way, there by
/// recurrence to higher order.)
///
/// What it neglects: the segment kernel regularises by the distance to the whole segment
/// ([`super::kernels::segment_pair`]), this one point by point along it; the two differ by the
/// core factor's variation across a segment, second order in its length over `rc` where the
/// target is abreast of it.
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
    fn add(&self, o: &Moments) -> Self {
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

    /// The 49 floats of the fast path's far-field kernels ([`fast::multipole_velocities`]):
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

/// One node of the source tree.
#[derive(Debug, Clone)]
struct Node {
    /// Its sources, a range of [`SourceTree::order`].
    range: std::ops::Range<usize>,
    centre: DVec3,
    /// Distance from the centre to the farthest endpoint.
    radius: f64,
    /// Largest core radius of its segments.
    max_core: f64,
    /// The core radius of its segments when they all have one, above zero (the condition of the
    /// cored expansion, [`cored_factors`]).
    uniform_core: Option<f64>,
    /// Child nodes (none for a leaf).
    children: Option<(usize, usize)>,
    moments: Moments,
    packed: [f32; CLUSTER_FLOATS],
}

/// Centre of the bounding box of `points` and the largest distance from it.
fn enclosing(points: impl Iterator<Item = DVec3> + Clone) -> (DVec3, f64) {
    let (lo, hi) = points.clone().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    );
    let centre = 0.5 * (lo + hi);
    let radius = points.map(|p| (p - centre).length()).fold(0.0, f64::max);
    (centre, radius)
}

/// A point of the ordering (in f32: the order only groups nearby points, every radius and
/// moment is computed from the f64 geometry) and the index of the item it stands for.
type Keyed = ([f32; 3], u32);

/// Splits `items` (in place) at index `at` along the longest axis of their bounding box: the
/// first `at` items are those with the smallest coordinate along it (a selection, not a sort).
fn bisect_at(items: &mut [Keyed], at: usize) {
    let (lo, hi) = items.iter().fold(
        ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
        |(mut lo, mut hi), (p, _)| {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
            (lo, hi)
        },
    );
    let extent = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let axis = (0..3)
        .max_by(|&a, &b| extent[a].total_cmp(&extent[b]))
        .unwrap_or(0);
    items.select_nth_unstable_by(at, |a, b| a.0[axis].total_cmp(&b.0[axis]));
}

/// Where recursive bisection splits a slice of `len > leaf` items: the sources' trees at half
/// ([`SourceTree::build`] splits its nodes the same way).
fn split_in_half(len: usize, _leaf: usize) -> usize {
    len / 2
}

/// Where the targets' bisection splits `len > leaf` items: at the multiple of `leaf` nearest
/// above half, so every leaf but one holds exactly `leaf` targets and fills its SIMD lane blocks
/// ([`LEAF_TARGETS`] is two of them with AVX-512). Halving would leave leaves of as few as
/// `leaf / 2 + 1` targets, whose last block is mostly empty lanes.
fn split_at_full_leaves(len: usize, leaf: usize) -> usize {
    leaf * len.div_ceil(2 * leaf)
}

/// Puts `keyed` (a point and an item index each) in tree order: recursive bisection of the
/// points ([`bisect_at`], at the index `split` gives) down to leaves of at most `leaf`, the two
/// halves of a large slice ordered in parallel. The points are compared by value, 16 bytes a
/// move, rather than through the items they stand for.
fn order(keyed: &mut [Keyed], leaf: usize, split: fn(usize, usize) -> usize) {
    /// Below this many items a slice is ordered on the calling thread.
    const PARALLEL_ORDER: usize = 1024;
    if keyed.len() <= leaf {
        return;
    }
    let at = split(keyed.len(), leaf);
    bisect_at(keyed, at);
    let (left, right) = keyed.split_at_mut(at);
    if left.len() >= PARALLEL_ORDER {
        rayon::join(|| order(left, leaf, split), || order(right, leaf, split));
    } else {
        order(left, leaf, split);
        order(right, leaf, split);
    }
}

/// The indices of `points` in tree order ([`order`], leaves of at most `leaf`, slices split
/// where `split` says).
fn tree_order(
    points: impl Iterator<Item = DVec3>,
    leaf: usize,
    split: fn(usize, usize) -> usize,
) -> Vec<u32> {
    let mut keyed: Vec<Keyed> = points
        .enumerate()
        .map(|(i, p)| ([p.x as f32, p.y as f32, p.z as f32], i as u32))
        .collect();
    order(&mut keyed, leaf, split);
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// The source tree of a set of segments.
#[derive(Debug, Clone)]
pub struct SourceTree {
    nodes: Vec<Node>,
    /// The segments in tree order (every node's sources are contiguous).
    sorted: Vec<VortexSegment>,
    /// The same, packed for the fast path.
    soa: SegmentsSoa,
}

impl SourceTree {
    /// Builds the tree (leaves of at most `leaf` segments).
    pub fn new(segments: &[VortexSegment], leaf: usize) -> Self {
        let sorted: Vec<VortexSegment> = tree_order(
            segments.iter().map(|s| 0.5 * (s.start + s.end)),
            leaf.max(1),
            split_in_half,
        )
        .into_iter()
        .map(|i| segments[i as usize])
        .collect();
        let mut tree = SourceTree {
            nodes: Vec::new(),
            sorted: Vec::new(),
            soa: SegmentsSoa::default(),
        };
        if !sorted.is_empty() {
            tree.build(&sorted, 0, leaf.max(1));
        }
        tree.soa = segments_soa_of(&sorted);
        tree.sorted = sorted;
        tree
    }

    /// The segments, in tree order.
    pub fn segments(&self) -> &[VortexSegment] {
        &self.sorted
    }

    /// Bytes the tree holds: its nodes (bounds, moments, packed expansions), its sorted copy of
    /// the segments and their packed f32 columns (capacities, not lengths).
    pub fn memory_bytes(&self) -> usize {
        self.nodes.capacity() * std::mem::size_of::<Node>()
            + self.sorted.capacity() * std::mem::size_of::<VortexSegment>()
            + self.soa.memory_bytes()
    }

    /// Builds the subtree of `segs` (sources `offset..` of the sorted list, already in tree
    /// order, [`tree_order`]) and returns its node. A leaf sums its moments directly; a parent
    /// splits at half (as [`order`] did), encloses its children's spheres (centre between their
    /// bounding boxes, radius over them) and shifts their moments.
    fn build(&mut self, segs: &[VortexSegment], offset: usize, leaf: usize) -> usize {
        let index = self.nodes.len();
        if segs.len() <= leaf {
            let (centre, radius) = enclosing(segs.iter().flat_map(|s| [s.start, s.end]));
            let moments = Moments::of(segs, centre);
            let first_core = segs.first().map_or(0.0, |s| s.core_radius);
            let uniform_core = (first_core > 0.0
                && segs.iter().all(|s| s.core_radius == first_core))
            .then_some(first_core);
            self.nodes.push(Node {
                range: offset..offset + segs.len(),
                centre,
                radius,
                max_core: segs.iter().map(|s| s.core_radius).fold(0.0, f64::max),
                uniform_core,
                children: None,
                moments,
                packed: moments.packed(centre, uniform_core),
            });
            return index;
        }
        self.nodes.push(Node {
            range: offset..offset + segs.len(),
            centre: DVec3::ZERO,
            radius: 0.0,
            max_core: 0.0,
            uniform_core: None,
            children: None,
            moments: Moments::default(),
            packed: [0.0; CLUSTER_FLOATS],
        });
        let half = segs.len() / 2;
        let (left, right) = segs.split_at(half);
        let l = self.build(left, offset, leaf);
        let r = self.build(right, offset + half, leaf);
        let (a, b) = (&self.nodes[l], &self.nodes[r]);
        let lo = (a.centre - DVec3::splat(a.radius)).min(b.centre - DVec3::splat(b.radius));
        let hi = (a.centre + DVec3::splat(a.radius)).max(b.centre + DVec3::splat(b.radius));
        let centre = 0.5 * (lo + hi);
        let radius =
            ((a.centre - centre).length() + a.radius).max((b.centre - centre).length() + b.radius);
        let moments = a
            .moments
            .shifted(centre - a.centre)
            .add(&b.moments.shifted(centre - b.centre));
        let max_core = a.max_core.max(b.max_core);
        let uniform_core = a.uniform_core.filter(|&c| b.uniform_core == Some(c));
        let node = &mut self.nodes[index];
        node.centre = centre;
        node.radius = radius;
        node.max_core = max_core;
        node.uniform_core = uniform_core;
        node.children = Some((l, r));
        node.moments = moments;
        node.packed = moments.packed(centre, uniform_core);
        index
    }

    /// The near ranges (of the sorted segments), far nodes and cored far nodes for targets
    /// within `radius` of `centre` under the acceptance rule `rule`, written over `lists`
    /// (`stack` is the walk's, all reused).
    fn interactions(
        &self,
        centre: DVec3,
        radius: f64,
        rule: Rule,
        stack: &mut Vec<usize>,
        lists: &mut Interactions,
    ) {
        lists.near.clear();
        lists.far.clear();
        lists.far_cored.clear();
        if self.nodes.is_empty() {
            return;
        }
        stack.clear();
        stack.push(0);
        while let Some(k) = stack.pop() {
            let n = &self.nodes[k];
            let reach = (n.centre - centre).length() - radius;
            // (reach > 0: a cluster of zero radius at a target would expand about r = 0)
            let opened = reach > 0.0 && n.radius <= rule.theta * reach;
            if opened && reach - n.radius >= rule.clearance * n.max_core {
                lists.far.push(k);
            } else if opened && rule.cored && n.uniform_core.is_some() {
                lists.far_cored.push(k);
            } else if let Some((l, r)) = n.children {
                stack.push(r);
                stack.push(l);
            } else {
                lists.near.push(n.range.clone());
            }
        }
    }
}

/// Which expansion may take a cluster of segments as far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FarField {
    /// The singular expansion only, and only beyond [`CoreModel::far_field_clearance`] of the
    /// cluster's largest core radius: nearer clusters are opened down to direct sums.
    #[default]
    Singular,
    /// As `Singular`, and with Lamb-Oseen cores a cluster within the clearance whose segments
    /// share one core radius is taken by the cored expansion ([`cored_factors`]) under the
    /// opening angle alone. Other core models behave as `Singular` (Rankine's core factor has a
    /// kink at `rc`, Vatistas's a complex singularity at `|R| = rc`, so neither expands past
    /// the core).
    Cored,
}

/// The treecode's opening: the angle `theta` (0 < theta < 1) and the far-field expansion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Opening {
    /// The opening angle: a cluster is far when `rho_s <= theta (d - rho_t)`.
    pub theta: f64,
    /// Which expansion may take it.
    pub far_field: FarField,
}

impl From<f64> for Opening {
    /// The opening angle with the singular expansion.
    fn from(theta: f64) -> Self {
        Opening {
            theta,
            far_field: FarField::Singular,
        }
    }
}

/// The walk's acceptance rule for one evaluation: the opening angle, the singular expansion's
/// clearance and whether the cored expansion applies (an [`Opening`] for a core model).
#[derive(Debug, Clone, Copy)]
struct Rule {
    theta: f64,
    clearance: f64,
    cored: bool,
}

impl Rule {
    fn new(opening: Opening, core: CoreModel) -> Self {
        Rule {
            theta: opening.theta,
            clearance: core.far_field_clearance(),
            cored: opening.far_field == FarField::Cored && core == CoreModel::LambOseen,
        }
    }
}

/// One tree's interaction lists for one target leaf: ranges of sorted segments summed
/// directly, nodes taken by the singular expansion and nodes taken by the cored one.
#[derive(Debug, Default)]
struct Interactions {
    near: Vec<std::ops::Range<usize>>,
    far: Vec<usize>,
    far_cored: Vec<usize>,
}

/// What a treecode evaluation did.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct TreeStats {
    /// Target-segment pairs summed directly.
    pub near_pairs: u64,
    /// Target-cluster expansions evaluated (singular and cored).
    pub far_evaluations: u64,
    /// Of them, the cored expansions ([`FarField::Cored`]).
    pub cored_evaluations: u64,
    /// Target-segment pairs of a direct sum (targets x segments), for comparison.
    pub direct_pairs: u64,
}

impl std::ops::AddAssign for TreeStats {
    fn add_assign(&mut self, o: TreeStats) {
        self.near_pairs += o.near_pairs;
        self.far_evaluations += o.far_evaluations;
        self.cored_evaluations += o.cored_evaluations;
        self.direct_pairs += o.direct_pairs;
    }
}

/// Which kernels evaluate the near and far fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// f64, the reference kernels ([`segment_pair`](super::kernels::segment_pair),
    /// [`Moments::velocity`]).
    Reference,
    /// f32 SIMD ([`fast::segment_velocities_serial`], [`fast::multipole_velocities`]).
    Fast(SimdLevel),
}

/// Target leaves: the targets' indices grouped by recursive bisection ([`tree_order`], split
/// at full leaves, [`split_at_full_leaves`]; the leaves are the consecutive runs the same splits
/// give, every one of `leaf` targets but the last).
fn target_leaves(targets: &[DVec3], leaf: usize) -> Vec<Vec<usize>> {
    fn split(idx: &[u32], leaf: usize, out: &mut Vec<Vec<usize>>) {
        if idx.len() <= leaf {
            out.push(idx.iter().map(|&i| i as usize).collect());
            return;
        }
        let (l, r) = idx.split_at(split_at_full_leaves(idx.len(), leaf));
        split(l, leaf, out);
        split(r, leaf, out);
    }
    let mut out = Vec::new();
    if !targets.is_empty() {
        let leaf = leaf.max(1);
        split(
            &tree_order(targets.iter().copied(), leaf, split_at_full_leaves),
            leaf,
            &mut out,
        );
    }
    out
}

/// Velocities the segments induce at the targets by the treecode with the opening `opening`
/// (an angle 0 < theta < 1 alone, or an [`Opening`]; see the module documentation), target
/// leaves in parallel.
pub fn segment_velocities(
    segments: &[VortexSegment],
    targets: &[DVec3],
    core: CoreModel,
    opening: impl Into<Opening>,
    precision: Precision,
) -> (Vec<DVec3>, TreeStats) {
    evaluate(
        &SourceTree::new(segments, LEAF_SOURCES),
        targets,
        core,
        opening,
        precision,
    )
}

/// Velocities the tree's segments induce at the targets (as [`segment_velocities`], for a tree
/// built once and evaluated at several target sets).
pub fn evaluate(
    tree: &SourceTree,
    targets: &[DVec3],
    core: CoreModel,
    opening: impl Into<Opening>,
    precision: Precision,
) -> (Vec<DVec3>, TreeStats) {
    evaluate_trees(&[tree], targets, core, opening, precision)
}

/// The velocities that the segments of several trees together induce at the targets: each
/// target leaf walks every tree and sums their near segments and far clusters in one pass (the
/// leaves and their kernels shared, as if the trees were one set of sources).
pub fn evaluate_trees(
    trees: &[&SourceTree],
    targets: &[DVec3],
    core: CoreModel,
    opening: impl Into<Opening>,
    precision: Precision,
) -> (Vec<DVec3>, TreeStats) {
    let leaves = target_leaves(targets, LEAF_TARGETS);
    let rule = Rule::new(opening.into(), core);
    let per_leaf: Vec<(Vec<DVec3>, TreeStats)> = leaves
        .par_iter()
        .map(|leaf| {
            LEAF_SCRATCH.with_borrow_mut(|scratch| {
                scratch.points.clear();
                scratch.points.extend(leaf.iter().map(|&i| targets[i]));
                let (centre, radius) = enclosing(scratch.points.iter().copied());
                scratch
                    .lists
                    .resize_with(trees.len(), Interactions::default);
                for (tree, lists) in trees.iter().zip(&mut scratch.lists) {
                    tree.interactions(centre, radius, rule, &mut scratch.stack, lists);
                }
                let lists = &scratch.lists[..trees.len()];
                let near_count: usize = lists
                    .iter()
                    .flat_map(|l| l.near.iter().map(|r| r.len()))
                    .sum();
                let far_count: usize = lists.iter().map(|l| l.far.len()).sum();
                let cored_count: usize = lists.iter().map(|l| l.far_cored.len()).sum();
                let stats = TreeStats {
                    near_pairs: (near_count * leaf.len()) as u64,
                    far_evaluations: ((far_count + cored_count) * leaf.len()) as u64,
                    cored_evaluations: (cored_count * leaf.len()) as u64,
                    direct_pairs: 0,
                };
                let u = match precision {
                    Precision::Fast(level) => fast_leaf(trees, scratch, core, level),
                    Precision::Reference => reference_leaf(trees, scratch, core),
                };
                (u, stats)
            })
        })
        .collect();
    let mut out = vec![DVec3::ZERO; targets.len()];
    let mut stats = TreeStats {
        direct_pairs: trees
            .iter()
            .map(|t| (t.sorted.len() * targets.len()) as u64)
            .sum(),
        ..TreeStats::default()
    };
    for (leaf, (u, s)) in leaves.iter().zip(per_leaf) {
        stats += s;
        for (&i, v) in leaf.iter().zip(u) {
            out[i] = v;
        }
    }
    (out, stats)
}

thread_local! {
    /// Each thread's buffers for the target leaves it evaluates, kept from call to call (they
    /// grow to the largest leaf's lists once, then stop allocating).
    static LEAF_SCRATCH: std::cell::RefCell<LeafScratch> =
        std::cell::RefCell::new(LeafScratch::default());
}

/// What one thread reuses from one target leaf to the next: the leaf's points, the walk's stack,
/// each tree's interaction lists, and the fast path's gathered sources, packed targets and
/// kernel outputs.
#[derive(Default)]
struct LeafScratch {
    points: Vec<DVec3>,
    stack: Vec<usize>,
    lists: Vec<Interactions>,
    gathered: SegmentsSoa,
    clusters: Vec<[f32; CLUSTER_FLOATS]>,
    cored_clusters: Vec<[f32; CLUSTER_FLOATS]>,
    targets: fast::TargetsSoa,
    near_u: Vec<[f32; 3]>,
    far_u: Vec<[f32; 3]>,
    cored_u: Vec<[f32; 3]>,
}

/// The leaf's velocities from the interaction lists in `scratch` (one per tree), f64 kernels.
fn reference_leaf(trees: &[&SourceTree], scratch: &LeafScratch, core: CoreModel) -> Vec<DVec3> {
    scratch
        .points
        .iter()
        .map(|&p| {
            trees
                .iter()
                .zip(&scratch.lists)
                .map(|(tree, lists)| {
                    let direct: DVec3 = lists
                        .near
                        .iter()
                        .flat_map(|r| &tree.sorted[r.clone()])
                        .map(|s| s.velocity_at(p, core))
                        .sum();
                    let expanded: DVec3 = lists
                        .far
                        .iter()
                        .map(|&k| tree.nodes[k].moments.velocity(tree.nodes[k].centre, p))
                        .sum();
                    let cored: DVec3 = lists
                        .far_cored
                        .iter()
                        .map(|&k| {
                            let n = &tree.nodes[k];
                            let rc = n.uniform_core.expect("a cored far node has one core");
                            n.moments.velocity_cored(n.centre, p, 1.0 / (rc * rc))
                        })
                        .sum();
                    direct + expanded + cored
                })
                .sum()
        })
        .collect()
}

/// The same with the f32 SIMD kernels: every tree's near segments gathered into one list and its
/// far clusters into two (singular and cored), each summed by one kernel call.
fn fast_leaf(
    trees: &[&SourceTree],
    scratch: &mut LeafScratch,
    core: CoreModel,
    level: SimdLevel,
) -> Vec<DVec3> {
    let s = scratch;
    s.targets.fill(
        s.points
            .iter()
            .map(|p| [p.x as f32, p.y as f32, p.z as f32]),
    );
    s.gathered.clear();
    s.clusters.clear();
    s.cored_clusters.clear();
    for (tree, lists) in trees.iter().zip(&s.lists) {
        for r in &lists.near {
            s.gathered.extend_from(&tree.soa, r.clone());
        }
        s.clusters
            .extend(lists.far.iter().map(|&k| tree.nodes[k].packed));
        s.cored_clusters
            .extend(lists.far_cored.iter().map(|&k| tree.nodes[k].packed));
    }
    fast::segment_velocities_serial(&s.gathered, &s.targets, core, level, &mut s.near_u);
    fast::multipole_velocities(&s.clusters, &s.targets, level, &mut s.far_u);
    fast::multipole_velocities_cored(&s.cored_clusters, &s.targets, level, &mut s.cored_u);
    s.near_u
        .iter()
        .zip(&s.far_u)
        .zip(&s.cored_u)
        .map(|((a, b), c)| {
            DVec3::new(
                f64::from(a[0] + b[0] + c[0]),
                f64::from(a[1] + b[1] + c[1]),
                f64::from(a[2] + b[2] + c[2]),
            )
        })
        .collect()
}

/// The fast path's packing of segments (as [`super::segments_soa`]).
fn segments_soa_of(segments: &[VortexSegment]) -> SegmentsSoa {
    let packed: Vec<super::layout::GpuSegment> = segments.iter().map(super::pack_segment).collect();
    super::segments_soa(&packed)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The target leaves partition the targets, every leaf but one is full, and each leaf's
    /// targets lie on one side of every split above it (a leaf is a compact group: here a line of
    /// points whose leaves must be runs of consecutive points).
    #[test]
    fn target_leaves_are_full_and_compact() {
        for n in [1, 31, 32, 33, 64, 65, 100, 2057] {
            let points: Vec<DVec3> = (0..n).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
            let leaves = target_leaves(&points, LEAF_TARGETS);
            let mut seen: Vec<usize> = leaves.iter().flatten().copied().collect();
            seen.sort_unstable();
            assert_eq!(seen, (0..n).collect::<Vec<_>>(), "n = {n}");
            let short = leaves.iter().filter(|l| l.len() != LEAF_TARGETS).count();
            assert!(short <= 1, "n = {n}: {short} leaves not full");
            for leaf in &leaves {
                let (lo, hi) = (leaf.iter().min().unwrap(), leaf.iter().max().unwrap());
                assert_eq!(hi - lo + 1, leaf.len(), "n = {n}: a leaf is not a run");
            }
        }
    }
}
