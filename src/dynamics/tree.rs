//! A general rigid-body tree: bodies connected by one-degree-of-freedom joints (hinges and
//! sliders), evaluated in the world frame in f64.
//!
//! Owns forward kinematics, body Jacobians, the joint-space mass matrix, recursive Newton-Euler
//! inverse dynamics, and the energy and momentum used by the invariant tests.
//!
//! Formulation (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 5 and 6, written here
//! with 3-vectors in the world frame rather than spatial vectors):
//! - the mass matrix is assembled from the body Jacobians,
//!   `M = sum_b m_b Jv_b^T Jv_b + Jw_b^T I_b Jw_b` (`Jv_b` at the centre of mass, `I_b` the world
//!   inertia about it); this is the same matrix the composite-rigid-body algorithm produces;
//! - velocity-product and gravity terms come from the recursive Newton-Euler algorithm (RNEA)
//!   with zero joint accelerations, and inverse dynamics is the full RNEA.
//!
//! A floating base restricted to the vertical plane is three joints at the root (slide along x,
//! slide along z, hinge about the pitch axis) with massless links between them; several degrees
//! of freedom at one anatomical joint (a wing's flap, lead-lag and feather) are chains of hinges
//! with massless links. Bodies are stored in topological order: a parent precedes its children.

use glam::{DMat3, DQuat, DVec3};

/// Kind of a one-degree-of-freedom joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation by `q` radians about the joint axis (right-hand rule).
    Revolute,
    /// Translation by `q` metres along the joint axis.
    Prismatic,
}

/// The joint that connects a body to its parent.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Index of the parent body; `None` for a joint fixed to the world.
    pub parent: Option<usize>,
    /// Position of the joint origin in the parent's frame (world frame for a root).
    pub offset_parent: DVec3,
    /// Unit axis in the parent's frame (the joint frame is the parent frame translated).
    pub axis_parent: DVec3,
    /// Hinge or slider.
    pub kind: JointKind,
}

/// One rigid body and the joint to its parent. The body frame's origin is the joint origin.
#[derive(Debug, Clone)]
pub struct Body {
    /// Name used in messages and outputs.
    pub name: String,
    /// Mass in kg (zero for a massless link of a multi-axis joint).
    pub mass_kg: f64,
    /// Centre of mass in the body frame.
    pub com_body: DVec3,
    /// Inertia tensor about the centre of mass, body frame, kg m^2.
    pub inertia_com_body: DMat3,
    /// The joint to the parent.
    pub joint: Joint,
}

/// Pose and velocity of one body in the world frame.
#[derive(Debug, Clone, Copy)]
pub struct BodyState {
    /// Body-to-world rotation.
    pub rotation: DMat3,
    /// Body origin (= joint origin) in the world.
    pub origin_world: DVec3,
    /// Angular velocity, world frame.
    pub omega_world: DVec3,
    /// Velocity of the body origin, world frame.
    pub velocity_world: DVec3,
    /// The joint axis in the world frame.
    pub axis_world: DVec3,
}

impl BodyAcceleration {
    /// Acceleration of a point at `point_world` fixed to a body in `state` (rigid-body kinematics).
    pub fn point_acceleration(&self, state: &BodyState, point_world: DVec3) -> DVec3 {
        let r = point_world - state.origin_world;
        let w = state.omega_world;
        self.accel_origin_world + self.alpha_world.cross(r) + w.cross(w.cross(r))
    }
}

impl BodyState {
    /// World position of a point given in the body frame.
    pub fn point_world(&self, p_body: DVec3) -> DVec3 {
        self.origin_world + self.rotation * p_body
    }
    /// World velocity of a point given in the body frame (rigid-body kinematics).
    pub fn point_velocity_world(&self, p_body: DVec3) -> DVec3 {
        self.velocity_world + self.omega_world.cross(self.rotation * p_body)
    }
}

/// Angular and origin acceleration of one body, world frame.
#[derive(Debug, Clone, Copy)]
pub struct BodyAcceleration {
    /// Angular acceleration.
    pub alpha_world: DVec3,
    /// Acceleration of the body origin.
    pub accel_origin_world: DVec3,
}

