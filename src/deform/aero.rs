//! The aerodynamic force on the measured deforming wing: quasi-steady blade elements on the
//! mapped surface (the model behind `flapsim wing-loads`, docs/DOVE.md).
//!
//! The film is cut into `strips` chordwise strips of equal width along the leading edge, in the
//! markers' reference plane `(u, v)` ([`super::map`]): the span axis runs from the first to the
//! last leading-edge marker, the chord axis normal to it in the plane. Each strip's area and
//! centroid are exact (the outline clipped to the strip's band, `geometry::Planform`), its
//! chord is its area over its width, and five material points carry it to any instant through
//! the map's weights: the leading and trailing edges and the mid-chord at the strip's middle,
//! and the leading edge at its two sides. From their fitted positions, velocities and
//! accelerations each strip gets, at each instant:
//! - its frame: span `s` along the leading edge from the inner to the outer side (the axis the
//!   strip pitches about; a line through the mid-chords would lean with the taper and count
//!   part of the flapping as pitch), chord `c` from the trailing to the
//!   leading edge made normal to `s`, dorsal normal `n = c x s`; and its angular velocity
//!   `omega = c x dc/dt + s x ds/dt` (the unit vectors' rates, so `omega . s` is the strip's
//!   pitch rate about its span exactly);
//! - the translational force of the quasi-steady model (`aero::quasi_steady`; Dickinson, Lehmann
//!   & Sane 1999 or Wang, Birch & Dickinson 2004) on the velocity of its leading edge, the axis
//!   the Dove's film twists about (seed 001, Fig. 10), seen in the plane normal to the span;
//! - the rotational force of that pitching (Sane & Dickinson 2002, J. Exp. Biol. 205:1087:
//!   `C_rot rho |u| omega c^2 dy` along the normal, `C_rot = pi (3/4 - x0/c)`, here `x0 = 0`);
//! - the added mass of a flat plate, `m_a = rho pi c^2 / 4 dy` (Newman, *Marine
//!   Hydrodynamics*, 1977, section 4.13), resisting the rate of change of the mid-chord's
//!   normal velocity seen on the strip, `d(v . n)/dt = a . n + v . (omega x n)`: the second
//!   term is the `U alpha'` part of Theodorsen's non-circulatory lift (Theodorsen 1935, NACA
//!   Report 496), Sane & Dickinson's `phi' alpha' cos alpha` term of their Eq. 6.
//!
//! The air is at rest (seed 001: zero wind). The model has no wake and no induced velocity: in
//! hover it sees the wing's own speed only, so it overestimates a wing that works in its own
//! downwash (docs/DOVE.md says by how much the seed's figures suggest). Like the inertia, the
//! right wing is the left one's mirror image across the rig's `x`-`z` plane.

use super::DeformingWing;
use super::wing::{AeroModelKind, AeroSettings, MarkerRole};
use crate::aero::effects::rotational_circulation::{rotational_force, theoretical_c_rot};
use crate::aero::quasi_steady::QuasiSteady;
use crate::aero::{Flow, StripKinematics};
use crate::geometry::planform::{Planform, polygon_moments};
use glam::DVec3;

/// The names of the quasi-steady model's parts, in the order of [`AeroSeries::force`].
pub const AERO_PARTS: [&str; 3] = ["translational", "rotational", "added_mass"];

/// The vortex lattice's one part: its whole force (circulatory, unsteady and the leading-edge
/// vortex's together).
pub const LATTICE_PARTS: [&str; 1] = ["lattice"];

/// One chordwise strip of the film, as material points of the map.
#[derive(Debug, Clone, PartialEq)]
pub struct BladeStrip {
    /// Distance of the strip's middle from the root leading-edge marker along the span axis in
    /// the reference plane, m.
    pub station_m: f64,
    /// Width along the span axis, m.
    pub width_m: f64,
    /// Area of the film in the strip's band, m^2 (reference shape).
    pub area_m2: f64,
    /// Mean chord, `area / width`, m.
    pub chord_m: f64,
    /// Map weights of the leading edge, trailing edge and mid-chord at the middle, and of the
    /// leading edge at the inner and outer sides.
    weights: [Vec<f64>; 5],
}

/// Why the aerodynamic model cannot be evaluated: the film cannot be cut into strips, or the
/// vortex lattice failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{wing}: {why}")]
pub struct StripError {
    /// The wing description.
    pub wing: String,
    /// Why.
    pub why: String,
}

/// The film's outline in strip coordinates `(x, y)`: `x` along the chord axis towards the
/// leading edge, `y` along the span axis from the root leading-edge marker; and the map from
/// those coordinates back to `(u, v)`.
struct StripFrame {
    root: [f64; 2],
    span: [f64; 2],
    chord: [f64; 2],
}

