//! The treecode's scaling benchmark (issue 23, item 3): the cost of one free-wake evaluation (the
//! velocity every wake node needs to convect) against the number of wake segments, from a
//! thousand to a million, on the fast CPU path at the benchmark's opening angle
//! ([`super::TREECODE_THETA`]), with the exponent fitted above 10^4 segments and the memory per
//! segment.
//!
//! The wake is a sheet like the one a plunging plate sheds (the peer's U5): a ring lattice of
//! `SPAN_NODES` nodes across and as many rows downstream as the size asks, its rows displaced up
//! and down along a sine of 50 mm wavelength and 10 mm amplitude (the wake of the plunge) and
//! rolled up at the tips by a quarter of the amplitude; the rings' circulation varies along the
//! sheet as a shed wake's does and is elliptic across it (the segments carry the rings' net);
//! core 1 mm (Lamb-Oseen). Three spacings ([`Spacing`]): `coarse`, rows 1 mm apart on a 0.2 m
//! span (elements 1 x 5 mm, larger than the core), and `fine`, rows 0.25 mm apart on a 50 mm span
//! (elements 0.25 x 1.25 mm, smaller than the core: 160 strips on the butterfly's 49 mm wing and
//! 640 steps a wingbeat at 1 m/s shed rows 0.26 mm apart), both growing longer with the size;
//! and `refined`, one 0.1 x 0.05 m sheet whose elements shrink as the size grows, as refining a
//! wing shrinks its wake's (where the clearance rule of the cored kernel keeps a neighbourhood of
//! fixed size near, holding ever more segments). The targets are the sheet's nodes. One
//! evaluation is the tree's build plus the walk of every target leaf, as a time step of the free
//! wake does it.
//!
//! Memory per segment: what the evaluation holds, counted from its containers' capacities (the
//! segments and the nodes as the engine keeps them, the tree's nodes, sorted copy and packed
//! columns, the velocities), over the segments; the allocator's own overhead is not counted.

use super::TREECODE_THETA;
use crate::induced::fast::SimdLevel;
use crate::induced::tree::{FarField, LEAF_SOURCES, Opening, Precision, SourceTree, evaluate};
use crate::induced::{CoreModel, VortexSegment};
use glam::DVec3;
use serde::Serialize;
use std::time::Instant;

/// Nodes across the sheet's span.
const SPAN_NODES: usize = 41;

/// The sheet's element spacing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    /// Elements 1 x 5 mm, larger than the 1 mm core.
    Coarse,
    /// Elements 0.25 x 1.25 mm, smaller than the core.
    Fine,
    /// One sheet 0.1 m long and 0.05 m across, refined: square elements that shrink as the
    /// size grows (0.9 mm at 10^4 segments, 0.1 mm at 10^6), as refining a wing's strips and
    /// steps shrinks its wake's.
    Refined,
}

/// A sheet's nodes: rows downstream, nodes across, their spacing and the span, m.
#[derive(Debug, Clone, Copy)]
struct Layout {
    rows: usize,
    span_nodes: usize,
    dx: f64,
    span: f64,
}

impl Spacing {
    /// The layout of a sheet of about `n` segments.
    fn layout(self, n: usize) -> Layout {
        let along = |span_nodes: usize| (n / (2 * span_nodes - 1)).max(2);
        match self {
            Spacing::Coarse => Layout {
                rows: along(SPAN_NODES),
                span_nodes: SPAN_NODES,
                dx: 1e-3,
                span: 0.2,
            },
            Spacing::Fine => Layout {
                rows: along(SPAN_NODES),
                span_nodes: SPAN_NODES,
                dx: 0.25e-3,
                span: 0.05,
            },
            Spacing::Refined => {
                // rows = 2 x span nodes, about 4 span_nodes^2 segments
                let span_nodes = ((n as f64 / 4.0).sqrt().round() as usize).max(3);
                let rows = 2 * span_nodes;
                Layout {
                    rows,
                    span_nodes,
                    dx: 0.1 / (rows - 1) as f64,
                    span: 0.05,
                }
            }
        }
    }
}

