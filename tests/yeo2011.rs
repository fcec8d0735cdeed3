//! The real measurement (issue 4): Yeo, Atkins & Shyy (2011), a rigid flapping wing with nine
//! pressure ports (data/yeo2011/). The scene `scenes/yeo2011.toml` runs the vortex method on it;
//! this test compares the last of three cycles with the measured port pressures and the lift
//! reconstructed from them, prints the figures (`-- --nocapture`), and holds them below what the
//! first working version achieved (docs/VORTEX.md).

mod common;

use flapsim::scene::Scene;
use flapsim::sim::{Model, run::run};

/// Inches of water to pascal.
const IN_AQ: f64 = 248.84;

/// (strip, point, x from the leading edge, y from the root, patch area) from data/yeo2011/README.md.
const PORTS: [(&str, &str, f64, f64, f64); 9] = [
    ("blue", "leading", 0.012, 0.036, 0.072 * 0.024),
    ("blue", "middle", 0.036, 0.036, 0.072 * 0.024),
    ("blue", "trailing", 0.060, 0.036, 0.072 * 0.024),
    ("orange", "leading", 0.01308, 0.107, 0.07 * 0.02112),
    ("orange", "middle", 0.0342, 0.107, 0.07 * 0.02112),
    ("orange", "trailing", 0.05532, 0.107, 0.07 * 0.02112),
    ("green", "leading", 0.01569, 0.1775, 0.071 * 0.015),
    ("green", "middle", 0.03069, 0.176, 0.06565 * 0.015),
    ("green", "trailing", 0.04569, 0.162825, 0.04165 * 0.015),
];

fn read_series(name: &str) -> Vec<(f64, f64)> {
    let path = common::repo().join("data/yeo2011").join(name);
    std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let mut it = l.split(',').map(|v| v.trim().parse::<f64>().unwrap());
            (it.next().unwrap().max(0.0), it.next().unwrap())
        })
        .collect()
}

/// Periodic linear interpolation of samples over t/T in [0, 1).
fn periodic(series: &[(f64, f64)], phase: f64) -> f64 {
    let p = phase.rem_euclid(1.0);
    let n = series.len();
    for k in 0..n {
        let (a, b) = (
            series[k],
            if k + 1 < n {
                series[k + 1]
            } else {
                (1.0 + series[0].0, series[0].1)
            },
        );
        if p >= a.0 && p <= b.0 {
            return a.1 + (b.1 - a.1) * (p - a.0) / (b.0 - a.0);
        }
    }
    series[0].1
}

/// The flap angle of the authors' Fourier fit (README), radians.
fn flap_angle(phase: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * phase;
    let (a, b) = (
        [4.10e-5, -0.0322, -8.90e-7, 0.00046],
        [0.3793, -1.95e-6, -0.0035, -3.60e-6],
    );
    0.0354
        + (0..4)
            .map(|n| a[n] * ((n + 1) as f64 * w).cos() + b[n] * ((n + 1) as f64 * w).sin())
            .sum::<f64>()
}

