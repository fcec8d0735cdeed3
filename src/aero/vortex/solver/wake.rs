//! Shedding and convecting the wakes, and turning old rows into vortex particles.

use super::*;
use rayon::prelude::*;

/// The mirror image across the plane y = 0 (the butterfly's plane of symmetry, world axes).
fn mirror(p: DVec3) -> DVec3 {
    DVec3::new(p.x, -p.y, p.z)
}

impl VortexSolver {
    /// Whether wing 1 is the mirror image of wing 0 across y = 0: every ring node, wake node and
    /// particle position within 1e-6 of the configuration's size of its mirrored twin, and every
    /// ring strength, bound and wake, opposite to its twin's within 1e-6 of the largest (mirrored
    /// rings are traversed the other way). The velocity field of such a vortex system is itself
    /// mirror-symmetric, `u(M x) = M u(x)`; 1e-6 is about the f32 engine's own error. The air
    /// must lie in the plane (no sideslip).
    pub(super) fn is_mirror_pair(&self, world: &[WorldWing], air_velocity: DVec3) -> bool {
        if self.lattices.len() != 2
            || air_velocity.y.abs() > 1e-12 * air_velocity.length()
            || self.lattices[0].ns != self.lattices[1].ns
            || self.lattices[0].nc != self.lattices[1].nc
        {
            return false;
        }
        let (w0, w1) = (&self.state.wakes[0], &self.state.wakes[1]);
        if w0.gamma.len() != w1.gamma.len()
            || w0.sticks.len() != w1.sticks.len()
            || w0
                .particle_rows
                .iter()
                .map(Vec::len)
                .ne(w1.particle_rows.iter().map(Vec::len))
        {
            return false;
        }
        let points0 = world[0]
            .ring
            .iter()
            .chain(w0.free_nodes.iter().flatten())
            .chain(w0.particle_rows.iter().flatten().map(|p| &p.position))
            .chain(
                w0.sticks
                    .iter()
                    .flat_map(|s| [&s.segment.start, &s.segment.end]),
            );
        let points1 = world[1]
            .ring
            .iter()
            .chain(w1.free_nodes.iter().flatten())
            .chain(w1.particle_rows.iter().flatten().map(|p| &p.position))
            .chain(
                w1.sticks
                    .iter()
                    .flat_map(|s| [&s.segment.start, &s.segment.end]),
            );
        let size = world[0]
            .ring
            .iter()
            .chain(w0.free_nodes.iter().flatten())
            .fold(0.0f64, |m, p| m.max(p.length()));
        let tol = 1e-6 * size.max(f64::MIN_POSITIVE);
        if !points0
            .zip(points1)
            .all(|(a, b)| (mirror(*a) - *b).length() <= tol)
        {
            return false;
        }
        let strengths0 = self.state.gamma[0]
            .iter()
            .chain(w0.gamma.iter().flatten())
            .chain(w0.sticks.iter().map(|s| &s.segment.circulation));
        let strengths1 = self.state.gamma[1]
            .iter()
            .chain(w1.gamma.iter().flatten())
            .chain(w1.sticks.iter().map(|s| &s.segment.circulation));
        let largest = strengths0.clone().fold(0.0f64, |m, g| m.max(g.abs()));
        strengths0
            .zip(strengths1)
            .all(|(a, b)| (a + b).abs() <= 1e-6 * largest)
    }

