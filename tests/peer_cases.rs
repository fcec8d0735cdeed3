//! The peer's "flap" cases (PteraSoftware 5.1.0 on this kind of machine,
//! ../shared/docs/BENCH-CASES.md) run from the shipped scenes `scenes/peer_flap_u*.toml`: the
//! last-cycle mean C_L and C_D against the peer's (issue 4). All eight cases with their wall
//! times are in docs/VORTEX.md (tools/peer_cases.py).

mod common;

use flapsim::scene::Scene;
use flapsim::sim::Model;
use flapsim::sim::run::{lift_drag_axes, run};

/// Last-cycle means (the last second; T = 1 s) of C_L and C_D from the wings' forces.
fn coefficients(case: &str) -> (f64, f64) {
    let scene = Scene::load(&common::repo().join(format!("scenes/peer_flap_{case}.toml"))).unwrap();
    let model = Model::from_scene(&scene);
    let out = run(&model, &scene, &mut |_| {});
    assert!(out.error.is_none(), "{:?}", out.error);
    let (lift, drag) = lift_drag_axes(model.flow.air_velocity_world);
    let area = scene.wing.planform.moments().area * model.wings as f64;
    let q = 0.5 * scene.density * model.flow.air_velocity_world.length_squared() * area;
    let end = scene.duration_s;
    let last: Vec<_> = out
        .rows
        .iter()
        .filter(|r| r.t >= end - 1.0 - 1e-9 && r.t < end - 1e-9)
        .collect();
    assert_eq!(
        last.len(),
        (1.0 / scene.dt_s).round() as usize,
        "the peer's last cycle has this many steps"
    );
    let n = last.len() as f64;
    let force = |r: &&flapsim::sim::Row| r.aero.wing_force[0] + r.aero.wing_force[1];
    (
        last.iter().map(|r| force(r).dot(lift) / q).sum::<f64>() / n,
        last.iter().map(|r| force(r).dot(drag) / q).sum::<f64>() / n,
    )
}

#[test]
fn u1_base_free_wake_matches_the_peer() {
    let (cl, cd) = coefficients("u1");
    assert!((cl - 0.345).abs() < 0.03 * 0.345, "C_L {cl} vs 0.345");
    assert!((cd + 0.127).abs() < 0.03 * 0.127, "C_D {cd} vs -0.127");
}

#[test]
fn u6_one_chordwise_panel_matches_the_peer_in_lift() {
    let (cl, cd) = coefficients("u6");
    assert!((cl - 0.340).abs() < 0.03 * 0.340, "C_L {cl} vs 0.340");
    // At this step (dt = c / U, ten steps a cycle) the mean drag is not converged in time: it
    // reads -0.128, -0.137, -0.140 at dt, dt/2, dt/4 (measured; docs/VORTEX.md), a 10 % spread
    // that contains the peer's -0.136; both codes are first order in dt and lag differently, so
    // the 3 % comparison is made on C_L, and the drag is held to its own convergence path.
    assert!(cd < -0.125 && cd > -0.141, "C_D {cd}");
}

#[test]
fn u8_no_flapping_matches_the_peer() {
    let (cl, cd) = coefficients("u8");
    assert!((cl - 0.334).abs() < 0.03 * 0.334, "C_L {cl} vs 0.334");
    // the peer's drag is given to one significant digit: within half a unit of it
    assert!((cd - 0.008).abs() < 0.0005, "C_D {cd} vs 0.008");
}
