//! Loads of a solved step: Kutta-Joukowski on the bound segments and the unsteady Bernoulli term.

use super::*;
use rayon::prelude::*;

impl VortexSolver {
    pub(super) fn loads(
        &mut self,
        frames: &[WingFrame],
        world: &[WorldWing],
        air: DVec3,
        rate: &[Vec<f64>],
    ) -> Result<VortexLoads, EngineError> {
        let s = self.settings;
        let nw = self.lattices.len();
        let mut out = VortexLoads::default();
        for t in 0..nw {
            let l = &self.lattices[t];
            let ring = &world[t].ring;
            let gam = &self.gamma[t];
            let g = |i: isize, j: isize| {
                if i < 0 || j < 0 || i as usize >= l.nc || j as usize >= l.ns {
                    0.0
                } else {
                    gam[i as usize * l.ns + j as usize]
                }
            };
            // bound segments carrying force: each element's leading segment (net of the element
            // ahead) and its side legs (net of the spanwise neighbours, shared half and half)
            // (2-D strips: the spanwise segments only, a strip has no chordwise vorticity)
            struct Piece {
                a: DVec3,
                b: DVec3,
                deform_velocity: DVec3,
                net: f64,
                owners: [(usize, f64); 2],
                strip: usize,
            }
            let two_d = self.two_d();
            let mut pieces = Vec::new();
            for i in 0..l.nc {
                for j in 0..l.ns {
                    let (ii, jj) = (i as isize, j as isize);
                    let e = i * l.ns + j;
                    pieces.push(Piece {
                        a: ring[l.node_index(i, j)],
                        b: ring[l.node_index(i, j + 1)],
                        deform_velocity: 0.5
                            * (world[t].ring_velocity[l.node_index(i, j)]
                                + world[t].ring_velocity[l.node_index(i, j + 1)]),
                        net: g(ii, jj) - g(ii - 1, jj),
                        owners: [(e, 1.0), (e, 0.0)],
                        strip: j,
                    });
                }
                for j in (0..=l.ns).filter(|_| !two_d) {
                    let (ii, jj) = (i as isize, j as isize);
                    let left = (j > 0).then(|| i * l.ns + j - 1);
                    let right = (j < l.ns).then(|| i * l.ns + j);
                    let owners = match (left, right) {
                        (Some(a), Some(b)) => [(a, 0.5), (b, 0.5)],
                        (Some(a), None) => [(a, 1.0), (a, 0.0)],
                        (None, Some(b)) => [(b, 1.0), (b, 0.0)],
                        (None, None) => unreachable!("a strip has two sides"),
                    };
                    pieces.push(Piece {
                        a: ring[l.node_index(i, j)],
                        b: ring[l.node_index(i + 1, j)],
                        deform_velocity: 0.5
                            * (world[t].ring_velocity[l.node_index(i, j)]
                                + world[t].ring_velocity[l.node_index(i + 1, j)]),
                        net: g(ii, jj - 1) - g(ii, jj),
                        owners,
                        // (read in 2-D strips only, where side legs are no pieces)
                        strip: j.min(l.ns - 1),
                    });
                }
            }
            let mids: Vec<DVec3> = pieces.iter().map(|p| 0.5 * (p.a + p.b)).collect();
            // The bound lattice is summed in f64: the targets lie on its own lines, and in f32 a
            // point rounded off a segment it sits on (by eps |x|, several times the angular
            // cut-off for metre-size coordinates) would feel a spurious near-singular velocity.
            // The wakes are far enough for the engine's f32.
            let induced = if two_d {
                let lines = self.lines_by_strip(t, world, true);
                let mut u = self.induced_by_others_2d(t, world, &mids)?;
                self.add_strip_fields(&mut u, &mids, &lines, &|k| (pieces[k].strip, None));
                u
            } else {
                self.induced_3d(t, world, &mids)?
            };
            let l = &self.lattices[t];
            let inv_rot = frames[t].rotation.transpose();
            let mut forces = vec![DVec3::ZERO; l.len()];
            for (k, p) in pieces.iter().enumerate() {
                if p.net == 0.0 {
                    continue;
                }
                let v_kin = frames[t].point_velocity(inv_rot * (mids[k] - frames[t].origin))
                    + p.deform_velocity;
                let v = air - v_kin + induced[k];
                let f = s.density * p.net * v.cross(p.b - p.a);
                for (owner, share) in p.owners {
                    forces[owner] += share * f;
                }
            }
            let mut points = Vec::with_capacity(l.len());
            let mut pressure = Vec::with_capacity(l.len());
            for i in 0..l.nc {
                for j in 0..l.ns {
                    let e = i * l.ns + j;
                    // unsteady Bernoulli term: -rho dGamma/dt A n (n the ring's right-hand normal)
                    forces[e] += -s.density * rate[t][e] * l.areas[e] * world[t].normal[e];
                    points.push(0.5 * (ring[l.node_index(i, j)] + ring[l.node_index(i, j + 1)]));
                    // lower (ventral) minus upper (dorsal): along the wing's dorsal normal
                    pressure.push(forces[e].dot(frames[t].rotation * DVec3::Z) / l.areas[e]);
                }
            }
            out.wing_force.push(forces.iter().copied().sum());
            out.element_forces.push(forces);
            out.element_points.push(points);
            out.element_pressure.push(pressure);
        }
        Ok(out)
    }