impl StripFrame {
    fn of(wing: &DeformingWing) -> Result<Self, String> {
        let le = wing.build.with_role(MarkerRole::LeadingEdge);
        let c = &wing.map.centres;
        let (root, tip) = (c[le[0]], c[le[le.len() - 1]]);
        let d = [tip[0] - root[0], tip[1] - root[1]];
        let length = d[0].hypot(d[1]);
        if length == 0.0 {
            return Err("the first and last leading-edge markers coincide".into());
        }
        let span = [d[0] / length, d[1] / length];
        let mut chord = [-span[1], span[0]];
        // the chord axis points from the trailing-edge markers to the leading edge
        let te = wing.build.with_role(MarkerRole::TrailingEdge);
        let side = |ids: &[usize]| {
            ids.iter()
                .map(|&i| (c[i][0] - root[0]) * chord[0] + (c[i][1] - root[1]) * chord[1])
                .sum::<f64>()
                / ids.len().max(1) as f64
        };
        if side(&le) < side(&te) {
            chord = [-chord[0], -chord[1]];
        }
        Ok(Self { root, span, chord })
    }

    fn to_strip(&self, uv: [f64; 2]) -> [f64; 2] {
        let d = [uv[0] - self.root[0], uv[1] - self.root[1]];
        [
            d[0] * self.chord[0] + d[1] * self.chord[1],
            d[0] * self.span[0] + d[1] * self.span[1],
        ]
    }

    fn to_uv(&self, xy: [f64; 2]) -> [f64; 2] {
        [
            self.root[0] + xy[0] * self.chord[0] + xy[1] * self.span[0],
            self.root[1] + xy[0] * self.chord[1] + xy[1] * self.span[1],
        ]
    }
}

/// Cuts the film into `n` chordwise strips of equal width over its spanwise extent.
pub fn blade_strips(wing: &DeformingWing, n: usize) -> Result<Vec<BladeStrip>, StripError> {
    let fail = |why: String| StripError {
        wing: wing.build.path.display().to_string(),
        why: format!("the film cannot be cut into chordwise strips: {why}"),
    };
    let frame = StripFrame::of(wing).map_err(fail)?;
    let outline = Planform {
        outline: wing
            .build
            .film
            .outline
            .iter()
            .map(|&i| frame.to_strip(wing.map.centres[i]))
            .collect(),
    };
    let (y_lo, y_hi) = outline
        .outline
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p[1]), b.max(p[1]))
        });
    let width = (y_hi - y_lo) / n as f64;
    let mid_chord = |y: f64| {
        outline
            .edges_at(y)
            .map(|(le, te)| ([le, y], [te, y], [0.5 * (le + te), y]))
            .ok_or_else(|| fail(format!("no film at {:.4} m along the span", y)))
    };
    (0..n)
        .map(|k| {
            let (y0, y1) = (y_lo + k as f64 * width, y_lo + (k + 1) as f64 * width);
            let band = outline.clip_band(y0, y1);
            let moments = polygon_moments(&band);
            if moments.area <= 0.0 {
                return Err(fail(format!("strip {k} holds no film")));
            }
            let y = 0.5 * (y0 + y1);
            let (le, te, mid) = mid_chord(y)?;
            // the sides a hair inside the band, where an outline that ends in a point has edges
            let inset = 1e-9 * width;
            let inner = mid_chord(y0 + inset)?.0;
            let outer = mid_chord(y1 - inset)?.0;
            let w = |xy: [f64; 2]| wing.map.weights(frame.to_uv(xy));
            Ok(BladeStrip {
                station_m: y,
                width_m: width,
                area_m2: moments.area,
                chord_m: moments.area / width,
                weights: [w(le), w(te), w(mid), w(inner), w(outer)],
            })
        })
        .collect()
}

/// The aerodynamic force over one cycle, part by part, on the measured (left) wing.
#[derive(Debug, Clone, PartialEq)]
pub struct AeroSeries {
    /// Phase t/T of each instant, from the flap angle's maximum.
    pub phase: Vec<f64>,
    /// The strips (the quasi-steady model's; none for the lattice).
    pub strips: Vec<BladeStrip>,
    /// The parts' names ([`AERO_PARTS`] or [`LATTICE_PARTS`]).
    pub parts: Vec<&'static str>,
    /// The vortex lattice's run, with [`AeroModelKind::Vortex`].
    pub lattice: Option<super::lattice::LatticeCycle>,
    /// Force per part and instant, N, rig frame.
    pub force: Vec<Vec<DVec3>>,
    /// Sum over the parts, N.
    pub total: Vec<DVec3>,
}

impl AeroSeries {
    /// Both wings' total, the right wing the left one's mirror image: `(2 F_x, 0, 2 F_z)`.
    pub fn both_wings(&self) -> Vec<DVec3> {
        super::inertia::mirrored_pair(&self.total)
    }
}

