//! The unsteady vortex-lattice solver (Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed.,
//! section 13.12): ring strengths from zero normal flow at the collocation points with every
//! induced velocity counted (own rings, own wake, the other wing and its wake), the circulation of
//! the trailing-edge rings shed into the wake each step (Kelvin's theorem holds ring by ring), the
//! wake convected with the free stream (prescribed) or with the local velocity (free), and loads
//! from Kutta-Joukowski on every bound segment plus the unsteady term of Bernoulli's equation.

use super::lattice::{Lattice, TrailingEdgeClosure, WingFrame};
use crate::induced::kernels::{self, CoreModel, LAMB_OSEEN_ALPHA};
use crate::induced::tree::{self, FarField, Opening, SourceTree, TreeStats};
use crate::induced::{
    Engine, EngineError, ParticleSources, SegmentSources, VortexParticle, VortexSegment,
};
use glam::DVec3;
use nalgebra::{DMatrix, DVector};
use rayon::iter::{IndexedParallelIterator, IntoParallelRefIterator, ParallelIterator};
use std::sync::Arc;
use std::time::Instant;

mod checks;
mod loads;
mod remesh;
mod settings;
mod sources;
mod strips2d;
mod wake;

pub use checks::{Divergence, lattice_warnings};
pub use remesh::{
    CORE_OVER_SPACING, DROP_BELOW, ParticleRemesh, STICK_LENGTH_OVER_SPACING, WakeStick, m4_prime,
    remesh_sticks,
};
pub use settings::{StepMotion, VortexRunOptions, VortexSettings};
use sources::{add_into, ring_side_core, timed_particles};

/// The wake of one wing: rows of rings behind the trailing edge. Ring row `r` lies between node
/// row `r` and `r + 1`, where node row 0 is the current trailing-edge line of the lattice and node
/// row `r + 1` is `free_nodes[r]`.
#[derive(Debug, Clone, Default)]
pub struct WakeSheet {
    /// Convected node rows, `ns + 1` nodes each.
    pub free_nodes: Vec<Vec<DVec3>>,
    /// Ring strengths, `ns` per row, newest first.
    pub gamma: Vec<Vec<f64>>,
    /// Older rows turned into vortex particles, one group per former row, newest first.
    pub particle_rows: Vec<Vec<VortexParticle>>,
    /// The age of each of `free_nodes`' rows, s: the time since it left the trailing edge.
    pub node_age: Vec<f64>,
    /// The remeshed old wake ([`VortexSolver::set_particle_remesh`]): rows past
    /// `particle_after_rows` as sticks, remeshed every few steps (empty otherwise).
    pub sticks: Vec<WakeStick>,
}

/// Loads of one step.
#[derive(Debug, Clone, Default)]
pub struct VortexLoads {
    /// Force on each element, world, N (per wing).
    pub element_forces: Vec<Vec<DVec3>>,
    /// Where each element's force acts (its quarter-chord line's midpoint), world.
    pub element_points: Vec<Vec<DVec3>>,
    /// Pressure difference across each element, lower (ventral) minus upper (dorsal), Pa:
    /// positive where the element is pushed towards its dorsal side.
    pub element_pressure: Vec<Vec<f64>>,
    /// Total force on each wing, world, N.
    pub wing_force: Vec<DVec3>,
}

/// Wall time spent in each stage of the method, accumulated over the steps, s.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct StageTimings {
    /// Placing the lattices in the world.
    pub geometry: f64,
    /// Induced-velocity engine calls (wake at collocation points and load points, wake nodes).
    pub engine: f64,
    /// Of `engine`, the free wake's convection (every wake node's velocity).
    pub engine_convection: f64,
    /// Influence matrix and its LU solve.
    pub solve: f64,
    /// Bound-segment velocities (f64) and forces.
    pub loads: f64,
    /// Shedding and convecting the wake (less its engine call and the remeshing).
    pub wake: f64,
    /// Remeshing the old wake's particles ([`VortexSolver::set_particle_remesh`]).
    pub remesh: f64,
    /// Steps solved.
    pub steps: usize,
}

