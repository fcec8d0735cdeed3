//! Physics invariants of the multibody (issue 2): energy and momentum conservation without air,
//! a symmetric positive definite mass matrix, Newton-Euler against a finite-difference Lagrangian,
//! and inverse dynamics fed back through forward dynamics.

mod common;

use flapsim::dynamics::integrate::dopri5_advance;
use flapsim::dynamics::solve;
use flapsim::sim::Model;
use flapsim::sim::free::FreeFlight;
use nalgebra::DVector;

/// The butterfly in vacuum (no aerodynamics, no added mass), gravity as given.
fn vacuum_model(gravity: &str) -> Model {
    let text = common::edited(&[
        ("aero.model", Some("\"none\"")),
        ("aero.effects.added_mass", Some("false")),
        ("flow.gravity_m_s2", Some(gravity)),
        ("run.mode", Some("\"free\"")),
    ]);
    Model::from_scene(&common::scene(&text))
}

/// A generic state: every coordinate displaced and moving.
fn initial_state() -> Vec<f64> {
    // q: x, z, theta_t, theta_a, beta, eta, theta; then rates
    vec![
        0.01, -0.02, 0.5, 0.2, 0.6, 0.15, -0.3, 0.3, -0.1, 2.0, -3.0, 20.0, 4.0, -10.0,
    ]
}

/// All seven coordinates free, no torques: the system coasts.
fn coast(model: &Model, duration: f64) -> Vec<(Vec<f64>, Vec<f64>)> {
    let ff = FreeFlight {
        model,
        free: (0..7).collect(),
        control: None,
        springs: Vec::new(),
    };
    let aero = model.strip_backend().expect("a strip model");
    let mut y = initial_state();
    let mut h = 1e-4;
    let mut out = vec![(y[..7].to_vec(), y[7..].to_vec())];
    let mut f = |t: f64, y: &[f64]| ff.derivative(t, y, &aero);
    for i in 0..10 {
        let (t0, t1) = (duration * i as f64 / 10.0, duration * (i + 1) as f64 / 10.0);
        dopri5_advance(&mut f, t0, t1, &mut y, &mut h, 1e-12, 1e-14).unwrap();
        out.push((y[..7].to_vec(), y[7..].to_vec()));
    }
    out
}

#[test]
fn energy_and_horizontal_momentum_are_conserved_in_vacuum_with_gravity() {
    let model = vacuum_model("[0.0, 0.0, -9.80665]");
    let mb = &model.multibody;
    let path = coast(&model, 1.0);
    let energy: Vec<f64> = path
        .iter()
        .map(|(q, qd)| mb.energy(&mb.body_states(q, qd)))
        .collect();
    let px: Vec<f64> = path
        .iter()
        .map(|(q, qd)| mb.tree.momentum(&mb.body_states(q, qd)).0.x)
        .collect();
    // scale: the kinetic energy at the start (gravity makes V's zero arbitrary)
    let (q0, qd0) = &path[0];
    let t0 = mb.tree.kinetic_energy(&mb.body_states(q0, qd0));
    for e in &energy {
        assert!(
            ((e - energy[0]) / t0).abs() < 1e-8,
            "energy drift {} relative",
            (e - energy[0]) / t0
        );
    }
    let p_scale = mb
        .tree
        .momentum(&mb.body_states(q0, qd0))
        .0
        .length()
        .max(1e-12);
    for p in &px {
        assert!(
            ((p - px[0]) / p_scale).abs() < 1e-8,
            "p_x drift {}",
            (p - px[0]) / p_scale
        );
    }
    // the test is not vacuous: the motion is large
    let (q_end, _) = path.last().unwrap();
    assert!(
        (q_end[1] - q0[1]).abs() > 1.0,
        "the body falls under gravity"
    );
}

