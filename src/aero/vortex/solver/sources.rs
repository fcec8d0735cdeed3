//! Where the method's vortices are: the lattices placed in the world, the segments of their
//! bound rings and wakes (as lists for the engine, cached while the wakes are unchanged), and
//! the induced velocity of what each wing sees at any points.

use super::*;

/// Segments of a ring grid with net circulations: `nodes` has `rows` rows of `cols` nodes,
/// `gamma` `rows - 1` rows of `cols - 1` strengths. Spanwise segment at node row r: net
/// `g[r] - g[r-1]`; chordwise segment at column j between rows r and r+1: `g[r][j-1] - g[r][j]`.
/// `strips` picks the columns of ring strips whose spanwise segments are wanted (all of them:
/// `0..cols - 1`; one strip of the 2-D mode: `j..j + 1`, with `legs` off). Every segment gets
/// `core_radius`, except the spanwise segments of the last node row, which get `last_row_core`
/// where it is given (a bound lattice's trailing-edge line: see [`VortexSettings::trailing_edge_core`]).
#[expect(
    clippy::too_many_arguments,
    reason = "the grid, its strengths and what to take from it"
)]
fn grid_segments(
    node: &impl Fn(usize, usize) -> DVec3,
    rows: usize,
    cols: usize,
    gamma: &impl Fn(usize, usize) -> f64,
    legs: bool,
    strips: std::ops::Range<usize>,
    row_core: &impl Fn(usize) -> f64,
    last_row_core: Option<f64>,
    out: &mut Vec<VortexSegment>,
) {
    let g = |r: isize, j: isize| -> f64 {
        if r < 0 || j < 0 || r as usize >= rows - 1 || j as usize >= cols - 1 {
            0.0
        } else {
            gamma(r as usize, j as usize)
        }
    };
    for r in 0..rows {
        for j in strips.clone() {
            let net = g(r as isize, j as isize) - g(r as isize - 1, j as isize);
            if net != 0.0 {
                out.push(VortexSegment {
                    start: node(r, j),
                    end: node(r, j + 1),
                    circulation: net,
                    core_radius: last_row_core
                        .filter(|_| r == rows - 1)
                        .unwrap_or_else(|| row_core(r)),
                });
            }
        }
    }
    if legs {
        for r in 0..rows - 1 {
            for j in 0..cols {
                let net = g(r as isize, j as isize - 1) - g(r as isize, j as isize);
                if net != 0.0 {
                    out.push(VortexSegment {
                        start: node(r, j),
                        end: node(r + 1, j),
                        circulation: net,
                        core_radius: 0.5 * (row_core(r) + row_core(r + 1)),
                    });
                }
            }
        }
    }
}

/// The core radius of side `k` (0 leading, 1 tip-side leg, 2 trailing, 3 root-side leg, in
/// the ring's circulation sense) of ring row `ri` of lattice `l`: `trailing_edge_core` for the
/// last row's trailing side (see [`VortexSettings::trailing_edge_core`]), none elsewhere.
pub(super) fn ring_side_core(l: &Lattice, ri: usize, k: usize, trailing_edge_core: f64) -> f64 {
    if ri + 1 == l.nc && k == 2 {
        trailing_edge_core
    } else {
        0.0
    }
}

/// A particle engine call, its wall time added to `timings.engine` (no sources cost nothing).
pub(super) fn timed_particles(
    engine: &mut Engine,
    timings: &mut StageTimings,
    particles: &[VortexParticle],
    targets: &[DVec3],
) -> Result<Vec<DVec3>, EngineError> {
    if particles.is_empty() {
        return Ok(vec![DVec3::ZERO; targets.len()]);
    }
    let start = Instant::now();
    let u = engine.particle_velocities(&mut ParticleSources::new(particles), targets);
    timings.engine += start.elapsed().as_secs_f64();
    u
}

/// Adds `b` to `a` element by element.
pub(super) fn add_into(a: &mut [DVec3], b: Vec<DVec3>) {
    for (x, y) in a.iter_mut().zip(b) {
        *x += y;
    }
}

/// An engine call, its wall time added to `timings.engine`.
fn timed_engine(
    engine: &mut Engine,
    timings: &mut StageTimings,
    core: CoreModel,
    segs: &[VortexSegment],
    targets: &[DVec3],
) -> Result<Vec<DVec3>, EngineError> {
    let start = Instant::now();
    let u = engine.segment_velocities(&mut SegmentSources::new(segs), targets, core);
    timings.engine += start.elapsed().as_secs_f64();
    u
}