/// One wing in world coordinates at the current step.
struct WorldWing {
    ring: Vec<DVec3>,
    /// World velocity of each ring node relative to the rigid wing (shape change).
    ring_velocity: Vec<DVec3>,
    colloc: Vec<DVec3>,
    normal: Vec<DVec3>,
    colloc_velocity: Vec<DVec3>,
}

/// The wake segments of some wings as [`VortexSolver::wake_list`] last listed them, and what
/// they were listed from.
struct WakeList {
    /// The wakes' generation then.
    generation: u64,
    /// The wings whose wakes were listed, in order.
    wings: Vec<usize>,
    /// With their chordwise legs (the trailing vortices).
    legs: bool,
    /// The wake core radius, m.
    core_radius: f64,
    /// The wings' trailing-edge nodes: a wake's first node row, which moves with its wing.
    trailing_edges: Vec<DVec3>,
    segments: Arc<Vec<VortexSegment>>,
}

/// The unsteady vortex-lattice solver of a set of wings: their lattices and the method's
/// settings, the run's options, the state it carries between steps (wakes, ring strengths), its
/// caches and its statistics, each a type of its own.
pub struct VortexSolver {
    /// One lattice per wing.
    pub lattices: Vec<Lattice>,
    /// The method's settings.
    pub settings: VortexSettings,
    /// How the run drives the solver (shortcut, treecode, closure).
    options: VortexRunOptions,
    /// What the solver carries from step to step: the wakes and the ring strengths.
    state: WakeState,
    /// What it keeps to avoid recomputing (each entry valid while its key holds).
    cache: SolverCache,
    /// What it did: wall time per stage and counts.
    pub stats: SolverStats,
    engine: Engine,
}

/// The solver's state between steps.
#[derive(Debug, Clone)]
struct WakeState {
    /// One wake per wing ([`VortexSolver::wakes`]; only [`VortexSolver::shed`] changes them).
    wakes: Vec<WakeSheet>,
    /// Advanced every time [`VortexSolver::shed`] changes the wakes (the key of the wake list).
    wake_generation: u64,
    /// Ring strengths per wing (row-major, chordwise rows).
    gamma: Vec<Vec<f64>>,
    /// The strengths of the solve before (for `dGamma/dt`).
    gamma_prev: Option<Vec<Vec<f64>>>,
    /// Steps solved.
    steps: usize,
    /// Each wing's force at the last solve, N.
    last_wing_force: Vec<DVec3>,
}

/// Values kept while what they depend on holds.
#[derive(Default)]
struct SolverCache {
    /// The wake segments last listed, kept while the wakes and trailing edges stay as they were
    /// (one step's solve, loads and convection list the same wakes).
    wake_list: Option<WakeList>,
    /// The last source tree built and the segment list it was built from (the wing's
    /// collocation points, its load points and the wake nodes of one step see the same wakes,
    /// and [`VortexSolver::wake_list`] hands them the same list).
    wake_tree: Option<(Arc<Vec<VortexSegment>>, SourceTree)>,
    /// The same for direct sums: the engine's sources of the last list (packed once for the
    /// fast CPU path, uploaded once to a GPU).
    wake_sources: Option<(Arc<Vec<VortexSegment>>, SegmentSources)>,
    /// The influence matrix's LU factors, reused while they stay valid (see [`FactorKey`]).
    factors: Option<(FactorKey, nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>)>,
    /// Per wing: its own rings' velocity at its load points per unit strength (rigid wings).
    own_bound: Vec<Option<loads::OwnBoundInfluence>>,
    /// Reuse the factors when the key allows (on by default; tests compare with rebuilding).
    reuse_factors: bool,
}

/// What the solver did over the run.
#[derive(Debug, Clone, Copy, Default)]
pub struct SolverStats {
    /// Wall time per stage so far.
    pub timings: StageTimings,
    /// What the treecode did.
    pub tree_stats: TreeStats,
    /// Steps whose wakes were convected from one wing's velocities (the mirror shortcut).
    pub mirrored_sheds: usize,
    /// Influence matrices built and factorised.
    pub factorizations: usize,
    /// The most sticks the remeshed old wake held at once (all wings).
    pub wake_sticks_peak: usize,
}