    /// Free-wake velocities (the air's included) of every wing's node rows, and the particles
    /// moved over `dt`: every node row and particle is evaluated against every source, or, for
    /// a mirror-image pair (`mirrored`, see [`Self::is_mirror_pair`]), wing 0's only and wing
    /// 1's taken as their mirror images (half the engine's targets).
    fn free_wake_velocities(
        &mut self,
        world: &[WorldWing],
        rows: &[Vec<Vec<DVec3>>],
        air_velocity: DVec3,
        dt: f64,
        mirrored: bool,
    ) -> Result<Vec<Vec<DVec3>>, EngineError> {
        let evaluated = if mirrored { 1 } else { rows.len() };
        let particles = self.particles_seen(None);
        // targets: the evaluated wings' node rows, then their particles
        let mut targets: Vec<DVec3> = rows[..evaluated]
            .iter()
            .flatten()
            .flatten()
            .copied()
            .collect();
        let n_nodes = targets.len();
        let particle_count = |w: &WakeSheet| w.particle_rows.iter().map(Vec::len).sum::<usize>();
        targets.extend(
            self.state.wakes[..evaluated]
                .iter()
                .flat_map(|w| w.particle_rows.iter().flatten().map(|p| p.position)),
        );
        // then the midpoints of their sticks (the remeshed old wake)
        let n_before_sticks = targets.len();
        targets.extend(self.state.wakes[..evaluated].iter().flat_map(|w| {
            w.sticks
                .iter()
                .map(|s| 0.5 * (s.segment.start + s.segment.end))
        }));
        let engine_before = self.stats.timings.engine;
        let mut bound = Vec::new();
        for (w, wing) in world.iter().enumerate() {
            self.bound_segments(w, wing, true, &mut bound);
        }
        let all = self.seen_by(None);
        let wakes = self.wake_list(&all, world, true);
        let mut u = if let Some(opening) = self.wake_opening(false) {
            // the wakes through the tree the wings' solve and loads used this step, and the
            // bound rings through a small tree of their own, walked together (most wake nodes
            // are far from the wings, where a few expansions stand for every bound segment)
            let start = Instant::now();
            self.build_wake_tree(&wakes);
            let rings = SourceTree::new(&bound, tree::LEAF_SOURCES);
            let (_, sources) = self.cache.wake_tree.as_ref().expect("built above");
            let (u, stats) = self.engine.segment_velocities_trees(
                &[sources, &rings],
                &targets,
                self.settings.core,
                opening,
            )?;
            self.stats.timings.engine += start.elapsed().as_secs_f64();
            if let Some(st) = stats {
                self.stats.tree_stats += st;
            }
            u
        } else {
            bound.extend_from_slice(&wakes);
            self.induced(&bound, &targets)?
        };
        add_into(
            &mut u,
            timed_particles(
                &mut self.engine,
                &mut self.stats.timings,
                &particles,
                &targets,
            )?,
        );
        self.stats.timings.engine_convection += self.stats.timings.engine - engine_before;
        let mut stick_velocity = u.split_off(n_before_sticks).into_iter();
        let mut per_wing_sticks: Vec<Vec<DVec3>> = self.state.wakes[..evaluated]
            .iter()
            .map(|w| stick_velocity.by_ref().take(w.sticks.len()).collect())
            .collect();
        let mut particle_velocity = u.split_off(n_nodes).into_iter();
        let mut node_velocity = u.into_iter();
        let mut per_wing_particles: Vec<Vec<DVec3>> = self.state.wakes[..evaluated]
            .iter()
            .map(|w| particle_velocity.by_ref().take(particle_count(w)).collect())
            .collect();
        let mut per_wing_nodes: Vec<Vec<DVec3>> = rows[..evaluated]
            .iter()
            .map(|r| {
                let n = r.iter().map(Vec::len).sum();
                node_velocity
                    .by_ref()
                    .take(n)
                    .map(|v| air_velocity + v)
                    .collect()
            })
            .collect();
        if mirrored {
            per_wing_particles.push(per_wing_particles[0].iter().map(|v| mirror(*v)).collect());
            per_wing_nodes.push(per_wing_nodes[0].iter().map(|v| mirror(*v)).collect());
            per_wing_sticks.push(per_wing_sticks[0].iter().map(|v| mirror(*v)).collect());
            self.stats.mirrored_sheds += 1;
        }
        for (wake, vs) in self.state.wakes.iter_mut().zip(&per_wing_particles) {
            for (p, v) in wake.particle_rows.iter_mut().flatten().zip(vs) {
                p.position += dt * (air_velocity + *v);
            }
        }
        for (wake, vs) in self.state.wakes.iter_mut().zip(&per_wing_sticks) {
            // a stick moves with its midpoint's velocity and keeps its strength (as particles do)
            for (s, v) in wake.sticks.iter_mut().zip(vs) {
                let step = dt * (air_velocity + *v);
                s.segment.start += step;
                s.segment.end += step;
            }
        }
        Ok(per_wing_nodes)
    }

