//! Convergence of the butterfly with the vortex method (issue 4): halving the time step and
//! doubling the strips changes the cycle-mean lift by less than 2 %.

mod common;

use flapsim::sim::{Model, run::run};

/// Cycle-mean balance lift over the last of `cycles` wingbeats of `scenes/butterfly_vortex.toml`
/// (or the scene `FLAPSIM_CONVERGENCE_SCENE` names)
/// with `strips` strips and `steps` steps a wingbeat (the wake kept one wingbeat long).
/// `FLAPSIM_CONVERGENCE_CORE_SCALED=1` scales the wake core radius with the strip width (the
/// shipped 1 mm at 20 strips); `FLAPSIM_CONVERGENCE_THETA=0.5` convects the free wake through
/// the treecode at that opening angle; `FLAPSIM_CONVERGENCE_WAKE=prescribed` convects the wake
/// with the free stream; `FLAPSIM_CONVERGENCE_EFFECTS_OFF=added_mass,wing_interaction` turns
/// those effects off; `FLAPSIM_CONVERGENCE_PLANFORM=rectangle` flaps a rectangle of the
/// outline's span and area instead; `FLAPSIM_CONVERGENCE_REMESH=4e-3` (with a `THETA`) keeps an
/// eighth of a wingbeat of wake as filaments and remeshes the older wake on a grid of that
/// spacing ([`REMESHED`]).
fn mean_lift(strips: usize, steps: usize, cycles: usize) -> f64 {
    let theta = std::env::var("FLAPSIM_CONVERGENCE_THETA")
        .ok()
        .and_then(|v| v.parse::<f64>().ok());
    let remesh = std::env::var("FLAPSIM_CONVERGENCE_REMESH")
        .ok()
        .and_then(|v| v.parse::<f64>().ok());
    mean_lift_at(strips, steps, cycles, theta, remesh)
}

/// The fraction of a wingbeat's rows kept as filaments when the old wake is remeshed (about a
/// mean chord of wake), as `flapsim bench --profile`'s remeshed rows.
const REMESHED: f64 = 0.125;

