//! Forward and inverse dynamics in generalized coordinates with aerodynamic loads.
//!
//! Senda et al. (seed 000) Eq. (1):
//! `(M - F_s) q'' + M' q' - 1/2 d/dq (q'^T M q') + dV/dq - tau_sv - tau_d = tau_control`.
//! Here the velocity-product and gravity terms are `h(q, q')` from Newton-Euler, the
//! velocity-dependent aerodynamic load is `Q_aero` (= tau_d), and the added mass of the fluid
//! moving with the wings is `-(A q'' + b)` (so `F_s = -A`, `tau_sv = -b`, `A` symmetric positive
//! semi-definite). The balance used everywhere below is
//! `(M + A) q'' + h - Q_aero + b = tau`, where `tau` is the generalized force supplied by muscles
//! (joint coordinates) and by the tether (base coordinates, zero in free flight).

use super::model::Multibody;
use super::tree::{BodyState, Wrench};
use nalgebra::{DMatrix, DVector};

/// Aerodynamic loads in generalized form.
#[derive(Debug, Clone)]
pub struct GeneralizedLoads {
    /// Velocity-dependent aerodynamic generalized force `Q_aero`.
    pub aero: DVector<f64>,
    /// Per-body aerodynamic wrenches behind `aero` (used by Newton-Euler inverse dynamics).
    pub wrenches: Vec<Wrench>,
    /// Added-mass matrix `A` (acts as `-A q''`).
    pub added_mass: DMatrix<f64>,
    /// Added-mass velocity-product term `b` (acts as `-b`).
    pub added_mass_bias: DVector<f64>,
}

impl GeneralizedLoads {
    /// No aerodynamic load at all.
    pub fn zero(n: usize, bodies: usize) -> Self {
        Self {
            aero: DVector::zeros(n),
            wrenches: vec![Wrench::default(); bodies],
            added_mass: DMatrix::zeros(n, n),
            added_mass_bias: DVector::zeros(n),
        }
    }
}

/// Why the accelerations could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The free block of `M + A` is not positive definite.
    #[error("the mass matrix of the free coordinates is not positive definite")]
    NotPositiveDefinite,
}

/// Result of a mixed forward/inverse solve.
#[derive(Debug, Clone)]
pub struct Accelerations {
    /// All generalized accelerations (free ones solved, prescribed ones as given).
    pub qdd: DVector<f64>,
    /// Generalized force every coordinate needs: the given one on free coordinates, the
    /// muscle or tether load on prescribed ones.
    pub tau: DVector<f64>,
}

/// Mixed dynamics: coordinates in `free` move under the generalized forces `tau_free` (one per
/// free coordinate); the others follow `qdd_prescribed` (entries at free indices are ignored).
pub fn solve_accelerations(
    mb: &Multibody,
    states: &[BodyState],
    qd: &[f64],
    qdd_prescribed: &[f64],
    free: &[usize],
    tau_free: &[f64],
    loads: &GeneralizedLoads,
) -> Result<Accelerations, SolveError> {
    let n = mb.dof();
    let m = mb.mass_matrix(states) + &loads.added_mass;
    let h = mb.bias_forces(states, qd);
    // net load with accelerations zero: h - Q + b
    let rest = &h - &loads.aero + &loads.added_mass_bias;
    let mut qdd = DVector::from_column_slice(qdd_prescribed);
    for &i in free {
        qdd[i] = 0.0;
    }
    if !free.is_empty() {
        let k = free.len();
        let mut m_uu = DMatrix::zeros(k, k);
        let mut rhs = DVector::zeros(k);
        let known = &m * &qdd; // only prescribed accelerations contribute (free ones are zero)
        for (a, &i) in free.iter().enumerate() {
            rhs[a] = tau_free[a] - rest[i] - known[i];
            for (b, &j) in free.iter().enumerate() {
                m_uu[(a, b)] = m[(i, j)];
            }
        }
        let chol = m_uu.cholesky().ok_or(SolveError::NotPositiveDefinite)?;
        let sol = chol.solve(&rhs);
        for (a, &i) in free.iter().enumerate() {
            qdd[i] = sol[a];
        }
    }
    let tau = &m * &qdd + &rest;
    debug_assert_eq!(tau.len(), n);
    Ok(Accelerations { qdd, tau })
}

/// Inverse dynamics by Newton-Euler with the aerodynamic wrenches and the added mass:
/// `tau = RNEA(q, q', q'', wrenches) + A q'' + b`. With the base coordinates held, the base
/// entries of `tau` are the load the tether applies to the animal.
pub fn inverse_dynamics(
    mb: &Multibody,
    states: &[BodyState],
    qd: &[f64],
    qdd: &[f64],
    loads: &GeneralizedLoads,
) -> DVector<f64> {
    let qdd_v = DVector::from_column_slice(qdd);
    mb.inverse_dynamics(states, qd, qdd, &loads.wrenches)
        + &loads.added_mass * qdd_v
        + &loads.added_mass_bias
}