impl VortexSolver {
    /// The lattices placed in the world for `motion`: nodes, collocation points, their
    /// velocities and the elements' normals, the shape change applied.
    pub(super) fn world(&self, motion: &StepMotion) -> Vec<WorldWing> {
        let frames = motion.frames;
        let deform = |p: DVec3, edges: (f64, f64)| -> (DVec3, DVec3) {
            motion
                .deformation
                .and_then(|d| d(p, edges.0, edges.1))
                .unwrap_or((p, DVec3::ZERO))
        };
        self.lattices
            .iter()
            .zip(frames)
            .map(|(l, f)| {
                let (mut ring, mut ring_velocity) = (
                    Vec::with_capacity(l.ring_nodes.len()),
                    Vec::with_capacity(l.ring_nodes.len()),
                );
                for (k, p) in l.ring_nodes.iter().enumerate() {
                    let (q, v_body) = deform(*p, l.local_edges(k % (l.ns + 1), false));
                    ring.push(f.point(q));
                    ring_velocity.push(f.rotation * v_body);
                }
                let mut normal = Vec::with_capacity(l.len());
                for i in 0..l.nc {
                    for j in 0..l.ns {
                        let a = ring[l.node_index(i, j)];
                        let b = ring[l.node_index(i, j + 1)];
                        let c = ring[l.node_index(i + 1, j + 1)];
                        let d = ring[l.node_index(i + 1, j)];
                        normal.push((c - a).cross(d - b).normalize());
                    }
                }
                let (mut colloc, mut colloc_velocity) =
                    (Vec::with_capacity(l.len()), Vec::with_capacity(l.len()));
                for (k, p) in l.collocation.iter().enumerate() {
                    let (q, v_body) = deform(*p, l.local_edges(k % l.ns, true));
                    colloc.push(f.point(q));
                    colloc_velocity.push(f.point_velocity(q) + f.rotation * v_body);
                }
                // the relative closure: the last node row 0.25 dt (U - v_TE) behind the trailing
                // edge (after the normals, which are the elements' own)
                if self.options.relative_closure {
                    let (air, dt) = (motion.air_velocity, motion.dt);
                    for j in 0..=l.ns {
                        let k = l.node_index(l.nc, j);
                        let edge = DVec3::new(l.edges_x[j].1, l.ring_nodes[k].y, 0.0);
                        let (q, v_body) = deform(edge, l.local_edges(j, false));
                        let v_edge = f.point_velocity(q) + f.rotation * v_body;
                        ring[k] =
                            f.point(q) + TrailingEdgeClosure::STEP_FRACTION * dt * (air - v_edge);
                        ring_velocity[k] = f.rotation * v_body;
                    }
                }
                WorldWing {
                    colloc,
                    colloc_velocity,
                    ring,
                    ring_velocity,
                    normal,
                }
            })
            .collect()
    }

    /// Segments of wing `w`'s bound rings with the current strengths.
    pub(super) fn bound_segments(
        &self,
        w: usize,
        world: &WorldWing,
        legs: bool,
        out: &mut Vec<VortexSegment>,
    ) {
        self.bound_strips(w, world, legs, 0..self.lattices[w].ns, out);
    }

    /// Segments of wing `w`'s bound rings in the strips `strips` (their spanwise segments, and
    /// the legs when `legs`).
    pub(super) fn bound_strips(
        &self,
        w: usize,
        world: &WorldWing,
        legs: bool,
        strips: std::ops::Range<usize>,
        out: &mut Vec<VortexSegment>,
    ) {
        let l = &self.lattices[w];
        let gam = &self.state.gamma[w];
        grid_segments(
            &|r, j| world.ring[l.node_index(r, j)],
            l.nc + 1,
            l.ns + 1,
            &|r, j| gam[r * l.ns + j],
            legs,
            strips,
            &|_| 0.0,
            Some(self.trailing_edge_core()),
            out,
        );
    }

    /// Segments of wing `w`'s wake.
    pub(super) fn wake_segments(
        &self,
        w: usize,
        world: &WorldWing,
        legs: bool,
        out: &mut Vec<VortexSegment>,
    ) {
        self.wake_strips(w, world, legs, 0..self.lattices[w].ns, out);
    }

    /// The wake segments of `wings` (in that order; with their legs when `legs`), the list
    /// of an earlier call while the wakes have not been shed since and the wings' trailing
    /// edges have not moved (the same list, so the treecode's tree built from it serves again).
    pub(super) fn wake_list(
        &mut self,
        wings: &[usize],
        world: &[WorldWing],
        legs: bool,
    ) -> Arc<Vec<VortexSegment>> {
        let trailing_edges: Vec<DVec3> = wings
            .iter()
            .flat_map(|&w| {
                let l = &self.lattices[w];
                (0..=l.ns).map(move |j| world[w].ring[l.node_index(l.nc, j)])
            })
            .collect();
        let core_radius = self.settings.wake_core_radius;
        if let Some(kept) = self.cache.wake_list.as_ref().filter(|k| {
            k.generation == self.state.wake_generation
                && k.wings == wings
                && k.legs == legs
                && k.core_radius == core_radius
                && k.trailing_edges == trailing_edges
        }) {
            return kept.segments.clone();
        }
        let mut segments = Vec::new();
        for &w in wings {
            self.wake_segments(w, &world[w], legs, &mut segments);
            // the remeshed old wake's sticks are segments as they stand (3-D wakes only)
            segments.extend(self.state.wakes[w].sticks.iter().map(|s| s.segment));
        }
        let segments = Arc::new(segments);
        self.cache.wake_list = Some(WakeList {
            generation: self.state.wake_generation,
            wings: wings.to_vec(),
            legs,
            core_radius,
            trailing_edges,
            segments: segments.clone(),
        });
        segments
    }

