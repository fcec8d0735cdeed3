//! Convergence of the butterfly with the vortex method (issue 4): halving the time step and
//! doubling the strips changes the cycle-mean lift by less than 2 %.

mod common;

use flapsim::sim::{Model, run::run};

/// Cycle-mean balance lift over the last of `cycles` wingbeats of `scenes/butterfly_vortex.toml`
/// with `strips` strips and `steps` steps a wingbeat (the wake kept one wingbeat long).
/// `FLAPSIM_CONVERGENCE_CORE_SCALED=1` scales the wake core radius with the strip width (the
/// shipped 1 mm at 20 strips); `FLAPSIM_CONVERGENCE_THETA=0.5` convects the free wake through
/// the treecode at that opening angle.
fn mean_lift(strips: usize, steps: usize, cycles: usize) -> f64 {
    let text =
        std::fs::read_to_string(common::repo().join("scenes/butterfly_vortex.toml")).unwrap();
    let mut doc: toml_edit::DocumentMut = text.parse().unwrap();
    doc["wing"]["strips"] = toml_edit::value(strips as i64);
    doc["run"]["dt_s"] = toml_edit::value(1.0 / (6.0 * steps as f64));
    doc["run"]["cycles"] = toml_edit::value(cycles as i64);
    doc["aero"]["vortex"]["max_wake_rows"] = toml_edit::value(steps as i64);
    if std::env::var("FLAPSIM_CONVERGENCE_CORE_SCALED").is_ok_and(|v| v == "1") {
        doc["aero"]["vortex"]["wake_core_radius_m"] = toml_edit::value(1e-3 * 20.0 / strips as f64);
    }
    if let Some(theta) = std::env::var("FLAPSIM_CONVERGENCE_THETA")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
    {
        doc["aero"]["vortex"]["far_field_theta"] = toml_edit::value(theta);
    }
    let scene = common::scene(&doc.to_string());
    let model = Model::from_scene(&scene);
    let out = run(&model, &scene, &mut |_| {});
    assert!(out.error.is_none(), "{:?}", out.error);
    let end = scene.duration_s;
    let last: Vec<_> = out
        .rows
        .iter()
        .filter(|r| r.t >= end - 1.0 / 6.0 - 1e-9 && r.t < end - 1e-9)
        .collect();
    last.iter().map(|r| r.lift).sum::<f64>() / last.len() as f64
}

/// The study of docs/VORTEX.md; the 80 x 320 case alone takes about half an hour on two cores
/// with direct sums, five minutes with `FLAPSIM_CONVERGENCE_THETA=0.5` (set
/// `FLAPSIM_CONVERGENCE_FINEST=1` to include it).
#[test]
#[ignore]
fn butterfly_convergence_study() {
    let mut cases = vec![(10, 40), (20, 80), (40, 160)];
    if std::env::var("FLAPSIM_CONVERGENCE_FINEST").is_ok_and(|v| v == "1") {
        cases.push((80, 320));
    }
    // or the cases given, e.g. FLAPSIM_CONVERGENCE_CASES=40x320,80x160 (strips x steps)
    if let Ok(list) = std::env::var("FLAPSIM_CONVERGENCE_CASES") {
        cases = list
            .split(',')
            .filter_map(|c| {
                let (a, b) = c.split_once('x')?;
                Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
            })
            .collect();
    }
    for (strips, steps) in cases {
        eprintln!(
            "{strips} strips, {steps} steps a wingbeat: cycle-mean lift {:.6e} N",
            mean_lift(strips, steps, 3)
        );
    }
}