/// One strip at one instant: the strip as the air sees it, and the rate of change of its
/// mid-chord's normal velocity.
fn strip_state(strip: &BladeStrip, markers: &[[DVec3; 3]]) -> (StripKinematics, f64) {
    let at = |w: &[f64], k: usize| w.iter().zip(markers).map(|(w, m)| *w * m[k]).sum::<DVec3>();
    let [le, te, mid, inner, outer] = &strip.weights;
    let pos = |w: &Vec<f64>| at(w, 0);
    let vel = |w: &Vec<f64>| at(w, 1);
    let span_vec = pos(outer) - pos(inner);
    let span = span_vec.normalize();
    let span_rate = vel(outer) - vel(inner);
    let chord_vec = pos(le) - pos(te);
    let chord_raw = chord_vec - span * span.dot(chord_vec);
    let chord = chord_raw.normalize();
    let chord_rate = vel(le) - vel(te);
    // d(unit x)/dt = (I - x x^T) dx/dt / |x|
    let unit_rate = |x: DVec3, rate: DVec3, length: f64| (rate - x * x.dot(rate)) / length;
    let omega = chord.cross(unit_rate(chord, chord_rate, chord_vec.length()))
        + span.cross(unit_rate(span, span_rate, span_vec.length()));
    let normal = chord.cross(span);
    let v_mid = vel(mid);
    let normal_velocity_rate = at(mid, 2).dot(normal) + v_mid.dot(omega.cross(normal));
    let s = StripKinematics {
        wing: 0,
        body: 0,
        point_world: pos(mid),
        velocity_world: vel(le),
        omega_world: omega,
        normal_world: normal,
        chord_dir_world: chord,
        span_dir_world: span,
        chord: strip.chord_m,
        width: strip.width_m,
        area: strip.area_m2,
        pivot_fraction: 0.0,
    };
    (s, normal_velocity_rate)
}

/// The three parts of one strip's force at one instant: translational, rotational, added mass.
fn strip_forces(strip: &BladeStrip, markers: &[[DVec3; 3]], settings: &AeroSettings) -> [DVec3; 3] {
    let (s, normal_velocity_rate) = strip_state(strip, markers);
    let flow = Flow {
        air_velocity_world: DVec3::ZERO,
        density: settings.air_density_kg_m3,
    };
    let translational = QuasiSteady {
        fit: settings.fit,
        rotational: false,
        c_rot: None,
    }
    .strip_force(&s, &flow);
    let rotational = if settings.rotational {
        rotational_force(&s, &flow, theoretical_c_rot(&s))
    } else {
        DVec3::ZERO
    };
    let added_mass = if settings.added_mass {
        let m_a = crate::aero::added_mass::strip_added_mass(&s, &flow);
        -m_a * normal_velocity_rate * s.normal_world
    } else {
        DVec3::ZERO
    };
    [translational, rotational, added_mass]
}

/// The aerodynamic force at `samples` instants evenly over one cycle from t/T = 0, on strips
/// cut by [`blade_strips`] with the description's `[aero]` settings.
pub fn aero(wing: &DeformingWing, samples: usize) -> Result<AeroSeries, StripError> {
    aero_at(wing, super::inertia::cycle_phases(samples))
}

/// The aerodynamic force at the phases `phase` (t/T from the flap angle's maximum).
pub fn aero_at(wing: &DeformingWing, phase: Vec<f64>) -> Result<AeroSeries, StripError> {
    aero_with(wing, &wing.build.aero, phase)
}

/// The aerodynamic force at the phases `phase` with `settings` in place of the description's
/// (the load cell's diagnosis takes every part, whether the model includes it or not).
pub fn aero_with(
    wing: &DeformingWing,
    settings: &AeroSettings,
    phase: Vec<f64>,
) -> Result<AeroSeries, StripError> {
    let settings = *settings;
    if settings.model == AeroModelKind::Vortex {
        let run = super::lattice::cached_cycle(wing, &settings.lattice, settings.air_density_kg_m3)
            .map_err(|e| StripError {
                wing: wing.build.path.display().to_string(),
                why: format!("the vortex lattice failed: {e}"),
            })?;
        let total: Vec<DVec3> = phase.iter().map(|&p| run.at(p)).collect();
        return Ok(AeroSeries {
            phase,
            strips: Vec::new(),
            parts: LATTICE_PARTS.to_vec(),
            lattice: Some(run),
            force: vec![total.clone()],
            total,
        });
    }
    let strips = blade_strips(wing, settings.strips)?;
    let samples = phase.len();
    let mut force = vec![Vec::with_capacity(samples); AERO_PARTS.len()];
    let mut total = Vec::with_capacity(samples);
    for &p in &phase {
        let markers = wing.markers_at(p);
        let mut parts = [DVec3::ZERO; 3];
        for strip in &strips {
            for (sum, f) in parts
                .iter_mut()
                .zip(strip_forces(strip, &markers, &settings))
            {
                *sum += f;
            }
        }
        for (series, f) in force.iter_mut().zip(parts) {
            series.push(f);
        }
        total.push(parts.iter().sum());
    }
    Ok(AeroSeries {
        phase,
        strips,
        parts: AERO_PARTS.to_vec(),
        lattice: None,
        force,
        total,
    })
}