struct Errors {
    port_rms: Vec<f64>,
    /// Mean of model minus measured pressure at each port, Pa.
    port_mean_error: Vec<f64>,
    /// The smallest lift over the cycle (the upstroke's), model and measured, N.
    lift_min: (f64, f64),
    lift_rms_model: f64,
    lift_rms_measured: f64,
    lift_rms_error: f64,
    lift_mae: f64,
    lift_correlation: f64,
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

fn compare() -> Errors {
    compare_with("")
}

/// The shipped scene with `effects` (TOML lines) added to its `[aero.effects]` table.
fn compare_with(effects: &str) -> Errors {
    let path = common::repo().join("scenes/yeo2011.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("[aero.effects]\n", &format!("[aero.effects]\n{effects}\n"));
    let scene = Scene::parse(&path, &text).unwrap();
    let model = Model::from_scene(&scene);
    let out = run(&model, &scene, &mut |_| {});
    assert!(out.error.is_none(), "{:?}", out.error);
    let period = 1.0 / scene.frequency_hz;
    let last: Vec<_> = out
        .rows
        .iter()
        .filter(|r| r.t >= 2.0 * period - 1e-9 && r.t < 3.0 * period - 1e-9)
        .collect();
    // the element of the left wing holding each port: strip by span, element by chordwise position
    let l = &model.lattices[0];
    let element = |x_from_le: f64, y: f64| -> usize {
        // x of the edge from corner k to corner k+1 at span y
        let edge = |e: usize, k: usize| {
            let c = l.element_corners[e];
            let (p, q) = (c[k], c[(k + 1) % 4]);
            p.x + (q.x - p.x) * (y - p.y) / (q.y - p.y)
        };
        let j = (0..l.ns)
            .find(|&j| y >= l.element_corners[j][0].y && y <= l.element_corners[j][1].y)
            .unwrap();
        let x = edge(j, 0) - x_from_le; // the port in the wing frame, from the local leading edge
        let i = (0..l.nc)
            .find(|&i| x >= edge(i * l.ns + j, 2) - 1e-12)
            .unwrap_or(l.nc - 1);
        i * l.ns + j
    };
    let (mut port_rms, mut port_mean_error) = (Vec::new(), Vec::new());
    let mut measured_lift = vec![0.0; last.len()];
    let mut model_lift = Vec::with_capacity(last.len());
    for (strip, point, x, y, area) in PORTS {
        let meas = read_series(&format!("{strip}_{point}_point_experimental_pressures.csv"));
        let e = element(x, y);
        let mut err = Vec::new();
        for (k, r) in last.iter().enumerate() {
            let phase = (r.t - 2.0 * period) / period;
            let p_meas = periodic(&meas, phase) * IN_AQ;
            err.push(r.element_pressure[e] - p_meas);
            measured_lift[k] += 2.0 * p_meas * area * flap_angle(phase).cos();
        }
        let r = rms(&err);
        eprintln!("port {strip:6} {point:8}: element {e:3}, pressure RMS error {r:.3} Pa");
        port_rms.push(r);
        port_mean_error.push(err.iter().sum::<f64>() / err.len() as f64);
    }
    for r in &last {
        model_lift.push(r.aero.wing_force[0].z + r.aero.wing_force[1].z);
    }
    let err: Vec<f64> = model_lift
        .iter()
        .zip(&measured_lift)
        .map(|(m, d)| m - d)
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (mm, md) = (mean(&model_lift), mean(&measured_lift));
    let cov: f64 = model_lift
        .iter()
        .zip(&measured_lift)
        .map(|(a, b)| (a - mm) * (b - md))
        .sum();
    let var = |v: &[f64], m: f64| v.iter().map(|a| (a - m).powi(2)).sum::<f64>();
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    Errors {
        lift_min: (min(&model_lift), min(&measured_lift)),
        port_mean_error,
        port_rms,
        lift_rms_model: rms(&model_lift),
        lift_rms_measured: rms(&measured_lift),
        lift_rms_error: rms(&err),
        lift_mae: err.iter().map(|e| e.abs()).sum::<f64>() / err.len() as f64,
        lift_correlation: cov / (var(&model_lift, mm) * var(&measured_lift, md)).sqrt(),
    }
}

#[test]
fn yeo2011_errors_stay_below_the_first_working_version() {
    let e = compare();
    let mean_port = e.port_rms.iter().sum::<f64>() / e.port_rms.len() as f64;
    eprintln!(
        "lift RMS: model {:.4} N, measured (9-port reconstruction) {:.4} N; lift RMS error {:.4} N, MAE {:.4} N, correlation {:.4}; mean port pressure RMS error {mean_port:.3} Pa",
        e.lift_rms_model, e.lift_rms_measured, e.lift_rms_error, e.lift_mae, e.lift_correlation
    );
    // The first working version (2026-12-14, this scene): mean port RMS error 1.646 Pa, lift RMS
    // error 0.0338 N, MAE 0.0281 N, correlation 0.9974 (the peer, same discretisation: 2.30 Pa,
    // 0.0322 N, 0.0264 N, 0.9975; BENCH-CASES.md). Bounds at those figures, with the last digit
    // rounded up for the f32 engine's last bits across CPUs.
    assert!(
        mean_port <= 1.65,
        "mean port pressure RMS error {mean_port} Pa"
    );
    assert!(
        e.lift_rms_error <= 0.0339,
        "lift RMS error {} N",
        e.lift_rms_error
    );
    assert!(e.lift_mae <= 0.0282, "lift MAE {} N", e.lift_mae);
    assert!(
        e.lift_correlation >= 0.997,
        "lift correlation {}",
        e.lift_correlation
    );
}

/// The real data through `flapsim compare` end to end (issue 5): data/yeo2011/flapsim/ is the
/// published data in flapsim's measurement format (tools/yeo2011_to_flapsim.py); the nine ports
/// are compared with the vortex method's element pressures.
#[test]
fn yeo2011_through_compare_end_to_end() {
    let m =
        flapsim::measure::spec::load(&common::repo().join("data/yeo2011/flapsim/measurement.toml"))
            .unwrap();
    let scene = Scene::load(&common::repo().join("scenes/yeo2011.toml")).unwrap();
    let (c, _) = flapsim::compare::compare(&scene, &m).unwrap();
    assert_eq!(c.channels.len(), 9, "the nine ports");
    // one wing: no window names a clap or a peel (issue 19, item 7)
    for ch in &c.channels {
        assert!(
            ch.profile
                .iter()
                .all(|b| !b.window.contains("clap") && !b.window.contains("peel")),
            "{}: {:?}",
            ch.channel,
            ch.profile.iter().map(|b| b.window).collect::<Vec<_>>()
        );
    }
    assert!((c.period - 1.0 / 3.3).abs() < 0.003, "period {}", c.period);
    let mean_rms = c.channels.iter().map(|ch| ch.rms_error).sum::<f64>() / 9.0;
    eprintln!("{}", flapsim::compare::table(&c));
    // first working version (2026-12-14): mean port RMS error 1.94 Pa (here the kinematics are
    // this comparison's own Fourier fit of the measured positions, not the authors' fit)
    assert!(
        mean_rms <= 1.95,
        "mean port pressure RMS error {mean_rms} Pa"
    );
    // the shared misfit: the measurement's positive mean that a flat plate at zero incidence
    // cannot produce shows as a negative mean error at every port
    assert!(
        c.channels
            .iter()
            .all(|ch| ch.mean_error < 0.0 && ch.correlation > 0.6)
    );
}

/// The geometry effects on the real measurement, one run per line of `FLAPSIM_YEO_EFFECTS`
/// (`;`-separated `[aero.effects]` lines; empty: the shipped scene), each run's errors printed.
/// `FLAPSIM_YEO_EFFECTS='camber = { height_ratio = 0.02 };incidence = { offset_deg = 2.0 }'
/// cargo test --release --test yeo2011 -- --ignored --nocapture`.
#[test]
#[ignore = "a study: prints the errors of each setting"]
fn yeo2011_effect_study() {
    let settings = std::env::var("FLAPSIM_YEO_EFFECTS").unwrap_or_default();
    for effects in settings.split(';') {
        let e = compare_with(effects);
        let mean_port = e.port_rms.iter().sum::<f64>() / e.port_rms.len() as f64;
        println!(
            "[{effects}] mean port RMS error {mean_port:.3} Pa; lift RMS error {:.4} N, MAE {:.4} N, correlation {:.4}; smallest lift {:.4} N (measured {:.4}); mean port errors {:?}",
            e.lift_rms_error,
            e.lift_mae,
            e.lift_correlation,
            e.lift_min.0,
            e.lift_min.1,
            e.port_mean_error
                .iter()
                .map(|x| format!("{x:.2}"))
                .collect::<Vec<_>>()
        );
    }
}

/// The sidecar declares the wing rigid and flat (data/yeo2011/README.md: a rigid flat plate):
/// the diagnosis does not offer the effects that deform a wing (twist, peel) or shape it
/// (camber), which on the one wingbeat of these data, judged in-sample, won as stand-ins
/// (docs/VORTEX.md); the mount's incidence, a rig setting, stays. Without the declarations it
/// offers twist and camber.
#[test]
fn a_rigid_flat_wing_is_not_offered_a_twist_or_a_camber() {
    let path = common::repo().join("data/yeo2011/flapsim/measurement.toml");
    let m = flapsim::measure::spec::load(&path).unwrap();
    assert!(
        m.rig.rigid_wings,
        "the shipped sidecar declares the wing rigid"
    );
    let scene = Scene::load(&common::repo().join("scenes/yeo2011.toml")).unwrap();
    let offered = flapsim::diagnose::candidate_effects(&scene, &m);
    assert!(
        !offered.contains(&"twist") && !offered.contains(&"peel") && !offered.contains(&"camber"),
        "{offered:?}"
    );
    assert!(offered.contains(&"incidence"), "{offered:?}");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("rigid_wings = true", "rigid_wings = false")
        .replace("flat_wings = true", "flat_wings = false");
    let flexible = flapsim::measure::spec::parse(&path, &text).unwrap();
    let offered = flapsim::diagnose::candidate_effects(&scene, &flexible);
    assert!(
        offered.contains(&"twist") && offered.contains(&"camber"),
        "{offered:?}"
    );
}
