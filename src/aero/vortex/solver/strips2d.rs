//! 2-D strips: the vortex method with the tip-vortex downwash off (`tip_vortex_downwash = false`,
//! `VortexSettings::trailing_legs` off).
//!
//! Each spanwise strip is then a 2-D aerofoil section (strip theory: seed 000 section 2.2.2, a
//! bound vortex per strip element and "the two-dimensional potential flow theorem"; section
//! 4.1.3 adds the downwash of the tip vortices, which this mode leaves out): the strip's bound
//! and shed vortices are infinite straight lines along their own directions
//! ([`kernels::line_pair`], the 2-D point vortex of the section's plane), and a strip sees only
//! its own lines: no strip sees its neighbours, so there are no trailing vortices and no
//! downwash between strips. With the wing-wing interaction on, a wing sees the other wing's
//! spanwise vortices (bound and wake) as the finite segments they are (without legs: there are
//! no trailing vortices in this mode).
//! Taken as infinite lines they would be wrong: a strip of the other wing, extended, runs
//! through this wing whenever the wings are not parallel (with the wings spread flat, along its
//! very bound vortices), and the run diverged within a wingbeat that way.
//!
//! Finite spanwise segments without their legs are not a 2-D model: their unbalanced ends couple
//! neighbouring strips, strongly when a strip is much narrower than its chord, and such a lattice
//! diverged within a few steps even on a wing held still (docs/VORTEX.md).
//!
//! Wake rows stay rings in this mode (old rows are not turned into particles, which are 3-D);
//! `max_wake_rows` bounds the wake.

use super::*;

impl VortexSolver {
    /// Whether the wings are 2-D strips.
    pub(super) fn two_d(&self) -> bool {
        !self.settings.trailing_legs
    }

    /// The vortex lines of strip `j` of wing `t`: the spanwise segments of the strip (the bound
    /// ones when `bound`, and the wake's).
    pub(super) fn strip_lines(
        &self,
        t: usize,
        j: usize,
        world: &[WorldWing],
        bound: bool,
    ) -> Vec<VortexSegment> {
        let mut out = Vec::new();
        if bound {
            self.bound_strips(t, &world[t], false, j..j + 1, &mut out);
        }
        self.wake_strips(t, &world[t], false, j..j + 1, &mut out);
        out
    }

    /// The spanwise segments (bound when `bound`, and wake) of the wings other than `t` that
    /// `t` sees (every other wing when `every_wing`: the wake's convection, as in 3-D), as finite
    /// segments.
    pub(super) fn other_wings_segments(
        &self,
        t: usize,
        world: &[WorldWing],
        bound: bool,
        every_wing: bool,
    ) -> Vec<VortexSegment> {
        let mut out = Vec::new();
        for w in (0..self.lattices.len()).filter(|&w| w != t) {
            if every_wing || self.sees(t, w) {
                if bound {
                    self.bound_segments(w, &world[w], false, &mut out);
                }
                self.wake_segments(w, &world[w], false, &mut out);
            }
        }
        out
    }

    /// The lines of every strip of wing `t` ([`Self::strip_lines`]), one list per strip.
    pub(super) fn lines_by_strip(
        &self,
        t: usize,
        world: &[WorldWing],
        bound: bool,
    ) -> Vec<Vec<VortexSegment>> {
        (0..self.lattices[t].ns)
            .map(|j| self.strip_lines(t, j, world, bound))
            .collect()
    }

    /// Adds to `out[k]` the field at `points[k]` of the vortex lines of strip `strips(k).0`,
    /// averaged with strip `strips(k).1` where there is one, the lines taken as infinite lines
    /// (f64); timed once for all points as induced velocity (the engine stage).
    pub(super) fn add_strip_fields(
        &mut self,
        out: &mut [DVec3],
        points: &[DVec3],
        lines: &[Vec<VortexSegment>],
        strips: &dyn Fn(usize) -> (usize, Option<usize>),
    ) {
        let start = Instant::now();
        let core = self.settings.core;
        let field = |p: DVec3, j: usize| -> DVec3 {
            lines[j]
                .iter()
                .map(|s| kernels::line_pair(p, s.start, s.end, s.core_radius, s.circulation, core))
                .sum()
        };
        for (k, (u, &p)) in out.iter_mut().zip(points).enumerate() {
            *u += match strips(k) {
                (a, None) => field(p, a),
                (a, Some(b)) => 0.5 * (field(p, a) + field(p, b)),
            };
        }
        self.stats.timings.engine += start.elapsed().as_secs_f64();
    }

    /// Velocities of the node rows `rows` (trailing edge first, `ns + 1` nodes each) of wing
    /// `w`'s wake in 2-D strips: a node on the line between strips `j - 1` and `j` moves with
    /// the mean of the two strips' own fields (the strips' sheets stay joined), a tip or root
    /// node with its one strip's field; plus, at every node, the other wings' segments.
    pub(super) fn strip_node_velocities(
        &mut self,
        w: usize,
        world: &[WorldWing],
        rows: &[Vec<DVec3>],
    ) -> Result<Vec<DVec3>, EngineError> {
        let ns = self.lattices[w].ns;
        let lines = self.lines_by_strip(w, world, true);
        let others = self.other_wings_segments(w, world, true, true);
        let nodes: Vec<DVec3> = rows.iter().flatten().copied().collect();
        let mut out = self.induced(&others, &nodes)?;
        self.add_strip_fields(&mut out, &nodes, &lines, &|k| {
            let j = k % (ns + 1);
            match (j.checked_sub(1), j < ns) {
                (Some(left), true) => (left, Some(j)),
                (Some(left), false) => (left, None),
                (None, _) => (j, None),
            }
        });
        Ok(out)
    }
}