/// A force and a moment applied to one body, both in the world frame; the moment is about the
/// body origin.
#[derive(Debug, Clone, Copy, Default)]
pub struct Wrench {
    /// Force, N.
    pub force_world: DVec3,
    /// Moment about the body origin, N m.
    pub moment_origin_world: DVec3,
}

impl Wrench {
    /// Adds a force applied at `point_world` to a wrench about `origin_world`.
    pub fn add_force_at(&mut self, force_world: DVec3, point_world: DVec3, origin_world: DVec3) {
        self.force_world += force_world;
        self.moment_origin_world += (point_world - origin_world).cross(force_world);
    }
}

/// A tree of rigid bodies, one joint coordinate per body.
#[derive(Debug, Clone, Default)]
pub struct RigidBodyTree {
    /// Bodies in topological order.
    pub bodies: Vec<Body>,
}

impl RigidBodyTree {
    /// Number of joint coordinates (one per body).
    pub fn dof(&self) -> usize {
        self.bodies.len()
    }

    /// Appends a body; returns its index. Panics if the parent does not precede it, which is a
    /// programming error of the model builder, never a user input.
    pub fn add_body(&mut self, body: Body) -> usize {
        if let Some(p) = body.joint.parent {
            assert!(p < self.bodies.len(), "parent must precede child");
        }
        self.bodies.push(body);
        self.bodies.len() - 1
    }

    /// The chain of joints from the root to `body`, root first.
    pub fn ancestors(&self, body: usize) -> Vec<usize> {
        let mut chain = vec![body];
        let mut b = body;
        while let Some(p) = self.bodies[b].joint.parent {
            chain.push(p);
            b = p;
        }
        chain.reverse();
        chain
    }

    /// Forward kinematics: pose and velocity of every body for joint positions `q` and rates `qd`.
    pub fn body_states(&self, q: &[f64], qd: &[f64]) -> Vec<BodyState> {
        let mut out: Vec<BodyState> = Vec::with_capacity(self.bodies.len());
        for (i, body) in self.bodies.iter().enumerate() {
            let j = &body.joint;
            let (rot_p, o_p, w_p, v_p) = match j.parent {
                Some(p) => {
                    let s = &out[p];
                    (s.rotation, s.origin_world, s.omega_world, s.velocity_world)
                }
                None => (DMat3::IDENTITY, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO),
            };
            let axis_world = rot_p * j.axis_parent;
            let joint_origin = o_p + rot_p * j.offset_parent;
            let state = match j.kind {
                JointKind::Revolute => {
                    let rot = rot_p * DMat3::from_quat(DQuat::from_axis_angle(j.axis_parent, q[i]));
                    BodyState {
                        rotation: rot,
                        origin_world: joint_origin,
                        omega_world: w_p + axis_world * qd[i],
                        velocity_world: v_p + w_p.cross(joint_origin - o_p),
                        axis_world,
                    }
                }
                JointKind::Prismatic => {
                    let origin = joint_origin + axis_world * q[i];
                    BodyState {
                        rotation: rot_p,
                        origin_world: origin,
                        omega_world: w_p,
                        velocity_world: v_p + w_p.cross(origin - o_p) + axis_world * qd[i],
                        axis_world,
                    }
                }
            };
            out.push(state);
        }
        out
    }

    /// Accelerations of every body for joint accelerations `qdd`, given the states from
    /// [`Self::body_states`]. With `qdd = 0` this is the velocity-product (bias) acceleration.
    ///
    /// Revolute: `alpha = alpha_p + s qdd + w_p x s qd`,
    /// `a_o = a_p + alpha_p x r + w_p x (w_p x r)`;
    /// prismatic adds `s qdd + 2 w_p x s qd` to `a_o` (Coriolis), with `r = o - o_p`.
    pub fn body_accelerations(
        &self,
        states: &[BodyState],
        qd: &[f64],
        qdd: &[f64],
    ) -> Vec<BodyAcceleration> {
        let mut out: Vec<BodyAcceleration> = Vec::with_capacity(self.bodies.len());
        for (i, body) in self.bodies.iter().enumerate() {
            let s = &states[i];
            let (alpha_p, a_p, w_p, o_p) = match body.joint.parent {
                Some(p) => (
                    out[p].alpha_world,
                    out[p].accel_origin_world,
                    states[p].omega_world,
                    states[p].origin_world,
                ),
                None => (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO),
            };
            let r = s.origin_world - o_p;
            let base = a_p + alpha_p.cross(r) + w_p.cross(w_p.cross(r));
            let acc = match body.joint.kind {
                JointKind::Revolute => BodyAcceleration {
                    alpha_world: alpha_p + s.axis_world * qdd[i] + w_p.cross(s.axis_world * qd[i]),
                    accel_origin_world: base,
                },
                JointKind::Prismatic => BodyAcceleration {
                    alpha_world: alpha_p,
                    accel_origin_world: base
                        + s.axis_world * qdd[i]
                        + 2.0 * w_p.cross(s.axis_world * qd[i]),
                },
            };
            out.push(acc);
        }
        out
    }

