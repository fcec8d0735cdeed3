//! A wing revolving at zero wind (hover), the lattice with the leading-edge vortex against the
//! revolving-wing force coefficients Dickinson, Lehmann & Sane measured (1999, Science 284:1954:
//! the fits of their translational coefficients, as `aero::quasi_steady` has them).

use flapsim::aero::vortex::{Lattice, StepMotion, VortexSettings, VortexSolver, WingFrame};
use flapsim::geometry::Planform;
use glam::{DMat3, DVec3};

/// One revolving-wing run: a flat rectangle of span `r_tip` (root on the axis) and chord
/// `chord` at angle of attack `alpha` (rad), started at `omega` rad/s and turned through
/// `sweep` rad in `steps` steps; returns per step the sweep angle and `(C_L, C_D)` on
/// `0.5 rho omega^2 int c r^2 dr`.
fn revolve(
    planform: &Planform,
    alpha: f64,
    ns: usize,
    nc: usize,
    steps: usize,
    core: f64,
    lev: Option<f64>,
) -> Vec<(f64, f64, f64)> {
    let (omega, rho) = (1.0, 1.0);
    let sweep = std::f64::consts::PI;
    let settings = VortexSettings {
        free_wake: true,
        wake_core_radius: core,
        core: flapsim::induced::CoreModel::LambOseen,
        interaction: false,
        trailing_legs: true,
        max_wake_rows: None,
        particle_after_rows: None,
        density: rho,
    };
    let mut solver = VortexSolver::new(
        vec![Lattice::new(planform, ns, nc, 1.0)],
        settings,
        flapsim::induced::Engine::fast_cpu(),
    );
    solver.set_leading_edge_vortex(lev);
    let dt = sweep / omega / steps as f64;
    // int c r^2 dr over the outline (Green's theorem: the area moment of y^2)
    let o = &planform.outline;
    let second_moment: f64 = (0..o.len())
        .map(|i| {
            let ([x0, y0], [x1, y1]) = (o[i], o[(i + 1) % o.len()]);
            (x0 * y1 - x1 * y0) * (y0 * y0 + y0 * y1 + y1 * y1) / 12.0
        })
        .sum::<f64>()
        .abs();
    let q = 0.5 * rho * omega * omega * second_moment;
    let mut out = Vec::new();
    for k in 1..=steps {
        let psi = omega * k as f64 * dt;
        // the wing turns about -z so its span (+y) moves along +x, its leading edge (+x) ahead
        // and raised by alpha
        let frame = WingFrame {
            rotation: DMat3::from_rotation_z(-psi) * DMat3::from_rotation_y(-alpha),
            origin: DVec3::ZERO,
            omega: DVec3::new(0.0, 0.0, -omega),
            velocity: DVec3::ZERO,
        };
        let frames = [frame];
        let motion = StepMotion::rigid(&frames, DVec3::ZERO, dt);
        let loads = solver.solve(&motion).unwrap();
        let f = loads.wing_force[0];
        let ahead = DMat3::from_rotation_z(-psi) * DVec3::X;
        out.push((psi, f.z / q, -f.dot(ahead) / q));
        solver.shed(&motion).unwrap();
    }
    out
}

/// Dickinson, Lehmann & Sane 1999, `alpha` in degrees.
fn dickinson(alpha_deg: f64) -> (f64, f64) {
    let d = |x: f64| x.to_radians();
    (
        0.225 + 1.58 * d(2.13 * alpha_deg - 7.20).sin(),
        1.92 - 1.55 * d(2.04 * alpha_deg - 9.82).cos(),
    )
}

/// The rectangle of aspect ratio 4 (span 1, chord 0.25, root on the axis).
fn rectangle() -> Planform {
    Planform {
        outline: vec![[0.0, 0.0], [0.0, 1.0], [-0.25, 1.0], [-0.25, 0.0]],
    }
}