/// What the influence matrix depends on beyond the lattices: each entry is the normal velocity
/// a unit ring induces at a collocation point, which a rigid motion common to all wings leaves
/// unchanged. So with rigid wings (no shape change) the matrix is fixed by the wings' poses
/// relative to wing 0 (the rotation `R_0^T R_w` and offset `R_0^T (o_w - o_0)`), and with one
/// wing, or wings that do not see each other, it never changes.
#[derive(Debug, Clone)]
struct FactorKey(Vec<(glam::DMat3, DVec3)>);

impl FactorKey {
    /// The key at these frames, or `None` when the wings change shape (rebuild every step).
    fn new(frames: &[WingFrame], rigid: bool, interaction: bool) -> Option<Self> {
        if !rigid {
            return None;
        }
        if frames.len() < 2 || !interaction {
            return Some(FactorKey(Vec::new()));
        }
        let inv = frames[0].rotation.transpose();
        Some(FactorKey(
            frames[1..]
                .iter()
                .map(|f| (inv * f.rotation, inv * (f.origin - frames[0].origin)))
                .collect(),
        ))
    }

    /// Equal to within 1e-12 (rotation entries, and offsets relative to the largest).
    fn matches(&self, other: &FactorKey) -> bool {
        let scale = self
            .0
            .iter()
            .map(|(_, o)| o.length())
            .fold(1e-300f64, f64::max);
        self.0.len() == other.0.len()
            && self.0.iter().zip(&other.0).all(|((ra, oa), (rb, ob))| {
                (*ra - *rb).to_cols_array().iter().all(|d| d.abs() <= 1e-12)
                    && (*oa - *ob).length() <= 1e-12 * scale
            })
    }
}

impl VortexSolver {
    /// A solver at rest (no wake, no circulation).
    pub fn new(lattices: Vec<Lattice>, settings: VortexSettings, engine: Engine) -> Self {
        let n = lattices.len();
        let gamma = lattices.iter().map(|l| vec![0.0; l.len()]).collect();
        Self {
            lattices,
            settings,
            options: VortexRunOptions {
                mirror_shortcut: true,
                far_field_theta: None,
                far_field: FarField::Singular,
                relative_closure: false,
                leading_edge_vortex: None,
                wake_core_growth: None,
                particle_remesh: None,
            },
            state: WakeState {
                wakes: vec![WakeSheet::default(); n],
                wake_generation: 0,
                gamma,
                gamma_prev: None,
                steps: 0,
                last_wing_force: Vec::new(),
            },
            cache: SolverCache {
                own_bound: (0..n).map(|_| None).collect(),
                reuse_factors: true,
                ..SolverCache::default()
            },
            stats: SolverStats::default(),
            engine,
        }
    }

    /// Warnings about strips whose last element lies partly inside the wake core, one line per
    /// wing naming the strips and the closest approach: the last element's collocation point
    /// lies within `wake_core_radius` of its trailing-edge line, where the newest shed vortices
    /// leave (the line has the wake's core, [`Self::trailing_edge_core`]), so the core takes in
    /// part of the element. A tip whose chord falls to zero within a strip does this: the strip
    /// is a triangle whose closing segment runs nearly chordwise to the tip point, its
    /// collocation point about a fifth of the strip's width from it. On the butterfly's slanted
    /// tip (chord 10 mm to nothing over the last 2 % of the span, 20 strips, 1 mm core: 0.53 mm)
    /// the tip strip carried 2.6 times its neighbour's load and the lift fell 11 % and 7 % with
    /// each halving of the step (docs/VORTEX.md, the trailing-edge line's core).
    pub fn lattice_warnings(&self) -> Vec<String> {
        lattice_warnings(&self.lattices, self.trailing_edge_core())
    }

    /// The treecode's opening for the wakes seen at the wake nodes, or at the wings' points
    /// (half the angle, [`Self::induced_by_wakes`]); `None` when the wakes are summed directly.
    fn wake_opening(&self, on_wings: bool) -> Option<Opening> {
        let theta = self
            .options
            .far_field_theta
            .filter(|_| self.engine.evaluates_trees())?;
        Some(Opening {
            theta: if on_wings { 0.5 * theta } else { theta },
            far_field: self.options.far_field,
        })
    }