    /// Sheds the trailing-edge circulation into the wake (Kelvin) and convects the wake over
    /// `dt` with the free stream (prescribed) or the local velocity (free wake, explicit Euler
    /// as in Katz & Plotkin 13.12). Call after [`Self::solve`] at the same pose. By stage: the
    /// node rows to move, their velocities, each wing's wake moved and its trailing edge's
    /// circulation shed (the oldest rows turned into particles, the rows past the limit
    /// dropped), the old wakes remeshed.
    pub fn shed(&mut self, motion: &StepMotion) -> Result<(), EngineError> {
        let (air_velocity, dt) = (motion.air_velocity, motion.dt);
        let start = Instant::now();
        let (geometry_before, engine_before) =
            (self.stats.timings.geometry, self.stats.timings.engine);
        let world = self.placed(motion);
        let rows = self.rows_to_convect(&world);
        let velocities = self.row_velocities(&world, &rows, air_velocity, dt)?;
        for (w, (rows, velocities)) in rows.iter().zip(&velocities).enumerate() {
            self.advance_wing_wake(w, rows, velocities, air_velocity, dt);
        }
        let remesh_time = self.remesh_old_wakes();
        self.stats.wake_sticks_peak = self
            .stats
            .wake_sticks_peak
            .max(self.state.wakes.iter().map(|w| w.sticks.len()).sum());
        // the wakes changed: lists of their segments made before are stale
        self.state.wake_generation += 1;
        let other = (self.stats.timings.geometry - geometry_before)
            + (self.stats.timings.engine - engine_before);
        self.stats.timings.wake += start.elapsed().as_secs_f64() - other - remesh_time;
        Ok(())
    }

    /// The node rows each wing's wake convects: its trailing-edge line, then every free row.
    fn rows_to_convect(&self, world: &[WorldWing]) -> Vec<Vec<Vec<DVec3>>> {
        self.lattices
            .iter()
            .zip(world)
            .zip(&self.state.wakes)
            .map(|((l, placed), wake)| {
                let te: Vec<DVec3> = (0..=l.ns)
                    .map(|j| placed.ring[l.node_index(l.nc, j)])
                    .collect();
                std::iter::once(te)
                    .chain(wake.free_nodes.iter().cloned())
                    .collect()
            })
            .collect()
    }

    /// The velocity of every node of `rows` (each wing's, flattened): the air's plus the
    /// induced (free wake; the 2-D strips' or the 3-D engine's), or the air's alone
    /// (prescribed wake, whose particles and sticks are moved with the stream here).
    fn row_velocities(
        &mut self,
        world: &[WorldWing],
        rows: &[Vec<Vec<DVec3>>],
        air_velocity: DVec3,
        dt: f64,
    ) -> Result<Vec<Vec<DVec3>>, EngineError> {
        let s = self.settings;
        if s.free_wake && self.two_d() {
            return (0..rows.len())
                .map(|w| {
                    let u = self.strip_node_velocities(w, world, &rows[w])?;
                    Ok(u.into_iter().map(|u| air_velocity + u).collect())
                })
                .collect();
        }
        if s.free_wake {
            let mirrored = self.options.mirror_shortcut && self.is_mirror_pair(world, air_velocity);
            return self.free_wake_velocities(world, rows, air_velocity, dt, mirrored);
        }
        for p in self
            .state
            .wakes
            .iter_mut()
            .flat_map(|w| w.particle_rows.iter_mut().flatten())
        {
            p.position += dt * air_velocity;
        }
        for s in self
            .state
            .wakes
            .iter_mut()
            .flat_map(|w| w.sticks.iter_mut())
        {
            s.segment.start += dt * air_velocity;
            s.segment.end += dt * air_velocity;
        }
        Ok(rows
            .iter()
            .map(|r| vec![air_velocity; r.iter().map(|x| x.len()).sum()])
            .collect())
    }