/// The synthetic Dove's film outline (`tools/dove_markers.py`: a straight leading edge, the
/// chord `0.1 sqrt(1 - (y / 0.33)^2)` at the five ribs, zero at the root and the tip), scaled
/// to a unit span.
fn dove_outline() -> Planform {
    Planform {
        outline: [0.0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30]
            .iter()
            .map(|y| [0.0, y / 0.3])
            .chain(
                [0.25, 0.20, 0.15, 0.10, 0.05]
                    .iter()
                    .map(|y: &f64| [-(1.0 - (y / 0.33).powi(2)).sqrt() / 3.0, y / 0.3]),
            )
            .collect(),
    }
}

/// Mean `(C_L, C_D)` over the sweep's middle (45 to 135 deg, about 1.8 to 5.4 chords of travel
/// at the radius of gyration on the rectangle): a mid-stroke mean, past the start's transient.
fn mid_stroke(run: &[(f64, f64, f64)]) -> (f64, f64) {
    let mid: Vec<&(f64, f64, f64)> = run
        .iter()
        .filter(|(p, _, _)| (p.to_degrees() - 90.0).abs() <= 45.0)
        .collect();
    let n = mid.len() as f64;
    (
        mid.iter().map(|r| r.1).sum::<f64>() / n,
        mid.iter().map(|r| r.2).sum::<f64>() / n,
    )
}

/// The lattice with Polhamus's analogy against the measured revolving-wing force, on the
/// rectangle of aspect ratio 4: the force's magnitude `sqrt(C_L^2 + C_D^2)` above Dickinson et
/// al.'s by less than 30 % at 30 to 90 deg (measured: +17 % at 30 deg, +25 % at 45, +27 % at 60,
/// +8 % at 90; docs/DOVE.md, where the Dove's own outline overshoots by 33 to 72 %). The
/// attached lattice alone, without the analogy, turns the force at 90 deg along the chord
/// instead of against the motion: its drag is about a third of the measured.
#[test]
fn a_revolving_wing_at_zero_wind_gets_the_measured_force_with_the_leading_edge_vortex() {
    for alpha_deg in [30.0, 45.0, 60.0, 90.0] {
        let run = revolve(
            &rectangle(),
            f64::to_radians(alpha_deg),
            16,
            4,
            90,
            0.0125,
            Some(1.0),
        );
        let (cl, cd) = mid_stroke(&run);
        let (dl, dd) = dickinson(alpha_deg);
        let ratio = cl.hypot(cd) / dl.hypot(dd);
        eprintln!(
            "alpha {alpha_deg}: C_L {cl:.3} ({dl:.3}), C_D {cd:.3} ({dd:.3}), force ratio {ratio:.3}"
        );
        assert!(ratio > 1.0 && ratio < 1.3, "alpha {alpha_deg}: {ratio}");
    }
    let run = revolve(&rectangle(), f64::to_radians(90.0), 16, 4, 90, 0.0125, None);
    let (_, cd) = mid_stroke(&run);
    assert!(cd < 0.5 * dickinson(90.0).1, "attached: C_D {cd}");
}

/// A study, not a check: both planforms, with and without the analogy, every 15 deg.
/// `cargo test --release --test revolving_wing -- --ignored --nocapture`.
#[test]
#[ignore = "a study: prints the revolving wing's coefficients"]
fn revolving_wing_study() {
    for (name, planform) in [("rectangle", rectangle()), ("Dove outline", dove_outline())] {
        for lev in [Some(1.0), None] {
            for alpha_deg in [15.0, 30.0, 45.0, 60.0, 75.0, 90.0] {
                let run = revolve(
                    &planform,
                    f64::to_radians(alpha_deg),
                    16,
                    4,
                    90,
                    0.0125,
                    lev,
                );
                let (cl, cd) = mid_stroke(&run);
                let (dl, dd) = dickinson(alpha_deg);
                println!(
                    "{name}, leading-edge vortex {lev:?}, alpha {alpha_deg}: C_L {cl:.3} (Dickinson {dl:.3}), C_D {cd:.3} ({dd:.3}), force ratio {:.3}",
                    cl.hypot(cd) / dl.hypot(dd)
                );
            }
        }
    }
}
