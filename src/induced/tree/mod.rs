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

mod moments;

pub use moments::{Moments, cored_factors, singular_factors};

use super::VortexSegment;
use super::fast::{self, CLUSTER_FLOATS, SegmentsSoa, SimdLevel};
use super::kernels::CoreModel;
use glam::DVec3;
use rayon::prelude::*;

/// Sources per leaf of the source tree.
pub const LEAF_SOURCES: usize = 32;
/// Targets per leaf of the target tree (two 16-lane blocks of the fast path, four of 8).
pub const LEAF_TARGETS: usize = 32;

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
            let within_angle = reach > 0.0 && n.radius <= rule.theta * reach;
            if within_angle && reach - n.radius >= rule.clearance * n.max_core {
                lists.far.push(k);
            } else if within_angle && rule.cored && n.uniform_core.is_some() {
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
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
