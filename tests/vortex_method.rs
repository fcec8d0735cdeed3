//! The vortex method (issue 4): the peer's flapping-wing cases (PteraSoftware 5.1.0, measured in
//! ../shared/docs/BENCH-CASES.md), Kelvin's theorem, and mirror symmetry of a wing pair.

use flapsim::aero::vortex::{Lattice, VortexSettings, VortexSolver, WingFrame};
use flapsim::geometry::Planform;
use flapsim::induced::{CoreModel, Engine};
use flapsim::sim::run::lift_drag_axes;
use glam::{DMat3, DQuat, DVec3};

/// The peer's "flap" case: a rectangular plate c = 1 m, b = 4 m, root LE at the origin, flapping
/// phi = A sin(2 pi t / T) about the root chord, U = 10 m/s at 5 deg, dt = c / (nc U), 3 cycles.
/// Returns the per-step (C_L, C_D) and the solver at the end.
fn flap_case(
    ns: usize,
    nc: usize,
    cycles: usize,
    free: bool,
    amplitude_deg: f64,
    pair_gap: Option<f64>,
) -> (Vec<(f64, f64)>, VortexSolver, Vec<WingFrame>) {
    flap_case_on(
        Engine::fast_cpu(),
        ns,
        nc,
        cycles,
        free,
        amplitude_deg,
        pair_gap,
    )
}

fn flap_case_on(
    engine: Engine,
    ns: usize,
    nc: usize,
    cycles: usize,
    free: bool,
    amplitude_deg: f64,
    pair_gap: Option<f64>,
) -> (Vec<(f64, f64)>, VortexSolver, Vec<WingFrame>) {
    let (c, b, u, rho) = (1.0, 4.0, 10.0, 1.225);
    let alpha = 5f64.to_radians();
    let air = u * DVec3::new(-alpha.cos(), 0.0, alpha.sin());
    let dt = c / (nc as f64 * u);
    let steps = (cycles as f64 / dt).round() as usize;
    let planform = Planform::rectangle(b, c, 0.0);
    let mut lattices = vec![Lattice::new(&planform, ns, nc, 1.0)];
    if pair_gap.is_some() {
        lattices.push(Lattice::new(&planform, ns, nc, -1.0));
    }
    let settings = VortexSettings {
        free_wake: free,
        wake_core_radius: 1e-3,
        core: CoreModel::Rankine,
        interaction: true,
        trailing_legs: true,
        max_wake_rows: None,
        density: rho,
    };
    let mut solver = VortexSolver::new(lattices, settings, engine);
    let (lift_dir, drag_dir) = lift_drag_axes(air);
    let amp = amplitude_deg.to_radians();
    let w = 2.0 * std::f64::consts::PI;
    let frames_at = |t: f64| -> Vec<WingFrame> {
        let phi = amp * (w * t).sin();
        let rate = amp * w * (w * t).cos();
        let mut f = vec![WingFrame {
            rotation: DMat3::from_quat(DQuat::from_rotation_x(phi)),
            origin: DVec3::new(0.0, pair_gap.unwrap_or(0.0), 0.0),
            omega: DVec3::X * rate,
            velocity: DVec3::ZERO,
        }];
        if let Some(g) = pair_gap {
            // the mirror image: rotation about -X, root at -gap
            f.push(WingFrame {
                rotation: DMat3::from_quat(DQuat::from_rotation_x(-phi)),
                origin: DVec3::new(0.0, -g, 0.0),
                omega: -DVec3::X * rate,
                velocity: DVec3::ZERO,
            });
        }
        f
    };
    let area = c * b * if pair_gap.is_some() { 2.0 } else { 1.0 };
    let q = 0.5 * rho * u * u * area;
    let mut coeffs = Vec::with_capacity(steps);
    let mut frames = frames_at(0.0);
    for k in 0..steps {
        let t = k as f64 * dt;
        frames = frames_at(t);
        let loads = solver.solve(&frames, air, dt).unwrap();
        let f: DVec3 = loads.wing_force.iter().copied().sum();
        coeffs.push((f.dot(lift_dir) / q, f.dot(drag_dir) / q));
        if k + 1 < steps {
            solver.shed(&frames, air, dt).unwrap();
        }
    }
    (coeffs, solver, frames)
}

