//! The simple method of Senda et al. (seed 000, section 2.2.1, Eqs. 2-4).

use super::{Flow, StripKinematics};
use glam::DVec3;

/// Strip theory on the normal flow: `df_z = 1/2 rho v_z^2 C_n dS` (Eq. 2), directed against the
/// strip's motion normal to itself, and a chordwise force `f_x = k f_z` (Eq. 4).
///
/// Signs: `v_z = (V_air - v_strip) . n` is the normal component of the air relative to the strip
/// (`n` the dorsal normal); the normal force is `1/2 rho C_n v_z |v_z| dS n`, so it pushes the
/// strip the way the air crosses it. The chordwise force is `k` times that signed normal force,
/// along the chord towards the leading edge (the seed gives Eq. 4 as a plain ratio; reading it with
/// the signed `f_z` is the literal one, and a negative `k` reverses it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimpleMethod {
    /// Normal-force coefficient `C_n` (the seed fits it to the balance; no value is given).
    pub c_n: f64,
    /// Ratio `k` of chordwise to normal force.
    pub k: f64,
}

impl SimpleMethod {
    /// Force on one strip, world frame.
    pub fn strip_force(&self, s: &StripKinematics, flow: &Flow) -> DVec3 {
        let v_z = s.relative_air_velocity(flow).dot(s.normal_world);
        let f_z = 0.5 * flow.density * self.c_n * v_z * v_z.abs() * s.area;
        f_z * s.normal_world + self.k * f_z * s.chord_dir_world
    }
}