/// One size.
#[derive(Debug, Clone, Serialize)]
pub struct ScalingRow {
    /// The sheet's spacing.
    pub spacing: Spacing,
    /// The far-field expansion the walk was allowed.
    pub far_field: FarField,
    /// The opening angle.
    pub theta: f64,
    /// Wake segments (sources).
    pub segments: usize,
    /// Wake nodes (targets).
    pub targets: usize,
    /// Seconds to build the source tree.
    pub build_s: f64,
    /// Seconds to evaluate it at every target.
    pub evaluate_s: f64,
    /// Segment-target pairs summed directly (near field).
    pub near_pairs: u64,
    /// Cluster expansions evaluated (far field).
    pub far_evaluations: u64,
    /// Of them, cored expansions ([`FarField::Cored`]).
    pub cored_evaluations: u64,
    /// Pairs a direct sum would take.
    pub direct_pairs: u64,
    /// Bytes the evaluation holds per segment (segments, targets, the tree, the velocities).
    pub bytes_per_segment: f64,
    /// The largest error over 256 targets spread evenly over the sheet against the
    /// f64 direct sum, relative to the RMS speed of the direct sum there.
    pub max_error_over_rms: f64,
}

/// Targets, evenly strided over the sheet's nodes, at which each row's velocities are checked
/// against the f64 direct sum.
pub(super) const ACCURACY_TARGETS: usize = 256;

/// A sheet with the f64 direct sum at [`ACCURACY_TARGETS`] of its nodes, evenly strided: made
/// once a size and shared by every walk (the direct sum is the costly part).
struct SampledSheet {
    segments: Vec<VortexSegment>,
    targets: Vec<DVec3>,
    /// The sampled nodes' indices and the direct sum there.
    sample: Vec<(usize, DVec3)>,
}

impl SampledSheet {
    /// The sheet of `layout` and its direct sum at the sampled nodes (in parallel).
    fn new(layout: Layout) -> Self {
        use rayon::prelude::*;
        let (segments, targets) = sheet(layout);
        let stride = targets.len().div_ceil(ACCURACY_TARGETS).max(1);
        let indices: Vec<usize> = (0..targets.len()).step_by(stride).collect();
        let sample = indices
            .par_iter()
            .map(|&i| {
                let exact: DVec3 = segments
                    .iter()
                    .map(|s| s.velocity_at(targets[i], CoreModel::LambOseen))
                    .sum();
                (i, exact)
            })
            .collect();
        SampledSheet {
            segments,
            targets,
            sample,
        }
    }

    /// The largest error of the velocities `u` (one per node) at the sampled nodes, over the
    /// RMS speed of the direct sum there.
    fn max_error_over_rms(&self, u: &[DVec3]) -> f64 {
        let rms = (self
            .sample
            .iter()
            .map(|(_, e)| e.length_squared())
            .sum::<f64>()
            / self.sample.len().max(1) as f64)
            .sqrt();
        self.sample
            .iter()
            .map(|&(i, e)| (e - u[i]).length())
            .fold(0.0, f64::max)
            / rms
    }
}

/// The scaling benchmark's result.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Scaling {
    /// Per spacing and size, smallest first.
    pub rows: Vec<ScalingRow>,
    /// Per spacing and walk (far field, opening angle), the exponent `p` of `time = c N^p` fitted by least squares on `log t`
    /// against `log N` over the sizes from 10^4 segments (at least two), build and evaluation
    /// together.
    pub exponent_above_1e4: Vec<(Spacing, FarField, f64, f64)>,
}