    /// Jacobian of a point fixed to `body` at `point_world`: returns, per joint coordinate, the
    /// (linear velocity, angular velocity) column; zero for joints not on the body's chain.
    pub fn point_jacobian(
        &self,
        states: &[BodyState],
        body: usize,
        point_world: DVec3,
    ) -> Vec<(DVec3, DVec3)> {
        let mut cols = Vec::new();
        self.point_jacobian_into(states, body, point_world, &mut cols);
        cols
    }

    /// [`Self::point_jacobian`] written into `cols` (resized to the number of bodies), so that
    /// a caller evaluating many points reuses one buffer.
    pub fn point_jacobian_into(
        &self,
        states: &[BodyState],
        body: usize,
        point_world: DVec3,
        cols: &mut Vec<(DVec3, DVec3)>,
    ) {
        cols.clear();
        cols.resize(self.bodies.len(), (DVec3::ZERO, DVec3::ZERO));
        let mut next = Some(body);
        while let Some(k) = next {
            let s = &states[k];
            cols[k] = match self.bodies[k].joint.kind {
                JointKind::Revolute => (
                    s.axis_world.cross(point_world - s.origin_world),
                    s.axis_world,
                ),
                JointKind::Prismatic => (s.axis_world, DVec3::ZERO),
            };
            next = self.bodies[k].joint.parent;
        }
    }

    /// World inertia tensor of a body about its centre of mass.
    fn inertia_world(&self, states: &[BodyState], b: usize) -> DMat3 {
        let r = states[b].rotation;
        r * self.bodies[b].inertia_com_body * r.transpose()
    }

    /// Joint-space mass matrix (row-major, `dof x dof`) from the body Jacobians.
    pub fn mass_matrix(&self, states: &[BodyState]) -> Vec<f64> {
        let n = self.dof();
        let mut m = vec![0.0; n * n];
        for (b, body) in self.bodies.iter().enumerate() {
            if body.mass_kg == 0.0 && body.inertia_com_body == DMat3::ZERO {
                continue;
            }
            let com = states[b].point_world(body.com_body);
            let jac = self.point_jacobian(states, b, com);
            let inertia = self.inertia_world(states, b);
            let chain = self.ancestors(b);
            for &i in &chain {
                for &j in &chain {
                    let (vi, wi) = jac[i];
                    let (vj, wj) = jac[j];
                    m[i * n + j] += body.mass_kg * vi.dot(vj) + wi.dot(inertia * wj);
                }
            }
        }
        m
    }

    /// Recursive Newton-Euler inverse dynamics: the joint forces `tau` such that
    /// `M qdd + C(q, qd) qd + G(q) = tau + Q_ext`, where `Q_ext` is produced by the external
    /// wrenches `external` (one per body, may be empty) and gravity is the world vector `gravity`.
    ///
    /// Backward pass (Featherstone 2008, Table 5.1): body force `F = m (a_c - g) - f_ext`,
    /// moment about the centre of mass `N = I alpha + w x I w`, accumulated to each joint origin
    /// with the children's transmitted loads; hinge: `tau = s . n`, slider: `tau = s . f`.
    pub fn inverse_dynamics(
        &self,
        states: &[BodyState],
        qd: &[f64],
        qdd: &[f64],
        gravity_world: DVec3,
        external: &[Wrench],
    ) -> Vec<f64> {
        let n = self.dof();
        let acc = self.body_accelerations(states, qd, qdd);
        let mut force = vec![DVec3::ZERO; n];
        let mut moment = vec![DVec3::ZERO; n];
        for b in 0..n {
            let body = &self.bodies[b];
            let s = &states[b];
            let c = s.rotation * body.com_body;
            let w = s.omega_world;
            let a = &acc[b];
            let a_com = a.accel_origin_world + a.alpha_world.cross(c) + w.cross(w.cross(c));
            let inertia = self.inertia_world(states, b);
            let f = body.mass_kg * (a_com - gravity_world);
            let n_com = inertia * a.alpha_world + w.cross(inertia * w);
            force[b] = f;
            moment[b] = n_com + c.cross(f);
            if let Some(ext) = external.get(b) {
                force[b] -= ext.force_world;
                moment[b] -= ext.moment_origin_world;
            }
        }
        self.backward_pass(states, force, moment)
    }