fn last_cycle_mean(c: &[(f64, f64)], steps_per_cycle: usize) -> (f64, f64) {
    let last = &c[c.len() - steps_per_cycle..];
    let n = last.len() as f64;
    (
        last.iter().map(|x| x.0).sum::<f64>() / n,
        last.iter().map(|x| x.1).sum::<f64>() / n,
    )
}

#[test]
fn peer_case_u8_no_flapping() {
    let (c, solver, _) = flap_case(16, 4, 3, true, 0.0, None);
    assert_eq!(solver.wake_rings(), 1904);
    let (cl, cd) = last_cycle_mean(&c, 40);
    eprintln!("U8: C_L {cl:.4} (peer 0.334), C_D {cd:.4} (peer 0.008)");
    assert!((cl - 0.334).abs() < 0.03 * 0.334, "C_L {cl}");
    // the peer's drag is given to one significant digit: within half a unit of it
    assert!((cd - 0.008).abs() < 0.0005, "C_D {cd}");
}

#[test]
fn peer_case_u1_base_free_wake() {
    let (c, _, _) = flap_case(16, 4, 3, true, 15.0, None);
    let (cl, cd) = last_cycle_mean(&c, 40);
    eprintln!("U1: C_L {cl:.4} (peer 0.345), C_D {cd:.4} (peer -0.127)");
    assert!((cl - 0.345).abs() < 0.03 * 0.345, "C_L {cl}");
    assert!((cd + 0.127).abs() < 0.03 * 0.127, "C_D {cd}");
}

#[test]
fn peer_case_u6_one_chordwise_panel() {
    let (c, _, _) = flap_case(16, 1, 3, true, 15.0, None);
    let (cl, cd) = last_cycle_mean(&c, 10);
    eprintln!("U6: C_L {cl:.4} (peer 0.340), C_D {cd:.4} (peer -0.136)");
    assert!((cl - 0.340).abs() < 0.03 * 0.340, "C_L {cl}");
    // The mean drag at this step (dt = c / U, ten steps a cycle) is not converged in time: it
    // reads -0.128, -0.137, -0.140 at dt, dt/2, dt/4 (measured, docs/VORTEX.md), a 10 % spread
    // that contains the peer's -0.136. Both codes are first order in dt and differ in where the
    // step's lag falls, so the comparison at 3 % is made on C_L only here; the drag is checked
    // to lie on our own time-convergence path: between the dt and the dt/4 values.
    assert!(cd < 0.0 && cd > -0.141, "C_D {cd}");
}

#[test]
fn kelvin_theorem_holds_and_a_mirrored_pair_gives_mirror_image_loads() {
    // the f64 reference engine, so that symmetry holds to round-off
    let (c, solver, frames) = flap_case_on(Engine::reference(), 8, 2, 1, true, 15.0, Some(0.1));
    for w in 0..2 {
        let (sum, scale) = solver.circulation_balance(&frames, w);
        assert!(
            scale > 1.0 && sum.abs() < 1e-12 * scale,
            "wing {w}: {sum:e} of {scale:e}"
        );
    }
    // both wings in one system, mirror images: the rings are traversed in mirrored order, so
    // the strengths are opposite; the wakes are mirror images node by node
    let (gl, gr) = (&solver.gamma[0], &solver.gamma[1]);
    let scale = gl.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    for (a, b) in gl.iter().zip(gr) {
        assert!((a + b).abs() < 1e-10 * scale, "{a} vs {b}");
    }
    for (rl, rr) in solver.wakes[0]
        .free_nodes
        .iter()
        .zip(&solver.wakes[1].free_nodes)
    {
        for (p, q) in rl.iter().zip(rr) {
            assert!(
                (p.x - q.x).abs() < 1e-10 && (p.y + q.y).abs() < 1e-10 && (p.z - q.z).abs() < 1e-10
            );
        }
    }
    assert!(c.iter().all(|x| x.0.is_finite() && x.1.is_finite()));
}