/// The sheet of `layout`: its segments (the net of the rings' edges) and its nodes.
fn sheet(layout: Layout) -> (Vec<VortexSegment>, Vec<DVec3>) {
    let Layout {
        rows,
        span_nodes,
        dx,
        span,
    } = layout;
    let (wavelength, amplitude) = (0.05, 0.01);
    let node = |i: usize, j: usize| {
        let x = i as f64 * dx;
        let s = j as f64 / (span_nodes - 1) as f64;
        let y = (s - 0.5) * span;
        // the tips rolled up by a quarter of the amplitude
        let tip = (2.0 * s - 1.0).powi(4);
        let z = amplitude * (std::f64::consts::TAU * x / wavelength).sin() + 0.25 * amplitude * tip;
        DVec3::new(x, y, z)
    };
    // ring (i, j) between rows i, i + 1 and columns j, j + 1: shed as the plunge's circulation
    // changes, elliptic across the span
    let ring = |i: isize, j: isize| {
        if i < 0 || j < 0 || i as usize + 1 >= rows || j as usize + 1 >= span_nodes {
            return 0.0;
        }
        let s = (j as f64 + 0.5) / (span_nodes - 1) as f64;
        let x = (i as f64 + 0.5) * dx;
        0.01 * (std::f64::consts::TAU * x / wavelength).cos()
            * (1.0 - (2.0 * s - 1.0).powi(2)).sqrt()
    };
    let mut nodes = Vec::with_capacity(rows * span_nodes);
    for i in 0..rows {
        for j in 0..span_nodes {
            nodes.push(node(i, j));
        }
    }
    let segment = |a: DVec3, b: DVec3, circulation: f64| VortexSegment {
        start: a,
        end: b,
        circulation,
        core_radius: 1e-3,
    };
    let mut segments = Vec::with_capacity(2 * rows * span_nodes);
    for i in 0..rows {
        for j in 0..span_nodes {
            let (ii, jj) = (i as isize, j as isize);
            if j + 1 < span_nodes {
                // across, (i, j) -> (i, j + 1): ring i's leading edge, ring i - 1's trailing one
                segments.push(segment(
                    node(i, j),
                    node(i, j + 1),
                    ring(ii, jj) - ring(ii - 1, jj),
                ));
            }
            if i + 1 < rows {
                // downstream, (i, j) -> (i + 1, j): ring j - 1's right side, ring j's left
                segments.push(segment(
                    node(i, j),
                    node(i + 1, j),
                    ring(ii, jj - 1) - ring(ii, jj),
                ));
            }
        }
    }
    (segments, nodes)
}

/// A walk of the tree: its far-field expansion and opening angle.
type Walk = (FarField, f64);

/// The walks each sheet is evaluated with: the singular far field at the benchmark's angle, the
/// cored one at the same angle, and the cored one at 0.3, where its error on the refined sheet
/// falls below the singular walk's at the benchmark's angle.
const WALKS: [Walk; 3] = [
    (FarField::Singular, TREECODE_THETA),
    (FarField::Cored, TREECODE_THETA),
    (FarField::Cored, 0.3),
];

/// One evaluation of the sheet (of `spacing`) by the walk: the tree's build and every target
/// leaf's walk, timed, then checked against the sheet's direct sum.
fn row(
    sheet: &SampledSheet,
    spacing: Spacing,
    (far_field, theta): Walk,
    level: SimdLevel,
) -> ScalingRow {
    let SampledSheet {
        segments, targets, ..
    } = sheet;
    let t0 = Instant::now();
    let tree = SourceTree::new(segments, LEAF_SOURCES);
    let build_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let (u, stats) = evaluate(
        &tree,
        targets,
        CoreModel::LambOseen,
        Opening { theta, far_field },
        Precision::Fast(level),
    );
    let evaluate_s = t1.elapsed().as_secs_f64();
    let bytes = segments.capacity() * std::mem::size_of::<VortexSegment>()
        + (targets.capacity() + u.capacity()) * std::mem::size_of::<DVec3>()
        + tree.memory_bytes();
    let max_error_over_rms = sheet.max_error_over_rms(&u);
    ScalingRow {
        spacing,
        far_field,
        theta,
        segments: segments.len(),
        targets: targets.len(),
        build_s,
        evaluate_s,
        near_pairs: stats.near_pairs,
        far_evaluations: stats.far_evaluations,
        cored_evaluations: stats.cored_evaluations,
        direct_pairs: stats.direct_pairs,
        bytes_per_segment: bytes as f64 / segments.len() as f64,
        max_error_over_rms,
    }
}