    /// Accumulates per-body loads (force, moment about the body origin) from the leaves to the
    /// root and projects the load each joint transmits on its axis.
    fn backward_pass(
        &self,
        states: &[BodyState],
        mut force: Vec<DVec3>,
        mut moment: Vec<DVec3>,
    ) -> Vec<f64> {
        let n = self.dof();
        let mut tau = vec![0.0; n];
        for b in (0..n).rev() {
            let s = &states[b];
            tau[b] = match self.bodies[b].joint.kind {
                JointKind::Revolute => s.axis_world.dot(moment[b]),
                JointKind::Prismatic => s.axis_world.dot(force[b]),
            };
            if let Some(p) = self.bodies[b].joint.parent {
                let r = s.origin_world - states[p].origin_world;
                let (fb, mb) = (force[b], moment[b]);
                force[p] += fb;
                moment[p] += mb + r.cross(fb);
            }
        }
        tau
    }

    /// Generalized forces of external wrenches: `Q_k = s_k . (N + (o_b - o_k) x F)` for hinges,
    /// `s_k . F` for sliders, summed over the bodies below joint `k` (the transpose of the body
    /// Jacobian applied to each wrench).
    pub fn generalized_forces(&self, states: &[BodyState], external: &[Wrench]) -> Vec<f64> {
        let n = self.dof();
        let mut force = vec![DVec3::ZERO; n];
        let mut moment = vec![DVec3::ZERO; n];
        for (b, w) in external.iter().enumerate().take(n) {
            force[b] = w.force_world;
            moment[b] = w.moment_origin_world;
        }
        self.backward_pass(states, force, moment)
    }

    /// Kinetic energy `sum 1/2 m v_c^2 + 1/2 w . I w`, computed from body velocities (not from the
    /// mass matrix, so that tests can check one against the other).
    pub fn kinetic_energy(&self, states: &[BodyState]) -> f64 {
        self.bodies
            .iter()
            .enumerate()
            .map(|(b, body)| {
                let s = &states[b];
                let v = s.point_velocity_world(body.com_body);
                let w = s.omega_world;
                0.5 * body.mass_kg * v.length_squared()
                    + 0.5 * w.dot(self.inertia_world(states, b) * w)
            })
            .sum()
    }

    /// Gravitational potential energy `- sum m g . r_c`.
    pub fn potential_energy(&self, states: &[BodyState], gravity_world: DVec3) -> f64 {
        self.bodies
            .iter()
            .enumerate()
            .map(|(b, body)| {
                -body.mass_kg * gravity_world.dot(states[b].point_world(body.com_body))
            })
            .sum()
    }

    /// Total linear momentum and angular momentum about the world origin.
    pub fn momentum(&self, states: &[BodyState]) -> (DVec3, DVec3) {
        let mut p = DVec3::ZERO;
        let mut h = DVec3::ZERO;
        for (b, body) in self.bodies.iter().enumerate() {
            let s = &states[b];
            let r = s.point_world(body.com_body);
            let v = s.point_velocity_world(body.com_body);
            p += body.mass_kg * v;
            h += r.cross(body.mass_kg * v) + self.inertia_world(states, b) * s.omega_world;
        }
        (p, h)
    }

    /// Total mass and world centre of mass.
    pub fn centre_of_mass(&self, states: &[BodyState]) -> (f64, DVec3) {
        let mut m = 0.0;
        let mut r = DVec3::ZERO;
        for (b, body) in self.bodies.iter().enumerate() {
            m += body.mass_kg;
            r += body.mass_kg * states[b].point_world(body.com_body);
        }
        (m, if m > 0.0 { r / m } else { DVec3::ZERO })
    }
}
