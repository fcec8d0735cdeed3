//! The strip models against hand calculations (issue 2): the simple method for one strip and for
//! a whole tethered butterfly at rest in the wind, the quasi-steady fits pinned at known angles
//! (degrees, not radians, for Dickinson 1999), and the sign and size of the rotational force.

mod common;

use flapsim::aero::{
    AeroModel, Flow, QuasiSteady, SimpleMethod, StripKinematics, StripModel, TranslationalFit,
};
use flapsim::sim::{Model, run::run};
use glam::DVec3;

fn strip_at_rest() -> StripKinematics {
    StripKinematics {
        wing: 0,
        body: 0,
        point_world: DVec3::ZERO,
        velocity_world: DVec3::ZERO,
        omega_world: DVec3::ZERO,
        normal_world: DVec3::Z,
        chord_dir_world: DVec3::X,
        span_dir_world: DVec3::Y,
        chord: 0.1,
        width: 0.1,
        area: 0.01,
        pivot_fraction: 0.25,
    }
}

fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).length() <= tol * b.length().max(1e-30)
}

#[test]
fn simple_method_matches_a_hand_calculation_for_one_strip() {
    // air crossing the strip downwards at 0.5 m/s while streaming past at 1 m/s
    let flow = Flow {
        air_velocity_world: DVec3::new(-1.0, 0.0, -0.5),
        density: 1.225,
    };
    let model = SimpleMethod { c_n: 2.0, k: 0.1 };
    let mut strip = strip_at_rest();
    // the strip itself moves up at 0.25 m/s: normal relative air speed 0.75 m/s downwards
    strip.velocity_world = DVec3::new(0.0, 0.0, 0.25);
    let f = model.strip_force(&strip, &flow);
    // df_z = 1/2 rho v_z^2 C_n dS = 0.5 * 1.225 * 0.75^2 * 2.0 * 0.01 = 6.890625e-3 N, downwards
    let fz = -6.890625e-3;
    assert!(close(f, DVec3::new(0.1 * fz, 0.0, fz), 1e-12), "{f:?}");
}

#[test]
fn simple_method_on_the_tethered_butterfly_at_rest_matches_the_hand_calculation() {
    // Wings spread flat (beta = eta = theta = 0), thorax at 31 deg in 1 m/s: every strip sees the
    // normal flow U sin 31 deg, so the two wings give rho C_n U^2 sin^2(31) S_W along the wing
    // normal; a tared balance reads lift = that x cos 31 and drag = that x sin 31.
    let text = common::edited(&[
        ("kinematics.beta", Some("{ constant_deg = 0.0 }")),
        ("kinematics.eta", Some("{ constant_deg = 0.0 }")),
        ("kinematics.theta", Some("{ constant_deg = 0.0 }")),
        ("run.cycles", Some("0.1")),
    ]);
    let scene = common::scene(&text);
    let model = Model::from_scene(&scene);
    let out = run(&model, &scene, &mut |_| {});
    assert!(out.error.is_none());
    let a = 31f64.to_radians();
    let normal = 1.225 * 2.0 * a.sin().powi(2) * 0.118e-2;
    for r in &out.rows {
        assert!(
            (r.lift - normal * a.cos()).abs() < 1e-12 * normal,
            "lift {} vs {}",
            r.lift,
            normal * a.cos()
        );
        assert!(
            (r.drag - normal * a.sin()).abs() < 1e-12 * normal,
            "drag {} vs {}",
            r.drag,
            normal * a.sin()
        );
    }
}

#[test]
fn dickinson_1999_fit_is_in_degrees_at_pinned_angles() {
    // reference values: the published formulas evaluated with the angle in degrees
    let cases = [
        (0.0, 0.026973490968399266, 0.39270994260370373),
        (20.0, 1.1402642523014324, 0.5911121024453028),
        (45.0, 1.804561439744441, 1.7037459200785054),
        (90.0, 0.10103462875000518, 3.460875467004449),
    ];
    for (deg, cl, cd) in cases {
        let (l, d) = TranslationalFit::Dickinson1999.coefficients(f64::to_radians(deg));
        assert!(
            (l - cl).abs() < 1e-12 && (d - cd).abs() < 1e-12,
            "{deg} deg: {l} {d}"
        );
    }
    // lift peaks where 2.13 a - 7.20 = 90 deg, i.e. a = 45.63 deg, at 0.225 + 1.58
    let peak = (90.0_f64 + 7.2) / 2.13;
    let (l, _) = TranslationalFit::Dickinson1999.coefficients(peak.to_radians());
    assert!((l - 1.805).abs() < 1e-12);
}

#[test]
fn wang_2004_fit_at_pinned_angles() {
    for (deg, cl, cd) in [(0.0, 0.0, 0.4), (45.0, 1.2, 1.4), (90.0, 0.0, 2.4)] {
        let (l, d) = TranslationalFit::Wang2004.coefficients(f64::to_radians(deg));
        assert!(
            (l - cl).abs() < 1e-12 && (d - cd).abs() < 1e-12,
            "{deg} deg: {l} {d}"
        );
    }
}

#[test]
fn quasi_steady_lift_and_drag_directions_at_30_degrees() {
    let u = 2.0;
    let a = 30f64.to_radians();
    // air meets the wing from ahead and below at 30 deg
    let flow = Flow {
        air_velocity_world: DVec3::new(-a.cos(), 0.0, a.sin()) * u,
        density: 1.2,
    };
    let model = QuasiSteady {
        fit: TranslationalFit::Wang2004,
        rotational: false,
        c_rot: None,
    };
    let f = model.strip_force(&strip_at_rest(), &flow);
    let q = 0.5 * 1.2 * u * u * 0.01;
    let along = DVec3::new(-a.cos(), 0.0, a.sin());
    let up = DVec3::new(a.sin(), 0.0, a.cos());
    let expected = q * (1.2 * (2.0 * a).sin() * up + (1.4 - (2.0 * a).cos()) * along);
    assert!(close(f, expected, 1e-12), "{f:?} vs {expected:?}");
}

#[test]
fn rotational_force_opposes_leading_edge_down_pitching() {
    // zero angle of attack, so only drag and the rotational force remain
    let flow = Flow {
        air_velocity_world: DVec3::new(-3.0, 0.0, 0.0),
        density: 1.2,
    };
    let model = QuasiSteady {
        fit: TranslationalFit::Wang2004,
        rotational: true,
        c_rot: None,
    };
    let mut s = strip_at_rest();
    // rotation about +Y (the span) turns the chord line X towards -Z: leading edge down
    s.omega_world = DVec3::new(0.0, 10.0, 0.0);
    let f = model.strip_force(&s, &flow);
    // C_rot = pi (3/4 - 1/4); F = C_rot rho U w c^2 dy, downwards
    let expected_z = -std::f64::consts::FRAC_PI_2 * 1.2 * 3.0 * 10.0 * 0.1 * 0.1 * 0.1;
    assert!(
        (f.z - expected_z).abs() < 1e-12 * expected_z.abs(),
        "{} vs {expected_z}",
        f.z
    );
    s.omega_world = -s.omega_world;
    assert!((model.strip_force(&s, &flow).z + expected_z).abs() < 1e-12 * expected_z.abs());
    // and the model's name round-trips for the manifest
    assert_eq!(
        AeroModel::Strips(StripModel::QuasiSteady(model)).name(),
        "wang2004"
    );
}