#[test]
fn all_momentum_is_conserved_without_gravity() {
    let model = vacuum_model("[0.0, 0.0, 0.0]");
    let mb = &model.multibody;
    let path = coast(&model, 1.0);
    let (q0, qd0) = &path[0];
    let (p0, h0) = mb.tree.momentum(&mb.body_states(q0, qd0));
    let e0 = mb.energy(&mb.body_states(q0, qd0));
    for (q, qd) in &path {
        let s = mb.body_states(q, qd);
        let (p, h) = mb.tree.momentum(&s);
        assert!(
            (p - p0).length() / p0.length() < 1e-8,
            "linear momentum {p:?} vs {p0:?}"
        );
        assert!(
            (h - h0).length() / h0.length() < 1e-8,
            "angular momentum {h:?} vs {h0:?}"
        );
        assert!(((mb.energy(&s) - e0) / e0).abs() < 1e-8);
        // mirror symmetry: no lateral momentum, no roll or yaw
        assert!(
            p.y.abs() < 1e-12 * p0.length()
                && h.x.abs() < 1e-12 * h0.length()
                && h.z.abs() < 1e-12 * h0.length()
        );
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_along_a_flapping_cycle() {
    let model = Model::from_scene(&common::scene(&common::butterfly_text()));
    let mb = &model.multibody;
    for i in 0..40 {
        let t = i as f64 / 40.0 / 6.0;
        let (q, qd, _) = model.prescribed(t);
        let m = mb.mass_matrix(&mb.body_states(&q, &qd));
        let scale = m.amax();
        assert!(
            (&m - m.transpose()).amax() < 1e-14 * scale,
            "asymmetric at t = {t}"
        );
        let eig = m.clone().symmetric_eigen();
        let min = eig.eigenvalues.min();
        assert!(min > 0.0, "eigenvalue {min} at t = {t}");
        assert!(m.cholesky().is_some());
    }
}

#[test]
fn newton_euler_agrees_with_a_finite_difference_lagrangian() {
    // Lagrange: d/dt(dT/dqd) - dT/dq + dV/dq = tau, with T and V from body velocities and heights
    // (not from the mass matrix), derivatives by central differences.
    let model = vacuum_model("[0.0, 0.0, -9.80665]");
    let mb = &model.multibody;
    let q = [0.01, -0.02, 0.5, 0.2, 0.6, 0.15, -0.3];
    let qd = [0.3, -0.1, 2.0, -3.0, 20.0, 4.0, -10.0];
    let qdd = [1.0, -2.0, 30.0, 50.0, -400.0, 90.0, 200.0];
    let kinetic = |q: &[f64], qd: &[f64]| mb.tree.kinetic_energy(&mb.body_states(q, qd));
    let potential = |q: &[f64]| {
        mb.tree
            .potential_energy(&mb.body_states(q, &[0.0; 7]), mb.gravity_world)
    };
    let shift = |v: &[f64], i: usize, d: f64| {
        let mut w = v.to_vec();
        w[i] += d;
        w
    };
    let h = 1e-6;
    // generalized momentum p_i = dT/dqd_i along q(t) = q + qd t + qdd t^2/2
    let momentum = |t: f64, i: usize| {
        let qt: Vec<f64> = (0..7)
            .map(|k| q[k] + qd[k] * t + 0.5 * qdd[k] * t * t)
            .collect();
        let qdt: Vec<f64> = (0..7).map(|k| qd[k] + qdd[k] * t).collect();
        let dq = 1e-4 * (1.0 + qdt[i].abs());
        (kinetic(&qt, &shift(&qdt, i, dq)) - kinetic(&qt, &shift(&qdt, i, -dq))) / (2.0 * dq)
    };
    let tau = mb.inverse_dynamics(&mb.body_states(&q, &qd), &qd, &qdd, &[]);
    for i in 0..7 {
        let dp_dt = (momentum(h, i) - momentum(-h, i)) / (2.0 * h);
        let dq = 1e-6;
        let dt_dq =
            (kinetic(&shift(&q, i, dq), &qd) - kinetic(&shift(&q, i, -dq), &qd)) / (2.0 * dq);
        let dv_dq = (potential(&shift(&q, i, dq)) - potential(&shift(&q, i, -dq))) / (2.0 * dq);
        let lagrange = dp_dt - dt_dq + dv_dq;
        let scale = tau.amax();
        assert!(
            (lagrange - tau[i]).abs() < 1e-6 * scale,
            "coordinate {i}: Lagrange {lagrange:e} vs Newton-Euler {:e}",
            tau[i]
        );
    }
}

#[test]
fn forward_dynamics_driven_by_inverse_dynamics_torques_recovers_the_trajectory() {
    // The butterfly in air (simple method + added mass), every coordinate following a prescribed
    // motion; the generalized forces inverse dynamics gives are fed to forward dynamics with all
    // seven coordinates free, which must retrace the motion.
    let text = common::edited(&[
        (
            "kinematics.x",
            Some("{ fourier_m = { mean = 0.0, cos = [0.002], sin = [0.001] } }"),
        ),
        (
            "kinematics.z",
            Some("{ fourier_m = { mean = 0.0, sin = [0.003] } }"),
        ),
        (
            "kinematics.theta_t",
            Some("{ fourier_deg = { mean = 31.0, cos = [5.0] } }"),
        ),
        (
            "kinematics.theta_a",
            Some("{ fourier_deg = { mean = 0.0, sin = [10.0] } }"),
        ),
    ]);
    let model = Model::from_scene(&common::scene(&text));
    let mb = &model.multibody;
    let aero = model.strip_backend().expect("a strip model");
    let torque = |t: f64| -> DVector<f64> {
        let (q, qd, qdd) = model.prescribed(t);
        let s = mb.body_states(&q, &qd);
        let eval = model.evaluate_aero(&s, &qd, &aero);
        solve::inverse_dynamics(mb, &s, &qd, &qdd, &eval.loads)
    };
    let mut rhs = |t: f64, y: &[f64]| -> Result<Vec<f64>, String> {
        let (q, qd) = (&y[..7], &y[7..]);
        let s = mb.body_states(q, qd);
        let eval = model.evaluate_aero(&s, qd, &aero);
        let tau = torque(t);
        let all: Vec<usize> = (0..7).collect();
        let acc =
            solve::solve_accelerations(mb, &s, qd, &[0.0; 7], &all, tau.as_slice(), &eval.loads)
                .map_err(|e| e.to_string())?;
        Ok(qd.iter().copied().chain(acc.qdd.iter().copied()).collect())
    };
    let (q0, qd0, _) = model.prescribed(0.0);
    let mut y: Vec<f64> = q0.iter().chain(&qd0).copied().collect();
    let mut h = 1e-5;
    let period = 1.0 / 6.0;
    dopri5_advance(&mut rhs, 0.0, period, &mut y, &mut h, 1e-10, 1e-12).unwrap();
    let (q1, _, _) = model.prescribed(period);
    for i in 0..7 {
        assert!(
            (y[i] - q1[i]).abs() < 1e-6,
            "coordinate {i}: {} vs {}",
            y[i],
            q1[i]
        );
    }
    // the loads are not negligible: air and inertia both matter here
    assert!(torque(0.01)[4].abs() > 1e-6);
}

#[test]
fn tethered_balance_reading_obeys_newtons_laws_for_the_whole_animal() {
    // Momentum balance of the whole animal, independent of Newton-Euler: the tether's force T
    // satisfies dP/dt = T + F_air + m g, so a tared balance reads -T - m g = F_air - dP/dt; about
    // the fixed tether point O, dH_O/dt = M_T + M_air + r_c x m g, and the balance reads the
    // pitch (-Y) component of -M_T less the static weight moment at t = 0.
    use flapsim::dynamics::winged::mirror_point;
    use flapsim::sim::run::{lift_drag_axes, run};
    use glam::DVec3;
    let text = common::edited(&[
        ("run.cycles", Some("1")),
        (
            "kinematics.theta_a",
            Some("{ fourier_deg = { mean = 0.0, sin = [10.0] } }"),
        ),
    ]);
    let scene = common::scene(&text);
    let model = Model::from_scene(&scene);
    let mb = &model.multibody;
    let out = run(&model, &scene, &mut |_| {});
    let (lift_dir, drag_dir) = lift_drag_axes(model.flow.air_velocity_world);
    let momentum_at = |t: f64| {
        let (q, qd, _) = model.prescribed(t);
        mb.tree.momentum(&mb.body_states(&q, &qd))
    };
    let (q0, _, _) = model.prescribed(0.0);
    let (mass, com0) = mb.tree.centre_of_mass(&mb.body_states(&q0, &[0.0; 7]));
    let pitch = DVec3::NEG_Y;
    let weight_moment = |com: DVec3| com.cross(mass * mb.gravity_world).dot(pitch);
    let mut checked = 0;
    for r in out
        .rows
        .iter()
        .filter(|r| r.t > 0.01 && r.t < 0.15)
        .step_by(7)
    {
        let h = 1e-6;
        let (p1, h1) = momentum_at(r.t + h);
        let (p0, h0) = momentum_at(r.t - h);
        let (dp, dh) = ((p1 - p0) / (2.0 * h), (h1 - h0) / (2.0 * h));
        let states = mb.body_states(&r.q, &r.qd);
        let thorax = &states[model.bodies.thorax];
        let roots = [
            thorax.point_world(model.wing_root_left),
            thorax.point_world(mirror_point(model.wing_root_left)),
        ];
        let air_force = r.aero.total_force;
        let air_moment: DVec3 = (0..2)
            .map(|w| r.aero.wing_moment[w] + roots[w].cross(r.aero.wing_force[w]))
            .sum();
        let force = air_force - dp;
        let (_, com) = mb.tree.centre_of_mass(&states);
        let moment =
            (air_moment + com.cross(mass * mb.gravity_world) - dh).dot(pitch) - weight_moment(com0);
        let scale = air_force.length().max(dp.length());
        assert!(
            (r.lift - force.dot(lift_dir)).abs() < 1e-6 * scale,
            "lift {} vs {}",
            r.lift,
            force.dot(lift_dir)
        );
        assert!(
            (r.drag - force.dot(drag_dir)).abs() < 1e-6 * scale,
            "drag {} vs {}",
            r.drag,
            force.dot(drag_dir)
        );
        assert!(
            (r.moment - moment).abs() < 1e-6 * r.moment.abs().max(1e-7),
            "moment {} vs {moment}",
            r.moment
        );
        checked += 1;
    }
    assert!(checked > 5);
}