    /// Wing `w`'s wake over one step: its node rows moved by their velocities, the trailing
    /// edge's circulation shed as the newest row, the oldest rows turned into particles (or
    /// sticks, remeshed), the rows past the limit dropped.
    fn advance_wing_wake(
        &mut self,
        w: usize,
        rows: &[Vec<DVec3>],
        velocities: &[DVec3],
        air_velocity: DVec3,
        dt: f64,
    ) {
        let s = self.settings;
        // the ages of the rows after this step: the trailing edge's row leaves now
        let ages: Vec<f64> = std::iter::once(dt)
            .chain(self.state.wakes[w].node_age.iter().map(|a| a + dt))
            .collect();
        // the core each ring row turned into particles gets: its rear node row's
        let cores: Vec<f64> = ages.iter().map(|a| self.wake_core_at_age(*a)).collect();
        let l = &self.lattices[w];
        let mut v = velocities.iter();
        let moved: Vec<Vec<DVec3>> = rows
            .iter()
            .map(|r| {
                r.iter()
                    .map(|p| *p + dt * *v.next().unwrap_or(&air_velocity))
                    .collect()
            })
            .collect();
        let te_gamma: Vec<f64> = (0..l.ns)
            .map(|j| self.state.gamma[w][(l.nc - 1) * l.ns + j])
            .collect();
        let remeshing = self.options.particle_remesh;
        let wake = &mut self.state.wakes[w];
        wake.free_nodes = moved;
        wake.node_age = ages;
        wake.gamma.insert(0, te_gamma);
        for stick in &mut wake.sticks {
            stick.age_steps += 1.0;
        }
        // the oldest ring rows become particles (or sticks, remeshed): row r spans node
        // rows r and r + 1, where node row 0 is the trailing edge (free_nodes[r - 1] for
        // r > 0) (2-D strips keep their rows as rings: particles are 3-D)
        if let Some(n) = s.particle_after_rows.filter(|_| s.trailing_legs) {
            while wake.gamma.len() > n.max(1) {
                let r = wake.gamma.len() - 1;
                let back = wake.free_nodes.pop().expect("a node row per ring row");
                wake.node_age.pop();
                let front = wake.free_nodes[r - 1].clone();
                let g = wake.gamma.pop().expect("checked");
                let row = row_segments(&front, &back, &g, s.trailing_legs, cores[r]);
                if let Some(remesh) = remeshing {
                    // with the remeshed particles' core from the start: a thin filament
                    // core among them flings the particles that pass it
                    let core = remesh::CORE_OVER_SPACING * remesh.spacing;
                    wake.sticks.extend(row.into_iter().map(|segment| WakeStick {
                        segment: VortexSegment {
                            core_radius: segment.core_radius.max(core),
                            ..segment
                        },
                        age_steps: r as f64,
                    }));
                } else {
                    wake.particle_rows
                        .insert(0, row.iter().map(segment_to_particle).collect());
                }
            }
        }
        if let Some(max) = s.max_wake_rows {
            wake.gamma.truncate(max);
            wake.free_nodes.truncate(max);
            wake.node_age.truncate(max);
            wake.particle_rows
                .truncate(max.saturating_sub(wake.gamma.len()));
            wake.sticks.retain(|s| s.age_steps < max as f64);
        }
    }

    /// The old wakes remeshed when this step is one of the remesh's, every wing's at once (a
    /// mirror-image pair's second wing as its twin's image, so that the pair stays one); the
    /// time it took, s (also added to the solver's timings).
    fn remesh_old_wakes(&mut self) -> f64 {
        let mut remesh_time = 0.0;
        if let Some(remesh) = self.options.particle_remesh
            && self.state.steps.is_multiple_of(remesh.every_steps)
        {
            let start = Instant::now();
            self.state
                .wakes
                .par_iter_mut()
                .enumerate()
                .filter(|(_, wake)| !wake.sticks.is_empty())
                .for_each(|(w, wake)| {
                    wake.sticks = remesh_sticks(&wake.sticks, remesh.spacing, w % 2 == 1);
                });
            remesh_time = start.elapsed().as_secs_f64();
        }
        self.stats.timings.remesh += remesh_time;
        remesh_time
    }
}

/// The segments of one ring row of a wake, `front` and `back` its node rows, `gamma` its rings'
/// strengths, each with the core `core`: every ring's front and back segment, and with `legs` the
/// chordwise legs with their neighbours' net circulation. The row's rings are closed, so a row
/// converts on its own.
fn row_segments(
    front: &[DVec3],
    back: &[DVec3],
    gamma: &[f64],
    legs: bool,
    core: f64,
) -> Vec<VortexSegment> {
    let mut out = Vec::new();
    let mut push = |start: DVec3, end: DVec3, circulation: f64| {
        if circulation != 0.0 {
            out.push(VortexSegment {
                start,
                end,
                circulation,
                core_radius: core,
            });
        }
    };
    let n = gamma.len();
    for j in 0..n {
        push(front[j], front[j + 1], gamma[j]);
        push(back[j + 1], back[j], gamma[j]);
    }
    if legs {
        for j in 0..=n {
            let left = if j > 0 { gamma[j - 1] } else { 0.0 };
            let right = if j < n { gamma[j] } else { 0.0 };
            push(front[j], back[j], left - right);
        }
    }
    out
}

/// A wake segment `a -> b` of circulation `g` as a vortex particle of strength `g (b - a)` at its
/// midpoint (its far field to first order in the segment length over the distance), smoothing
/// radius the larger of the segment length and its core. Such particles are convected like wake
/// nodes and not stretched (their strength is kept); shared segments of a row's rings have
/// merged their strengths in [`row_segments`].
fn segment_to_particle(s: &VortexSegment) -> VortexParticle {
    VortexParticle {
        position: 0.5 * (s.start + s.end),
        strength: s.circulation * (s.end - s.start),
        smoothing_radius: (s.end - s.start).length().max(s.core_radius),
    }
}