/// The least-squares slope of `log t` against `log N` over the rows from 10^4 segments.
fn exponent(rows: &[&ScalingRow]) -> Option<f64> {
    let fit: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.segments >= 10_000)
        .map(|r| ((r.segments as f64).ln(), (r.build_s + r.evaluate_s).ln()))
        .collect();
    (fit.len() >= 2).then(|| {
        let n = fit.len() as f64;
        let (mx, my) = (
            fit.iter().map(|p| p.0).sum::<f64>() / n,
            fit.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let sxy: f64 = fit.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = fit.iter().map(|p| (p.0 - mx).powi(2)).sum();
        sxy / sxx
    })
}

/// Runs the benchmark at the given sizes (segments), both spacings; `log` receives a line per
/// size.
pub(super) fn scaling(sizes: &[usize], log: &mut dyn FnMut(&str)) -> Scaling {
    let level = SimdLevel::detect();
    let mut rows = Vec::new();
    let mut exponent_above_1e4 = Vec::new();
    for spacing in [Spacing::Coarse, Spacing::Fine, Spacing::Refined] {
        let mut per_walk: Vec<Vec<ScalingRow>> = WALKS.iter().map(|_| Vec::new()).collect();
        for &n in sizes {
            let sheet = SampledSheet::new(spacing.layout(n));
            for (walk, walk_rows) in WALKS.into_iter().zip(&mut per_walk) {
                let (far_field, theta) = walk;
                let r = row(&sheet, spacing, walk, level);
                log(&format!(
                    "treecode scaling ({spacing:?}, {far_field:?}, theta {theta}): {} segments, {} targets: build {:.3} s, evaluate {:.3} s ({} near pairs, {} far evaluations of which {} cored; a direct sum {} pairs); error {:.2e} of the rms speed",
                    r.segments,
                    r.targets,
                    r.build_s,
                    r.evaluate_s,
                    r.near_pairs,
                    r.far_evaluations,
                    r.cored_evaluations,
                    r.direct_pairs,
                    r.max_error_over_rms
                ));
                walk_rows.push(r);
            }
        }
        for ((far_field, theta), walk_rows) in WALKS.into_iter().zip(per_walk) {
            if let Some(p) = exponent(&walk_rows.iter().collect::<Vec<_>>()) {
                exponent_above_1e4.push((spacing, far_field, theta, p));
            }
            rows.extend(walk_rows);
        }
    }
    Scaling {
        rows,
        exponent_above_1e4,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sheet_has_the_segments_asked_for_and_closes_its_rings() {
        for spacing in [Spacing::Fine, Spacing::Refined] {
            let layout = spacing.layout(10_000);
            let (segments, nodes) = sheet(layout);
            assert!(
                (segments.len() as f64 / 10_000.0 - 1.0).abs() < 0.03,
                "{spacing:?}: {}",
                segments.len()
            );
            assert_eq!(nodes.len(), layout.rows * layout.span_nodes);
        }
        let (segments, nodes) = sheet(Spacing::Refined.layout(10_000));
        // every node: the circulation in equals the circulation out (the sheet is rings)
        let mut net = std::collections::HashMap::new();
        for s in &segments {
            let key = |p: DVec3| ((p.x * 1e6).round() as i64, (p.y * 1e6).round() as i64);
            *net.entry(key(s.start)).or_insert(0.0) -= s.circulation;
            *net.entry(key(s.end)).or_insert(0.0) += s.circulation;
        }
        for p in &nodes {
            let k = ((p.x * 1e6).round() as i64, (p.y * 1e6).round() as i64);
            assert!(net[&k].abs() < 1e-12, "{p:?}: {}", net[&k]);
        }
    }
}
