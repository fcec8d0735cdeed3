//! flapsim's vortex method against a lattice nobody wrote from it (issue 20):
//! `tools/tethered_rig.py --aero lattice` time-steps the rig's wings with `tools/rig_lattice.py`,
//! an unsteady vortex-ring lattice written with numpy from Katz & Plotkin and the discretisation
//! docs/VORTEX.md documents, with camber, a mount incidence, a spanwise twist and the
//! leading-edge vortex lift written again from docs/EFFECTS.md's formulas. It shares no code
//! with flapsim.
//!
//! - With the same settings the two give the same loads: lift, drag and pitching moment within
//!   1e-3 of their RMS, without effects and with all four on both sides; with the four in the
//!   generator only, the loads part by more than 5 %.
//! - The diagnosis on its measurements, each with one of the four mechanisms hidden, finds it at
//!   its strength; with none hidden it finds nothing.
//!
//! The generator needs numpy: `tools/setup.sh` makes `.venv` with it (or set `FLAPSIM_PYTHON`).
//! Without it the tests say so and pass, except under CI (`CI=true`), where they fail.

mod common;

use common::{rig_python, run_tool, temp_dir};
use flapsim::diagnose::{Diagnosis, Finding};
use flapsim::sim::{Model, run::run};
use std::path::Path;

/// The four mechanisms as the generator's flags and as the scene's `[aero.effects]` lines.
const MECHANISMS: [(&[&str], &str); 4] = [
    (&["--camber", "0.04"], "camber = { height_ratio = 0.04 }"),
    (
        &["--incidence-deg", "3"],
        "incidence = { offset_deg = 3.0 }",
    ),
    (
        &[
            "--twist-amp-deg",
            "15",
            "--twist-phase",
            "0.25",
            "--twist-mean-deg",
            "2",
        ],
        "twist = { amplitude_deg = 15.0, phase = 0.25, mean_deg = 2.0 }",
    ),
    (
        &["--lev", "1"],
        "leading_edge_vortex = { coefficient = 1.0 }",
    ),
];

/// The lattice's loads (`lattice_loads.csv`: t, force x, force z, moment) over flapsim's run of
/// the scene with `effects` added: each channel's RMS difference over the flapsim channel's RMS,
/// after the first wingbeat (the impulsive start).
fn relative_differences(dir: &Path, effects: &[&str]) -> [f64; 3] {
    let text = std::fs::read_to_string(dir.join("scene.toml")).unwrap();
    let marker = "tip_vortex_downwash = true\n";
    assert!(text.contains(marker), "the generator's scene changed");
    let text = text.replace(marker, &format!("{marker}{}\n", effects.join("\n")));
    let scene = flapsim::scene::Scene::parse(&dir.join("scene.toml"), &text).unwrap();
    let out = run(&Model::from_scene(&scene), &scene, &mut |_| {});
    assert!(out.error.is_none(), "{:?}", out.error);
    let loads = std::fs::read_to_string(dir.join("lattice_loads.csv")).unwrap();
    let lattice: Vec<[f64; 4]> = loads
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
    let start = 1.0 / scene.frequency_hz;
    let mut sums = [[0.0; 2]; 3];
    for (row, l) in out.rows.iter().zip(&lattice) {
        assert!((row.t - l[0]).abs() < 1e-9, "{} vs {}", row.t, l[0]);
        if row.t < start {
            continue;
        }
        // the balance's drag is along the air's motion, -x; the scene is tared at rest
        for (k, (ours, theirs)) in [(row.lift, l[2]), (row.drag, -l[1]), (row.moment, l[3])]
            .into_iter()
            .enumerate()
        {
            sums[k][0] += (ours - theirs).powi(2);
            sums[k][1] += ours * ours;
        }
    }
    sums.map(|[d, s]| (d / s).sqrt())
}

/// Generates a noise-free rig with massless wings (the balance then reads the air's loads alone,
/// the tare taking the body's weight) and the generator's `flags`.
fn quiet_rig(python: &Path, label: &str, flags: &[&str]) -> std::path::PathBuf {
    let dir = temp_dir(&format!("lattice-{label}"));
    let mut args = vec![
        "--aero",
        "lattice",
        "--wing-mass-kg",
        "1e-15",
        "--variation",
        "0",
        "--wingbeats",
        "2",
    ];
    args.extend_from_slice(flags);
    run_tool(python, "tethered_rig.py", &dir, &args);
    dir
}