    /// 2-D strips: velocity at the load points `mids` of wing `t` induced by the other wings'
    /// spanwise segments, bound (f64) and wake (the engine).
    fn induced_by_others_2d(
        &mut self,
        t: usize,
        world: &[WorldWing],
        mids: &[DVec3],
    ) -> Result<Vec<DVec3>, EngineError> {
        let wake = self.other_wings_segments(t, world, false, false);
        let mut u = self.induced(&wake, mids)?;
        let mut bound = Vec::new();
        for w in (0..self.lattices.len()).filter(|&w| w != t && self.sees(t, w)) {
            self.bound_segments(w, &world[w], false, &mut bound);
        }
        add_bound_f64(&mut u, &bound, mids, self.settings.core);
        Ok(u)
    }

    /// Velocity at the load points `mids` of wing `t` induced by every wing it sees, bound and
    /// wake, in 3-D (the engine for the wakes, f64 for the bound lattices).
    #[expect(
        clippy::needless_range_loop,
        reason = "the wing index selects from parallel arrays (lattices, wakes, world geometry)"
    )]
    fn induced_3d(
        &mut self,
        t: usize,
        world: &[WorldWing],
        mids: &[DVec3],
    ) -> Result<Vec<DVec3>, EngineError> {
        let s = self.settings;
        let nw = self.lattices.len();
        let (mut bound, mut wake) = (Vec::new(), Vec::new());
        for w in 0..nw {
            if self.sees(t, w) {
                self.bound_segments(w, &world[w], s.trailing_legs, &mut bound);
                self.wake_segments(w, &world[w], s.trailing_legs, &mut wake);
            }
        }
        let mut induced = self.induced_by_wakes(&wake, mids, true)?;
        let particles = self.particles_seen(Some(t));
        add_into(
            &mut induced,
            timed_particles(&mut self.engine, &mut self.timings, &particles, mids)?,
        );
        add_bound_f64(&mut induced, &bound, mids, s.core);
        Ok(induced)
    }
}

/// Adds the f64 sum of the bound lattices' segments `bound` at every load point (in parallel).
fn add_bound_f64(u: &mut [DVec3], bound: &[VortexSegment], mids: &[DVec3], core: CoreModel) {
    u.par_iter_mut().zip(mids).for_each(|(u, m)| {
        *u += bound
            .iter()
            .map(|g| kernels::segment_pair(*m, g.start, g.end, g.core_radius, g.circulation, core))
            .sum::<DVec3>();
    });
}