/// [`mean_lift`] with the treecode's opening angle given (`None`: direct sums) and the old
/// wake's remeshing grid (`None`: filaments throughout).
fn mean_lift_at(
    strips: usize,
    steps: usize,
    cycles: usize,
    theta: Option<f64>,
    remesh: Option<f64>,
) -> f64 {
    let path = std::env::var("FLAPSIM_CONVERGENCE_SCENE")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| common::repo().join("scenes/butterfly_vortex.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut doc: toml_edit::DocumentMut = text.parse().unwrap();
    doc["wing"]["strips"] = toml_edit::value(strips as i64);
    doc["run"]["dt_s"] = toml_edit::value(1.0 / (6.0 * steps as f64));
    doc["run"]["cycles"] = toml_edit::value(cycles as i64);
    doc["aero"]["vortex"]["max_wake_rows"] = toml_edit::value(steps as i64);
    if std::env::var("FLAPSIM_CONVERGENCE_CORE_SCALED").is_ok_and(|v| v == "1") {
        doc["aero"]["vortex"]["wake_core_radius_m"] = toml_edit::value(1e-3 * 20.0 / strips as f64);
    }
    if let Some(theta) = theta {
        doc["aero"]["vortex"]["far_field_theta"] = toml_edit::value(theta);
    }
    if let Some(h) = remesh {
        let rows = (REMESHED * steps as f64).round() as i64;
        doc["aero"]["vortex"]["particle_after_rows"] = toml_edit::value(rows);
        doc["aero"]["vortex"]["particle_remesh_m"] = toml_edit::value(h);
    }
    if let Ok(wake) = std::env::var("FLAPSIM_CONVERGENCE_WAKE") {
        doc["aero"]["vortex"]["wake"] = toml_edit::value(wake);
    }
    if std::env::var("FLAPSIM_CONVERGENCE_PLANFORM").is_ok_and(|v| v == "rectangle") {
        // the outline's span and area as a rectangle, the flapping axis 0.3 chord behind its
        // leading edge (where the outline's axis, x = 0, lies on its root chord)
        let mut rectangle = toml_edit::Table::new();
        rectangle["shape"] = toml_edit::value("rectangle");
        rectangle["span_m"] = doc["wing"]["planform"]["span_m"].clone();
        let span = doc["wing"]["planform"]["span_m"].as_float().unwrap();
        let area = doc["wing"]["planform"]["area_m2"].as_float().unwrap();
        rectangle["chord_m"] = toml_edit::value(area / span);
        rectangle["axis_chord_fraction"] = toml_edit::value(0.3);
        doc["wing"]["planform"] = toml_edit::Item::Table(rectangle);
    }
    if let Ok(list) = std::env::var("FLAPSIM_CONVERGENCE_EFFECTS_OFF") {
        for effect in list.split(',') {
            doc["aero"]["effects"][effect.trim()] = toml_edit::value(false);
        }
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

/// The criterion at the doubling from 40 strips and 160 steps a wingbeat: halving the
/// step and doubling the strips changes the cycle-mean lift by less than 2 %. KNOWN TO FAIL
/// since the trailing-edge fix and the square tip (2026-12-17, docs/VORTEX.md): 1.6319 ->
/// 1.5980 mN, -2.08 %; from the shipped 20 x 80 it is -3.4 %, and the changes fall at first
/// order (ratio 0.61), so the next doubling should meet it. Before the fix the same test passed
/// with -1.9 %, with the two errors the fix removed. The free wake goes through the treecode at
/// opening angle 0.5; about seven minutes on two cores (415 s) (`cargo test --release --test
/// butterfly_convergence -- --ignored two_percent`).
#[test]
#[ignore]
fn butterfly_lift_moves_under_two_percent_from_40_strips_and_160_steps() {
    let (coarse, fine) = (
        mean_lift_at(40, 160, 3, Some(0.5), None),
        mean_lift_at(80, 320, 3, Some(0.5), None),
    );
    let change = fine / coarse - 1.0;
    eprintln!(
        "40 x 160: {coarse:.6e} N, 80 x 320: {fine:.6e} N, change {:+.2} %",
        100.0 * change
    );
    assert!(change.abs() < 0.02, "change {:+.2} %", 100.0 * change);
}

/// The convergence study's fourth figure (issue 23): the doubling from 80 strips and 320 steps a
/// wingbeat to 160 and 640, which only the remeshed old wake brings within reach (rows older than
/// an eighth of a wingbeat remeshed on a 4 mm grid, treecode 0.5 with the singular far field;
/// about 17 minutes on two cores, the 160 x 640 case 794 s of it). Measured on 2026-12-23:
/// 1.5598 -> 1.5500 mN, -0.63 % (40 x 160 -> 80 x 320: 1.6155 -> 1.5598, -3.45 %). The
/// remeshing itself moves the 80 x 320 figure by -2.4 % from the all-filament wake's (+2.2 %
/// with the filaments kept a quarter wingbeat; docs/VORTEX.md, the old wake remeshed), so this
/// is the convergence of the remeshed wake's model at one setting (`cargo test --release --test butterfly_convergence -- --ignored remeshed`).
#[test]
#[ignore]
fn butterfly_lift_moves_under_two_percent_from_80_strips_and_320_steps_remeshed() {
    let (coarse, fine) = (
        mean_lift_at(80, 320, 3, Some(0.5), Some(4e-3)),
        mean_lift_at(160, 640, 3, Some(0.5), Some(4e-3)),
    );
    let change = fine / coarse - 1.0;
    eprintln!(
        "remeshed: 80 x 320: {coarse:.6e} N, 160 x 640: {fine:.6e} N, change {:+.2} %",
        100.0 * change
    );
    assert!(change.abs() < 0.02, "change {:+.2} %", 100.0 * change);
}
