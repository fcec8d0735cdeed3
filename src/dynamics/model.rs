//! Generalized coordinates over a rigid-body tree.
//!
//! The tree has one coordinate per joint; an animal's generalized coordinates may drive several
//! tree joints at once (both wings share the flapping angle, mirrored). The map is linear and
//! constant, `q_tree = S q`, so `M = S^T M_tree S`, `Q = S^T Q_tree`, and velocities and
//! accelerations map by the same `S` (Lagrange's equations under a holonomic linear constraint).

use super::tree::{BodyAcceleration, BodyState, RigidBodyTree, Wrench};
use glam::DVec3;
use nalgebra::{DMatrix, DVector};

/// A multibody system in generalized coordinates.
#[derive(Debug, Clone)]
pub struct Multibody {
    /// The underlying tree.
    pub tree: RigidBodyTree,
    /// Coupling `S` (tree dof x generalized dof).
    pub coupling: DMatrix<f64>,
    /// Names of the generalized coordinates, e.g. `x`, `theta_t`, `beta`.
    pub coordinate_names: Vec<String>,
    /// Gravity, world frame, m/s^2.
    pub gravity_world: DVec3,
}

impl Multibody {
    /// Number of generalized coordinates.
    pub fn dof(&self) -> usize {
        self.coupling.ncols()
    }

    /// Index of a named coordinate.
    pub fn coordinate(&self, name: &str) -> Option<usize> {
        self.coordinate_names.iter().position(|n| n == name)
    }

    fn generalized_to_tree(&self, v: &[f64]) -> Vec<f64> {
        (&self.coupling * DVector::from_column_slice(v))
            .iter()
            .copied()
            .collect()
    }

    fn tree_to_generalized(&self, v: &[f64]) -> DVector<f64> {
        self.coupling.transpose() * DVector::from_column_slice(v)
    }

    /// Body poses and velocities for generalized `q`, `qd`.
    pub fn body_states(&self, q: &[f64], qd: &[f64]) -> Vec<BodyState> {
        self.tree
            .body_states(&self.generalized_to_tree(q), &self.generalized_to_tree(qd))
    }

    /// Generalized mass matrix `S^T M_tree S`.
    pub fn mass_matrix(&self, states: &[BodyState]) -> DMatrix<f64> {
        let n = self.tree.dof();
        let m_tree = DMatrix::from_row_slice(n, n, &self.tree.mass_matrix(states));
        self.coupling.transpose() * m_tree * &self.coupling
    }

    /// Inverse dynamics: generalized forces `M qdd + h(q, qd) - Q_ext` (gravity included).
    pub fn inverse_dynamics(
        &self,
        states: &[BodyState],
        qd: &[f64],
        qdd: &[f64],
        external: &[Wrench],
    ) -> DVector<f64> {
        let tau = self.tree.inverse_dynamics(
            states,
            &self.generalized_to_tree(qd),
            &self.generalized_to_tree(qdd),
            self.gravity_world,
            external,
        );
        self.tree_to_generalized(&tau)
    }

    /// Velocity-product and gravity terms `h(q, qd)` (inverse dynamics at zero acceleration and
    /// no external load).
    pub fn bias_forces(&self, states: &[BodyState], qd: &[f64]) -> DVector<f64> {
        self.inverse_dynamics(states, qd, &vec![0.0; self.dof()], &[])
    }

    /// Generalized forces of external wrenches (one per tree body).
    pub fn generalized_forces(&self, states: &[BodyState], external: &[Wrench]) -> DVector<f64> {
        self.tree_to_generalized(&self.tree.generalized_forces(states, external))
    }

    /// Linear-velocity Jacobian of a point fixed to tree body `body`, in generalized
    /// coordinates: column `k` is d(v_point)/d(qd_k).
    pub fn point_jacobian(&self, states: &[BodyState], body: usize, point: DVec3) -> Vec<DVec3> {
        let cols = self.tree.point_jacobian(states, body, point);
        (0..self.dof())
            .map(|k| {
                cols.iter()
                    .enumerate()
                    .map(|(i, (v, _))| *v * self.coupling[(i, k)])
                    .sum()
            })
            .collect()
    }

    /// The component along `direction` of [`Self::point_jacobian`] (column `k`:
    /// `d(v_point . direction)/d(qd_k)`), the tree's columns written into `scratch` (a buffer
    /// the caller reuses over many points).
    pub fn point_jacobian_along(
        &self,
        states: &[BodyState],
        body: usize,
        point: DVec3,
        direction: DVec3,
        scratch: &mut Vec<(DVec3, DVec3)>,
    ) -> DVector<f64> {
        self.tree.point_jacobian_into(states, body, point, scratch);
        DVector::from_fn(self.dof(), |k, _| {
            scratch
                .iter()
                .enumerate()
                .map(|(i, (v, _))| *v * self.coupling[(i, k)])
                .sum::<DVec3>()
                .dot(direction)
        })
    }

    /// Velocity-product accelerations of every tree body (their accelerations at `qdd = 0`).
    pub fn bias_accelerations(&self, states: &[BodyState], qd: &[f64]) -> Vec<BodyAcceleration> {
        self.tree.body_accelerations(
            states,
            &self.generalized_to_tree(qd),
            &vec![0.0; self.tree.dof()],
        )
    }

    /// Total mechanical energy `T + V`.
    pub fn energy(&self, states: &[BodyState]) -> f64 {
        self.tree.kinetic_energy(states) + self.tree.potential_energy(states, self.gravity_world)
    }
}