    /// What the treecode did so far (zeros when it is off or the backend is a GPU).
    pub fn tree_stats(&self) -> TreeStats {
        self.stats.tree_stats
    }

    /// How many steps convected a mirror pair's wakes from one wing's velocities.
    pub fn mirrored_sheds(&self) -> usize {
        self.stats.mirrored_sheds
    }

    /// Whether a wing pair that is its own mirror image has its free wakes convected from the
    /// velocities of one wing's wake (the other's mirrored; on by default). Off, every node's
    /// velocity is evaluated (tests compare the two).
    pub fn set_mirror_shortcut(&mut self, on: bool) {
        self.options.mirror_shortcut = on;
    }

    /// The engine's description (for manifests).
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// Closes each trailing-edge ring a quarter of its trailing edge's travel relative to the
    /// air per step behind it, `0.25 dt (U - v_TE)` node by node
    /// ([`QuarterRelativeStep`](super::lattice::TrailingEdgeClosure::QuarterRelativeStep));
    /// off (the default), where the lattice closes it. On, the influence matrix is rebuilt
    /// every step.
    pub fn set_relative_closure(&mut self, on: bool) {
        self.options.relative_closure = on;
        self.cache.factors = None;
    }

    /// The wings keep one shape in their body frames: no shape change, and trailing-edge rings
    /// that do not follow the motion.
    fn rigid(&self, motion: &StepMotion) -> bool {
        motion.deformation.is_none() && !self.options.relative_closure
    }

    /// The core radius of the trailing-edge line ([`VortexSettings::trailing_edge_core`]).
    pub fn trailing_edge_core(&self) -> f64 {
        self.settings.trailing_edge_core()
    }

    fn sees(&self, target: usize, source: usize) -> bool {
        target == source || self.settings.interaction
    }

    /// The influence matrix of unit rings on the collocation points (f64 reference kernel):
    /// row `offsets[t] + i` is wing `t`'s collocation point `i`, column the ring; built block
    /// by block ([`Self::influence_block`]).
    fn influence_matrix(&self, world: &[WorldWing], offsets: &[usize], n: usize) -> DMatrix<f64> {
        let nw = self.lattices.len();
        let mut a = DMatrix::<f64>::zeros(n, n);
        for t in 0..nw {
            for w in (0..nw).filter(|&w| self.sees(t, w)) {
                let (rows, columns) = (self.lattices[t].len(), self.lattices[w].len());
                a.view_mut((offsets[t], offsets[w]), (rows, columns))
                    .copy_from(&self.influence_block(world, t, w));
            }
        }
        a
    }

    /// The block of the influence matrix of wing `w`'s unit rings on wing `t`'s collocation
    /// points, its rows (the collocation points) in parallel, each entry as it was computed
    /// serially (the same matrix to the bit; docs/MEASUREMENTS.md has the time it saves).
    fn influence_block(&self, world: &[WorldWing], t: usize, w: usize) -> DMatrix<f64> {
        let s = self.settings;
        let two_d = self.two_d();
        let l = &self.lattices[w];
        let ring = &world[w].ring;
        let ns_target = self.lattices[t].ns;
        let rows: Vec<Vec<f64>> = (world[t].colloc.par_iter().zip(&world[t].normal))
            .enumerate()
            .map(|(i, (&p, &nrm))| {
                let strip = i % ns_target;
                let mut row = vec![0.0; l.len()];
                for ri in 0..l.nc {
                    for rj in 0..l.ns {
                        if two_d && w == t && rj != strip {
                            continue; // a 2-D strip sees its own strip's rings only
                        }
                        let c = [
                            ring[l.node_index(ri, rj)],
                            ring[l.node_index(ri, rj + 1)],
                            ring[l.node_index(ri + 1, rj + 1)],
                            ring[l.node_index(ri + 1, rj)],
                        ];
                        let mut u = DVec3::ZERO;
                        for k in 0..4 {
                            let (a, b) = (c[k], c[(k + 1) % 4]);
                            let spanwise = k % 2 == 0;
                            let rc = ring_side_core(l, ri, k, self.trailing_edge_core());
                            if two_d && w == t && spanwise {
                                u += kernels::line_pair(p, a, b, rc, 1.0, s.core);
                            } else if spanwise || !two_d {
                                u += kernels::segment_pair(p, a, b, rc, 1.0, s.core);
                            }
                        }
                        row[ri * l.ns + rj] = u.dot(nrm);
                    }
                }
                row
            })
            .collect();
        DMatrix::from_fn(rows.len(), l.len(), |i, j| rows[i][j])
    }