#[test]
fn the_independent_lattice_and_flapsims_vortex_method_give_the_same_loads() {
    let Some(py) = rig_python() else { return };
    let plain = quiet_rig(&py, "plain", &[]);
    let d = relative_differences(&plain, &[]);
    eprintln!("no effects: lift, drag, moment {d:?}");
    assert!(d.iter().all(|x| *x < 1e-3), "{d:?}");
    let flags: Vec<&str> = MECHANISMS
        .iter()
        .flat_map(|m| m.0.iter().copied())
        .collect();
    let lines: Vec<&str> = MECHANISMS.iter().map(|m| m.1).collect();
    let shaped = quiet_rig(&py, "four", &flags);
    let both = relative_differences(&shaped, &lines);
    eprintln!("the four on both sides: {both:?}");
    assert!(both.iter().all(|x| *x < 1e-3), "{both:?}");
    let hidden = relative_differences(&shaped, &[]);
    eprintln!("the four in the generator only: {hidden:?}");
    assert!(hidden.iter().all(|x| *x > 0.05), "{hidden:?}");
    for dir in [plain, shaped] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// The generator's measurement (its default noise: 0.5 deg on the markers, 2 % on the forces, 3 %
/// variation between wingbeats) with `flags` hidden, diagnosed with the scene it writes (none of
/// the four mechanisms on). A coarse lattice so that a diagnosis takes about a minute: 4 strips,
/// 30 steps and 30 wake rows a wingbeat, 6 wingbeats (4 compared, so the joint selection is
/// judged on held-out wingbeats).
fn diagnosed(python: &Path, label: &str, flags: &[&str]) -> Diagnosis {
    let dir = temp_dir(&format!("lattice-diag-{label}"));
    let mut args = vec![
        "--aero",
        "lattice",
        "--seed",
        "11",
        "--strips",
        "4",
        "--steps-per-wingbeat",
        "30",
        "--max-wake-rows",
        "30",
        "--wingbeats",
        "6",
    ];
    args.extend_from_slice(flags);
    run_tool(python, "tethered_rig.py", &dir, &args);
    let m = flapsim::measure::spec::load(&dir.join("measurement.toml")).unwrap();
    let s = flapsim::scene::Scene::load(&dir.join("scene.toml")).unwrap();
    let d = flapsim::diagnose::diagnose(&s, &m).unwrap();
    eprintln!("{label}:\n{}", flapsim::diagnose::table(&d));
    let _ = std::fs::remove_dir_all(&dir);
    d
}

/// `effect` ranked first, significant and the only term selected, and the verdict naming it.
fn assert_selected(d: &Diagnosis, effect: &str) {
    let best = &d.candidates[0];
    assert_eq!(best.effect, effect, "{}", d.verdict);
    assert!(best.significant, "{}", d.verdict);
    let selected: Vec<String> = d.selection.effects().map(|s| s.term.to_string()).collect();
    assert_eq!(selected, [effect], "{}", d.verdict);
    assert!(
        matches!(&d.verdict.finding, Finding::Effect { effect: e, .. } if e == effect),
        "{}",
        d.verdict
    );
}

/// [`assert_selected`], and the size of what it found (its amplitude times `parameter`, the
/// effect at its fitted parameters scaled) within 15 % of `truth`.
fn assert_found(d: &Diagnosis, effect: &str, parameter: &str, truth: f64) {
    assert_selected(d, effect);
    let best = &d.candidates[0];
    let p = best
        .parameters
        .iter()
        .find(|p| p.0 == parameter)
        .map(|p| p.1)
        .expect("the parameter");
    let size = best.amplitude * p;
    assert!(
        (size / truth - 1.0).abs() < 0.15,
        "{effect}: {parameter} {p} x amplitude {} = {size} against {truth}",
        best.amplitude
    );
}

#[test]
fn with_nothing_hidden_the_independent_lattices_diagnosis_finds_nothing() {
    let Some(py) = rig_python() else { return };
    let d = diagnosed(&py, "none", &[]);
    assert_eq!(d.selection.effects().count(), 0, "{}", d.verdict);
    assert!(
        !matches!(d.verdict.finding, Finding::Effect { .. }),
        "{}",
        d.verdict
    );
}

/// Issue 20's butterfly on data flapsim did not make: the leading-edge vortex lift hidden in
/// the independent lattice is found at its strength.
#[test]
fn a_leading_edge_vortex_hidden_in_the_independent_lattice_is_found() {
    let Some(py) = rig_python() else { return };
    let d = diagnosed(&py, "lev", &["--lev", "1"]);
    assert_found(&d, "leading_edge_vortex", "coefficient", 1.0);
}

/// Camber, a mount incidence and a spanwise twist, each hidden in the independent lattice: each
/// is found at its size (the twist's sine is fitted with either sign, half a wingbeat apart:
/// the same twist), and the incidence is worded as a calibration of the rig.
#[test]
fn camber_incidence_and_twist_hidden_in_the_independent_lattice_are_found() {
    let Some(py) = rig_python() else { return };
    let d = diagnosed(&py, "camber", &["--camber", "0.04"]);
    assert_found(&d, "camber", "height_ratio", 0.04);
    let d = diagnosed(&py, "incidence", &["--incidence-deg", "4"]);
    assert_found(&d, "incidence", "offset_deg", 4.0);
    assert!(
        matches!(
            d.verdict.finding,
            Finding::Effect {
                rig_setting: true,
                ..
            }
        ),
        "{}",
        d.verdict
    );
    let d = diagnosed(
        &py,
        "twist",
        &["--twist-amp-deg", "15", "--twist-phase", "0.25"],
    );
    let best = &d.candidates[0];
    let parameter = |name: &str| best.parameters.iter().find(|p| p.0 == name).unwrap().1;
    let (amplitude, phase) = (
        best.amplitude * parameter("amplitude_deg"),
        parameter("phase"),
    );
    let (amplitude, phase) = if amplitude < 0.0 {
        (-amplitude, (phase + 0.5).rem_euclid(1.0))
    } else {
        (amplitude, phase)
    };
    assert!(
        (amplitude / 15.0 - 1.0).abs() < 0.15 && (phase - 0.25).abs() < 0.05,
        "twist: {amplitude} deg at phase {phase} against 15 deg at 0.25"
    );
    assert_selected(&d, "twist");
}
