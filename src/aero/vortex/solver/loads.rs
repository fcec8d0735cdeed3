//! Loads of a solved step: Kutta-Joukowski on the bound segments and the unsteady Bernoulli term.

use super::*;

impl VortexSolver {
    #[expect(
        clippy::needless_range_loop,
        reason = "the wing index selects from parallel arrays (lattices, wakes, world geometry)"
    )]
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
            struct Piece {
                a: DVec3,
                b: DVec3,
                deform_velocity: DVec3,
                net: f64,
                owners: [(usize, f64); 2],
            }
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
                    });
                }
                for j in 0..=l.ns {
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
                    });
                }
            }
            let mids: Vec<DVec3> = pieces.iter().map(|p| 0.5 * (p.a + p.b)).collect();
            // The bound lattice is summed in f64: the targets lie on its own lines, and in f32 a
            // point rounded off a segment it sits on (by eps |x|, several times the angular
            // cut-off for metre-size coordinates) would feel a spurious near-singular velocity.
            // The wakes are far enough for the engine's f32.
            let (mut bound, mut wake) = (Vec::new(), Vec::new());
            for w in 0..nw {
                if self.sees(t, w) {
                    self.bound_segments(w, &world[w], s.trailing_legs, &mut bound);
                    self.wake_segments(w, &world[w], s.trailing_legs, &mut wake);
                }
            }
            let mut induced =
                timed_engine(&mut self.engine, &mut self.timings, s.core, &wake, &mids)?;
            let particles = self.particles_seen(Some(t));
            add_into(
                &mut induced,
                timed_particles(&mut self.engine, &mut self.timings, &particles, &mids)?,
            );
            for (u, m) in induced.iter_mut().zip(&mids) {
                *u += bound
                    .iter()
                    .map(|g| {
                        kernels::segment_pair(
                            *m,
                            g.start,
                            g.end,
                            g.core_radius,
                            g.circulation,
                            s.core,
                        )
                    })
                    .sum::<DVec3>();
            }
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
}