    /// The wings that wing `t` sees (all of them for `None`).
    pub(super) fn seen_by(&self, t: Option<usize>) -> Vec<usize> {
        (0..self.lattices.len())
            .filter(|&w| t.is_none_or(|t| self.sees(t, w)))
            .collect()
    }

    /// Segments of wing `w`'s wake in the strips `strips`.
    pub(super) fn wake_strips(
        &self,
        w: usize,
        world: &WorldWing,
        legs: bool,
        strips: std::ops::Range<usize>,
        out: &mut Vec<VortexSegment>,
    ) {
        let l = &self.lattices[w];
        let wake = &self.state.wakes[w];
        if wake.gamma.is_empty() {
            return;
        }
        let node = |r: usize, j: usize| {
            if r == 0 {
                world.ring[l.node_index(l.nc, j)]
            } else {
                wake.free_nodes[r - 1][j]
            }
        };
        grid_segments(
            &node,
            wake.gamma.len() + 1,
            l.ns + 1,
            &|r, j| wake.gamma[r][j],
            legs,
            strips,
            &|r| {
                if r == 0 {
                    self.settings.wake_core_radius
                } else {
                    self.wake_core_at_age(wake.node_age.get(r - 1).copied().unwrap_or(0.0))
                }
            },
            None,
            out,
        );
    }

    /// An engine call, timed.
    pub(super) fn induced(
        &mut self,
        segs: &[VortexSegment],
        targets: &[DVec3],
    ) -> Result<Vec<DVec3>, EngineError> {
        timed_engine(
            &mut self.engine,
            &mut self.stats.timings,
            self.settings.core,
            segs,
            targets,
        )
    }

    /// An engine call for sources that are (mostly) wakes: through the treecode when
    /// `far_field_theta` is set, its statistics added up; else [`Self::induced`]. Targets on the
    /// wings (`on_wings`: collocation and load points) use half the opening angle: a wing's
    /// drag is a small difference of large Kutta-Joukowski terms, and the far wake's error
    /// enters it directly (at the full angle U5's drag moved 0.9 %, at half 0.005 %).
    pub(super) fn induced_by_wakes(
        &mut self,
        segs: &Arc<Vec<VortexSegment>>,
        targets: &[DVec3],
        on_wings: bool,
    ) -> Result<Vec<DVec3>, EngineError> {
        let Some(opening) = self.wake_opening(on_wings) else {
            // direct sums (a GPU sums directly: no tree is built for it), on the list's sources
            // made once
            let start = Instant::now();
            if self
                .cache
                .wake_sources
                .as_ref()
                .is_none_or(|(made, _)| !Arc::ptr_eq(made, segs))
            {
                self.cache.wake_sources = Some((segs.clone(), SegmentSources::new(segs)));
            }
            let (_, sources) = self.cache.wake_sources.as_mut().expect("made above");
            let u = self
                .engine
                .segment_velocities(sources, targets, self.settings.core);
            self.stats.timings.engine += start.elapsed().as_secs_f64();
            return u;
        };
        let start = Instant::now();
        self.build_wake_tree(segs);
        let (_, sources) = self.cache.wake_tree.as_ref().expect("built above");
        let (u, stats) = self.engine.segment_velocities_treecode(
            sources,
            targets,
            self.settings.core,
            opening,
        )?;
        self.stats.timings.engine += start.elapsed().as_secs_f64();
        if let Some(st) = stats {
            self.stats.tree_stats += st;
        }
        Ok(u)
    }

    /// Builds the wakes' source tree for `segs` unless the last one was built from that list
    /// ([`Self::wake_list`] hands out one list for as long as it holds).
    pub(super) fn build_wake_tree(&mut self, segs: &Arc<Vec<VortexSegment>>) {
        if self
            .cache
            .wake_tree
            .as_ref()
            .is_none_or(|(built, _)| !Arc::ptr_eq(built, segs))
        {
            self.cache.wake_tree = Some((segs.clone(), SourceTree::new(segs, tree::LEAF_SOURCES)));
        }
    }

    pub(super) fn placed(&mut self, motion: &StepMotion) -> Vec<WorldWing> {
        let start = Instant::now();
        let w = self.world(motion);
        self.stats.timings.geometry += start.elapsed().as_secs_f64();
        w
    }

    /// Wake particles of the wings `target` sees (all wings for `None`).
    pub(super) fn particles_seen(&self, target: Option<usize>) -> Vec<VortexParticle> {
        self.seen_by(target)
            .into_iter()
            .flat_map(|w| self.state.wakes[w].particle_rows.iter().flatten().copied())
            .collect()
    }
}
