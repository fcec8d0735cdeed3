//! What the deformation looks like: the twist of each rib about the leading edge over the cycle
//! (seed 001, Fig. 10) and the flapping expansion (seed 001, section 3.3: the tip's travel from
//! its highest to its lowest point, deformed minus rigid; the Dove's 44.1 mm, 11.5 %).

use super::DeformingWing;
use super::map::apply;
use super::wing::MarkerRole;
use glam::DVec3;

/// One rib's twist over the cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct RibTwist {
    /// The rib's name.
    pub rib: String,
    /// Twist at each instant of the series, rad.
    pub twist_rad: Vec<f64>,
}

/// The twist of every rib (a rod from a leading-edge marker to a trailing-edge marker) at the
/// given phases. The twist is the angle of the rib's chord (its first marker to its last) about
/// the leading edge's tangent there (the direction between the neighbouring leading-edge
/// markers, root to tip), measured in the plane normal to the tangent from the aft flap axis
/// (`-x`, the chord of a wing that only flaps): positive when the trailing edge is above the
/// leading edge's level in that plane, that is nose down, as the downstroke twists a flexible
/// wing. A rigid wing that only flaps about `x` keeps a constant twist.
pub fn rib_twist(wing: &DeformingWing, phases: &[f64]) -> Vec<RibTwist> {
    let build = &wing.build;
    let le = build.with_role(MarkerRole::LeadingEdge);
    build
        .ribs()
        .map(|rib| {
            let (a, b) = (rib.markers[0], rib.markers[rib.markers.len() - 1]);
            let k = le
                .iter()
                .position(|&m| m == a)
                .expect("a rib starts on the leading edge");
            let (prev, next) = (le[k.saturating_sub(1)], le[(k + 1).min(le.len() - 1)]);
            let twist_rad = phases
                .iter()
                .map(|&p| {
                    let t = wing.stroke.time_at(p);
                    let at = |m: usize| wing.motions[m].at(t)[0];
                    let e = (at(next) - at(prev)).normalize();
                    let normal_part = |v: DVec3| v - e * e.dot(v);
                    let chord = normal_part(at(b) - at(a));
                    let aft = normal_part(-DVec3::X).normalize();
                    aft.cross(chord).dot(e).atan2(aft.dot(chord))
                })
                .collect();
            RibTwist {
                rib: rib.name.clone(),
                twist_rad,
            }
        })
        .collect()
}

/// The tip's travel from its highest to its lowest point over the cycle.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Expansion {
    /// The deformed wing's tip travel, m.
    pub deformed_m: f64,
    /// The travel of the tip of the wing held rigid in its reference shape and flapped by the
    /// fitted flap angle about the flap axis, m.
    pub rigid_m: f64,
    /// Deformed minus rigid, m.
    pub expansion_m: f64,
    /// The expansion as a fraction of the rigid travel.
    pub fraction: f64,
}

/// The flapping expansion at the given phases (the tip is the last leading-edge marker).
pub fn expansion(wing: &DeformingWing, phases: &[f64]) -> Expansion {
    let tip = wing.build.tip();
    let reference = wing.motions[tip].at(wing.stroke.time_at(0.0))[0] - wing.build.hinge;
    let flap0 = wing.stroke.flap.sample(wing.stroke.origin_s).value;
    let travel = |points: Vec<DVec3>| {
        let by_height = |a: &&DVec3, b: &&DVec3| a.z.total_cmp(&b.z);
        let high = points.iter().max_by(by_height).copied().unwrap_or_default();
        let low = points.iter().min_by(by_height).copied().unwrap_or_default();
        (high - low).length()
    };
    let deformed_m = travel(
        phases
            .iter()
            .map(|&p| wing.motions[tip].at(wing.stroke.time_at(p))[0])
            .collect(),
    );
    let rigid_m = travel(
        phases
            .iter()
            .map(|&p| {
                let angle = wing.stroke.flap.sample(wing.stroke.time_at(p)).value - flap0;
                glam::DQuat::from_axis_angle(DVec3::X, angle) * reference
            })
            .collect(),
    );
    Expansion {
        deformed_m,
        rigid_m,
        expansion_m: deformed_m - rigid_m,
        fraction: (deformed_m - rigid_m) / rigid_m,
    }
}

/// The wing's elements at one instant, for frames: every film triangle and rod segment with its
/// own corner points (not shared), the points' accelerations, and each cell's part (an index
/// into [`super::mass::WingMasses::parts`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Corner points, m, rig frame.
    pub points: Vec<DVec3>,
    /// Their accelerations, m/s^2.
    pub acceleration: Vec<DVec3>,
    /// Film triangles (point indices) and the part of each.
    pub triangles: Vec<([usize; 3], usize)>,
    /// Rod segments and the part of each.
    pub segments: Vec<([usize; 2], usize)>,
}

/// The wing's elements mapped to phase `phase` (t/T).
pub fn snapshot(wing: &DeformingWing, phase: f64) -> Snapshot {
    let markers = wing.markers_at(phase);
    let positions: Vec<DVec3> = markers.iter().map(|m| m[0]).collect();
    let accelerations: Vec<DVec3> = markers.iter().map(|m| m[2]).collect();
    let mut s = Snapshot {
        points: Vec::new(),
        acceleration: Vec::new(),
        triangles: Vec::new(),
        segments: Vec::new(),
    };
    for (k, part) in wing.masses.parts.iter().enumerate() {
        for corners in &part.corners {
            let start = s.points.len();
            for w in corners {
                s.points.push(apply(w, &positions));
                s.acceleration.push(apply(w, &accelerations));
            }
            match corners.len() {
                3 => s.triangles.push(([start, start + 1, start + 2], k)),
                _ => s.segments.push(([start, start + 1], k)),
            }
        }
    }
    s
}