    /// Solves the ring strengths at the current pose and returns the loads. `dt` is the step
    /// since the previous call (for `dGamma/dt`); the wake is left as it is (see [`Self::shed`]).
    pub fn solve(&mut self, motion: &StepMotion) -> Result<VortexLoads, EngineError> {
        let (frames, air_velocity, dt) = (motion.frames, motion.air_velocity, motion.dt);
        let s = self.settings;
        let world = self.placed(motion);
        let nw = self.lattices.len();
        // wake-induced velocity at the collocation points
        let mut rhs_parts = Vec::with_capacity(nw);
        let two_d = self.two_d();
        for t in 0..nw {
            if two_d {
                // 2-D strips: each collocation point sees its strip's wake lines, and the other
                // wing's spanwise wake segments
                let lines = self.lines_by_strip(t, &world, false);
                let others = self.other_wings_segments(t, &world, false, false);
                let mut u = self.induced(&others, &world[t].colloc)?;
                let ns = self.lattices[t].ns;
                self.add_strip_fields(&mut u, &world[t].colloc, &lines, &|i| (i % ns, None));
                rhs_parts.push(u);
                continue;
            }
            let seen = self.seen_by(Some(t));
            let segs = self.wake_list(&seen, &world, s.trailing_legs);
            let mut u = self.induced_by_wakes(&segs, &world[t].colloc, true)?;
            let particles = self.particles_seen(Some(t));
            add_into(
                &mut u,
                timed_particles(
                    &mut self.engine,
                    &mut self.stats.timings,
                    &particles,
                    &world[t].colloc,
                )?,
            );
            rhs_parts.push(u);
        }
        let solve_start = Instant::now();
        let offsets: Vec<usize> = self
            .lattices
            .iter()
            .scan(0, |acc, l| {
                let o = *acc;
                *acc += l.len();
                Some(o)
            })
            .collect();
        let n: usize = self.lattices.iter().map(|l| l.len()).sum();
        let mut b = DVector::<f64>::zeros(n);
        for t in 0..nw {
            for (i, (&p_velocity, &nrm)) in world[t]
                .colloc_velocity
                .iter()
                .zip(&world[t].normal)
                .enumerate()
            {
                let v_rel = air_velocity - p_velocity + rhs_parts[t][i];
                b[offsets[t] + i] = -v_rel.dot(nrm);
            }
        }
        // the factors kept from an earlier step while the key still matches, else new ones,
        // kept for later steps when the key allows
        let key = FactorKey::new(frames, self.rigid(motion), s.interaction)
            .filter(|_| self.cache.reuse_factors);
        let lu = match self.cache.factors.take() {
            Some((kept, lu)) if key.as_ref().is_some_and(|now| kept.matches(now)) => lu,
            _ => {
                self.stats.factorizations += 1;
                self.influence_matrix(&world, &offsets, n).lu()
            }
        };
        let sol = lu.solve(&b).ok_or_else(|| {
            EngineError::Validation("singular vortex-lattice influence matrix".into())
        })?;
        self.cache.factors = key.map(|k| (k, lu));
        let solved: Vec<Vec<f64>> = (0..nw)
            .map(|w| {
                sol.rows(offsets[w], self.lattices[w].len())
                    .iter()
                    .copied()
                    .collect()
            })
            .collect();
        let previous = std::mem::replace(&mut self.state.gamma, solved);
        let before = self.state.gamma_prev.replace(previous.clone());
        // dGamma/dt: second-order backward difference once two earlier steps exist, first order
        // at the second step, and the jump from rest at the first (an impulsive start)
        let rate: Vec<Vec<f64>> = (0..nw)
            .map(|w| {
                (0..self.state.gamma[w].len())
                    .map(|e| match (&before, self.state.steps) {
                        (Some(b), n) if n >= 2 => {
                            (3.0 * self.state.gamma[w][e] - 4.0 * previous[w][e] + b[w][e])
                                / (2.0 * dt)
                        }
                        _ => (self.state.gamma[w][e] - previous[w][e]) / dt,
                    })
                    .collect()
            })
            .collect();
        self.state.steps += 1;
        self.stats.timings.steps += 1;
        self.stats.timings.solve += solve_start.elapsed().as_secs_f64();
        let loads_start = Instant::now();
        let engine_before = self.stats.timings.engine;
        let loads = self.loads(motion, &world, &rate);
        self.stats.timings.loads +=
            loads_start.elapsed().as_secs_f64() - (self.stats.timings.engine - engine_before);
        if let Ok(l) = &loads {
            self.state.last_wing_force.clone_from(&l.wing_force);
        }
        loads
    }

