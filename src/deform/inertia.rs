//! The inertial force of the deforming wing, part by part (seed 001, section 2.6): d'Alembert's
//! `F = -sum_i m_i a_i` over each part's particles, with the particle accelerations from the
//! map of the fitted marker motions ([`super::map`], [`super::fit`]). The map is linear in the
//! markers, so a part's force is `-sum_j W_j a_j` with `W_j` the marker masses of
//! [`super::mass::Part::marker_masses`]. This is the force the wing's acceleration puts on the
//! mechanism, and with the aerodynamic force it is what the load cell reads.

use super::DeformingWing;
use glam::DVec3;

/// The inertial force over one cycle, part by part, for the measured (left) wing.
#[derive(Debug, Clone, PartialEq)]
pub struct InertiaSeries {
    /// Phase t/T of each instant, from the flap angle's maximum.
    pub phase: Vec<f64>,
    /// Part names (film first, then the rods).
    pub parts: Vec<String>,
    /// Force per part and instant, N, rig frame.
    pub force: Vec<Vec<DVec3>>,
    /// Sum over the parts, N.
    pub total: Vec<DVec3>,
    /// Standard deviation of each part's force from the markers' scatter about their fits, N,
    /// per part and instant (the markers' errors independent; see [`noise_sd`]).
    pub noise_sd: Vec<Vec<DVec3>>,
    /// The same for the sum over the parts, N.
    pub total_noise_sd: Vec<DVec3>,
}

impl InertiaSeries {
    /// The total of both wings, the right one the mirror image of the left across the rig's
    /// `x`-`z` plane (the seed measures one wing and assumes the other alike): `(2 F_x, 0, 2 F_z)`.
    pub fn both_wings(&self) -> Vec<DVec3> {
        mirrored_pair(&self.total)
    }
}

/// A force on the left wing and its mirror image on the right, across the rig's `x`-`z`
/// plane, added: `(2 F_x, 0, 2 F_z)`.
pub fn mirrored_pair(left: &[DVec3]) -> Vec<DVec3> {
    left.iter()
        .map(|f| DVec3::new(2.0 * f.x, 0.0, 2.0 * f.z))
        .collect()
}

/// The standard deviation of `-sum_j W_j a_j` for marker masses `W_j` and independent marker
/// errors of variance `variance[j]` (per coordinate): `sqrt(sum_j W_j^2 Var a_j)`.
pub fn noise_sd(marker_masses: &[f64], variance: &[DVec3]) -> DVec3 {
    marker_masses
        .iter()
        .zip(variance)
        .map(|(w, v)| w * w * *v)
        .sum::<DVec3>()
        .map(f64::sqrt)
}

/// `samples` instants evenly over one cycle from t/T = 0.
pub fn cycle_phases(samples: usize) -> Vec<f64> {
    (0..samples).map(|k| k as f64 / samples as f64).collect()
}

/// The inertial force at `samples` instants evenly over one cycle from t/T = 0.
pub fn inertia(wing: &DeformingWing, samples: usize) -> InertiaSeries {
    inertia_at(wing, cycle_phases(samples))
}

/// The inertial force at the phases `phase` (t/T from the flap angle's maximum).
pub fn inertia_at(wing: &DeformingWing, phase: Vec<f64>) -> InertiaSeries {
    let samples = phase.len();
    let parts = &wing.masses.parts;
    let mut force = vec![Vec::with_capacity(samples); parts.len()];
    let mut total = Vec::with_capacity(samples);
    let mut noise = vec![Vec::with_capacity(samples); parts.len()];
    let mut total_noise = Vec::with_capacity(samples);
    let whole: Vec<f64> = (0..wing.motions.len())
        .map(|j| parts.iter().map(|p| p.marker_masses[j]).sum())
        .collect();
    for &p in &phase {
        let t = wing.stroke.time_at(p);
        let accel: Vec<DVec3> = wing.motions.iter().map(|m| m.at(t)[2]).collect();
        let variance: Vec<DVec3> = wing
            .motions
            .iter()
            .map(|m| m.acceleration_variance(t))
            .collect();
        for (part, series) in parts.iter().zip(noise.iter_mut()) {
            series.push(noise_sd(&part.marker_masses, &variance));
        }
        total_noise.push(noise_sd(&whole, &variance));
        let mut sum = DVec3::ZERO;
        for (part, series) in parts.iter().zip(force.iter_mut()) {
            let f = -part
                .marker_masses
                .iter()
                .zip(&accel)
                .map(|(w, a)| *w * *a)
                .sum::<DVec3>();
            series.push(f);
            sum += f;
        }
        total.push(sum);
    }
    InertiaSeries {
        phase,
        parts: parts.iter().map(|p| p.name.clone()).collect(),
        force,
        total,
        noise_sd: noise,
        total_noise_sd: total_noise,
    }
}
