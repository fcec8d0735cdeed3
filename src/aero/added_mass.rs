//! Added mass of the wing strips: the fluid accelerated with the wing (the `F_s q'' + tau_sv` term
//! of Senda et al. Eq. 1).
//!
//! A flat plate of chord `c` accelerating normal to itself carries the added mass per unit span
//! `m_a = rho pi c^2 / 4` (Newman, *Marine Hydrodynamics*, 1977, section 4.13; Katz & Plotkin,
//! *Low-Speed Aerodynamics*, 2nd ed., section 13.7), acting at mid-chord against the normal
//! acceleration: `F = -m_a dy (a . n) n`. With `a = J q'' + a_bias` this gives the generalized
//! load `-(A q'' + b)`, `A = sum m_a dy J_n^T J_n`, `b = sum m_a dy J_n^T (a_bias . n)`.

use super::{Flow, StripKinematics};

/// Added mass of one strip, kg.
pub fn strip_added_mass(strip: &StripKinematics, flow: &Flow) -> f64 {
    flow.density * std::f64::consts::PI * strip.chord * strip.chord / 4.0 * strip.width
}