    /// Kelvin's theorem as bookkept: the sum of the net circulations of every spanwise segment,
    /// bound and wake, of wing `w` (each column of rings telescopes to zero: the trailing-edge
    /// line carries the bound `-Gamma_TE` and the newest wake ring's `+Gamma_TE` of the previous
    /// step, the oldest wake row closes the starting vortex), and the sum of their magnitudes.
    pub fn circulation_balance(&self, motion: &StepMotion, w: usize) -> (f64, f64) {
        let world = self.world(motion);
        let mut segs = Vec::new();
        self.bound_segments(w, &world[w], false, &mut segs);
        self.wake_segments(w, &world[w], false, &mut segs);
        (
            segs.iter().map(|s| s.circulation).sum(),
            segs.iter().map(|s| s.circulation.abs()).sum(),
        )
    }

    /// A divergence check of the last solve: the largest `|Gamma|` against `100 pi c V`, and each
    /// wing's force against `100 pi rho V^2 S`, `c` the largest chord, `S` the wing's area and
    /// `V` the largest speed of the air relative to a collocation point (an attached plate
    /// carries at most about `pi c V`, thin-aerofoil theory at 90 degrees, so a lift per span of
    /// `rho V Gamma <= pi rho c V^2`); `Some` when either is exceeded or not finite. The force
    /// check catches what the strengths do not: a singular wake filament passing a load point
    /// gives absurd forces with moderate strengths.
    pub fn divergence(&self, frames: &[WingFrame], air_velocity: DVec3) -> Option<Divergence> {
        let mut chord: f64 = 0.0;
        let mut speed: f64 = air_velocity.length();
        for (l, f) in self.lattices.iter().zip(frames) {
            for (le, te) in &l.edges_x {
                chord = chord.max(le - te);
            }
            for p in &l.collocation {
                speed = speed.max((air_velocity - f.point_velocity(*p)).length());
            }
        }
        let finite_max = |m: f64, x: f64| {
            if x.is_finite() {
                m.max(x)
            } else {
                f64::INFINITY
            }
        };
        let largest = self
            .state
            .gamma
            .iter()
            .flatten()
            .fold(0.0f64, |m, g| finite_max(m, g.abs()));
        let bound = 100.0 * std::f64::consts::PI * chord * speed;
        if largest > bound {
            return Some(Divergence {
                quantity: "|Gamma| [m^2/s]",
                largest,
                bound,
            });
        }
        let q = self.settings.density * speed * speed;
        for (l, f) in self.lattices.iter().zip(&self.state.last_wing_force) {
            let bound = 100.0 * std::f64::consts::PI * q * l.areas.iter().sum::<f64>();
            let largest = finite_max(0.0, f.length());
            if largest > bound {
                return Some(Divergence {
                    quantity: "|wing force| [N]",
                    largest,
                    bound,
                });
            }
        }
        None
    }

    /// Ring strengths per wing at the last solve (row-major, chordwise rows), m^2/s.
    pub fn gamma(&self) -> &[Vec<f64>] {
        &self.state.gamma
    }

    /// The wings' wakes, one per wing.
    pub fn wakes(&self) -> &[WakeSheet] {
        &self.state.wakes
    }

    /// Number of wake rings of all wings.
    pub fn wake_rings(&self) -> usize {
        self.state
            .wakes
            .iter()
            .map(|w| w.gamma.iter().map(Vec::len).sum::<usize>())
            .sum()
    }
}
