//! The diagnosis when the data's mechanism is not the library's exact form (issue 37, item 8).
//!
//! `tools/tethered_rig.py` (numpy, sharing no code with flapsim) writes balance records with
//! hidden mechanisms in the library's forms and in others from the literature (an added mass on
//! the wing-frame rate of the normal velocity, Sane & Dickinson 2001; a squeeze-film pressure
//! between the closing wings, Lighthill 1973; a downwash following the force's mean over the
//! last half wingbeat), several at once, parameters off (C_n, the wing's mass, a clock offset),
//! two mechanisms the library lacks (a normal force that builds late; one that saturates at
//! high normal speed) and a measurement convention (the weight removed pose by pose). Each
//! draw takes its own seed, its strengths drawn around their nominal values (x 0.7 to 1.3) and
//! its noise (force noise 1 to 3 %, wingbeat variation 1 to 4 %).
//!
//! A draw is *right* when every hidden term is named (selected, alone or inside a reported
//! confounded set); any other term named is a *false attribution*. Where the answer is not in
//! the library the right answer is nothing named, with the hint's first regressor the one given.
//!
//! `study_of_every_row_over_20_draws` (ignored; `cargo test --release --test form_mismatch --
//! --ignored --nocapture`) writes the table docs/MEASUREMENTS.md quotes; the suite runs three
//! draws of the rows that meet the targets.

mod common;

use common::{generate_rig, rig_python, temp_dir};
use flapsim::diagnose::{Diagnosis, Term, excess_over_floor};
use std::path::Path;

/// What a row hides and what the diagnosis should say.
struct Row {
    /// The row's name in the table.
    name: &'static str,
    /// Generator flags with their nominal values (each drawn x 0.7 to 1.3 unless fixed).
    hidden: &'static [(&'static str, f64)],
    /// Flags passed as they are.
    fixed: &'static [&'static str],
    /// `[calibrate]` lines.
    calibrate: &'static str,
    /// The terms that must be named (effects by name, calibrations by parameter name).
    expect: &'static [&'static str],
    /// Where the answer is not in the library: the start of the hint's first regressor.
    hint: Option<&'static str>,
}

const ROWS: &[Row] = &[
    Row {
        name: "added mass (library form)",
        hidden: &[("--added-mass", 1.0)],
        fixed: &[],
        calibrate: "",
        expect: &["added_mass"],
        hint: None,
    },
    Row {
        name: "damming (library form)",
        hidden: &[("--damming", 1.0)],
        fixed: &[],
        calibrate: "",
        expect: &["damming"],
        hint: None,
    },
    Row {
        name: "rotational force (library form)",
        hidden: &[("--rotational", 1.0)],
        fixed: &[],
        calibrate: "",
        expect: &["rotational_circulation"],
        hint: None,
    },
    Row {
        name: "skin friction (library form)",
        hidden: &[("--skin-friction", 0.04)],
        fixed: &[],
        calibrate: "",
        expect: &["skin_friction"],
        hint: None,
    },
    Row {
        name: "induced inflow, 4 x the lag (library form)",
        hidden: &[("--inflow", 1.0)],
        fixed: &["--inflow-lag", "4.0"],
        calibrate: "",
        expect: &["induced_inflow"],
        hint: None,
    },
    Row {
        name: "added mass on d(v.n)/dt (other form)",
        hidden: &[("--added-mass-wing-frame", 1.0)],
        fixed: &[],
        calibrate: "",
        expect: &["added_mass"],
        hint: None,
    },
    Row {
        name: "squeeze-film damming (other form)",
        hidden: &[("--damming-squeeze", 1.0)],
        fixed: &[],
        calibrate: "",
        expect: &["damming"],
        hint: None,
    },
    Row {
        name: "downwash of the last half wingbeat (other form)",
        hidden: &[("--inflow-window", 1.0)],
        fixed: &[],
        calibrate: "",
        expect: &["induced_inflow"],
        hint: None,
    },
    Row {
        name: "added mass + rotational force",
        hidden: &[("--added-mass", 1.0), ("--rotational", 1.0)],
        fixed: &[],
        calibrate: "",
        expect: &["added_mass", "rotational_circulation"],
        hint: None,
    },
    Row {
        name: "added mass + damming + rotational force",
        hidden: &[
            ("--added-mass", 1.0),
            ("--damming", 1.0),
            ("--rotational", 1.0),
        ],
        fixed: &[],
        calibrate: "",
        expect: &["added_mass", "damming", "rotational_circulation"],
        hint: None,
    },
    Row {
        name: "C_n a fifth low",
        hidden: &[],
        fixed: &["--scene-c-n", "1.76"],
        calibrate: "aero.c_n = [1.0, 4.0]",
        expect: &["aero.c_n"],
        hint: None,
    },
    Row {
        name: "wing 40 % heavier",
        hidden: &[],
        fixed: &[
            "--wing-mass-kg",
            "0.0266e-3",
            "--scene-wing-mass-kg",
            "0.019e-3",
        ],
        calibrate: "wing.mass_kg = [0.005e-3, 0.05e-3]",
        expect: &["wing.mass_kg"],
        hint: None,
    },
    Row {
        name: "3 ms clock offset",
        hidden: &[],
        fixed: &["--time-offset-s", "0.003"],
        calibrate: "time_offset_s = [-0.01, 0.01]",
        expect: &["time_offset_s"],
        hint: None,
    },
    Row {
        name: "added mass + C_n a fifth low",
        hidden: &[("--added-mass", 1.0)],
        fixed: &["--scene-c-n", "1.76"],
        calibrate: "aero.c_n = [1.0, 4.0]",
        expect: &["added_mass", "aero.c_n"],
        hint: None,
    },
    Row {
        name: "added mass + wing 40 % heavier",
        hidden: &[("--added-mass", 1.0)],
        fixed: &[
            "--wing-mass-kg",
            "0.0266e-3",
            "--scene-wing-mass-kg",
            "0.019e-3",
        ],
        calibrate: "wing.mass_kg = [0.005e-3, 0.05e-3]",
        expect: &["added_mass", "wing.mass_kg"],
        hint: None,
    },
    Row {
        name: "normal force a tenth of a wingbeat late (not in the library)",
        hidden: &[("--delayed-normal-force", 0.1)],
        fixed: &[],
        calibrate: "",
        expect: &[],
        hint: Some("normal force delayed"),
    },
    Row {
        name: "normal force saturating at 3 m/s (not in the library)",
        hidden: &[("--stall-speed-m-s", 3.0)],
        fixed: &[],
        calibrate: "",
        expect: &[],
        hint: None,
    },
    Row {
        name: "weight removed pose by pose, undeclared (a convention)",
        hidden: &[],
        fixed: &["--weight-removed", "pose"],
        calibrate: "",
        expect: &[],
        hint: Some("the wings' weight at their pose"),
    },
    Row {
        name: "moment about a point 4 mm ahead and 3 mm below, undeclared (a convention)",
        hidden: &[],
        fixed: &["--moment-reference-m", "0.004", "-0.003"],
        calibrate: "",
        expect: &[],
        hint: Some("the moment's reference point"),
    },
    Row {
        name: "the same with the reference point in [calibrate]",
        hidden: &[],
        fixed: &["--moment-reference-m", "0.004", "-0.003"],
        calibrate: "\"rig.moment_reference_x_m\" = [-0.02, 0.02]\n\"rig.moment_reference_z_m\" = [-0.02, 0.02]",
        expect: &["rig.moment_reference_x_m", "rig.moment_reference_z_m"],
        hint: None,
    },
];

/// One draw's outcome.
struct Draw {
    right: bool,
    false_terms: Vec<String>,
    hint_right: bool,
    excess_before: f64,
    excess_after: f64,
    /// Per in-library effect or calibration hidden at a known value: whether its 95 % interval
    /// holds the truth.
    covered: Vec<bool>,
}

/// The error above the floor, all channels together.
fn excess(errors: &[(String, f64)], floor: &[(String, f64)]) -> f64 {
    errors
        .iter()
        .zip(floor)
        .map(|((_, e), (_, f))| excess_over_floor(*e, *f).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The names the diagnosis gives: the selected terms and their confounded alternatives.
fn named(d: &Diagnosis) -> (Vec<String>, Vec<(String, String)>) {
    let name = |t: &Term| match t {
        Term::Effect { effect } => effect.clone(),
        Term::Calibration { parameter } => parameter.name().to_string(),
    };
    let selected = d.selection.selected.iter().map(|s| name(&s.term)).collect();
    let confounded = d
        .verdict
        .confounded
        .iter()
        .map(|c| (name(&c.chosen), name(&c.alternative)))
        .collect();
    (selected, confounded)
}

/// The true value of a hidden term for the coverage check: (name, value in the unit the
/// selection reports: the strength for effects, the parameter for calibrations).
fn truths(row: &Row, drawn: &[(String, f64)]) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for (flag, v) in drawn {
        match flag.as_str() {
            "--added-mass" => out.push(("added_mass".to_string(), *v)),
            "--damming" => out.push(("damming".to_string(), *v)),
            "--rotational" => out.push(("rotational_circulation".to_string(), *v)),
            _ => {}
        }
    }
    if row.fixed.contains(&"--scene-c-n") {
        out.push(("aero.c_n".into(), 2.2));
    }
    if row.fixed.contains(&"--scene-wing-mass-kg") {
        out.push(("wing.mass_kg".into(), 0.0266e-3));
    }
    if row.fixed.contains(&"--time-offset-s") {
        out.push(("time_offset_s".into(), 0.003));
    }
    if !row.calibrate.is_empty() && row.fixed.contains(&"--moment-reference-m") {
        out.push(("rig.moment_reference_x_m".into(), 0.004));
        out.push(("rig.moment_reference_z_m".into(), -0.003));
    }
    out
}

/// One draw of `row` with seed `seed`.
fn draw(py: &Path, row: &Row, seed: u64) -> Draw {
    let mut rng = flapsim::rng::SplitMix64(seed);
    let mut args: Vec<String> = vec!["--seed".into(), (1000 + seed).to_string()];
    let drawn: Vec<(String, f64)> = row
        .hidden
        .iter()
        .map(|(flag, v)| (flag.to_string(), v * (0.7 + 0.6 * rng.uniform())))
        .collect();
    for (flag, v) in &drawn {
        args.push(flag.clone());
        args.push(format!("{v:.5}"));
    }
    args.extend(row.fixed.iter().map(|s| s.to_string()));
    args.extend([
        "--force-noise".into(),
        format!("{:.4}", 0.01 + 0.02 * rng.uniform()),
        "--variation".into(),
        format!("{:.4}", 0.01 + 0.03 * rng.uniform()),
    ]);
    let dir = temp_dir(&format!("form-{seed}"));
    let arg_refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (sidecar, scene) = generate_rig(py, &dir, &arg_refs);
    if !row.calibrate.is_empty() {
        let text = std::fs::read_to_string(&sidecar).unwrap();
        std::fs::write(
            &sidecar,
            format!("{text}\n[calibrate]\n{}\n", row.calibrate),
        )
        .unwrap();
    }
    let m = flapsim::measure::spec::load(&sidecar).unwrap();
    let s = flapsim::scene::Scene::load(&scene).unwrap();
    let d = flapsim::diagnose::diagnose(&s, &m).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    // the path drawn: one point per model size, every channel
    let svg = flapsim::diagnose::selection_path_plot(&d).expect("held out: a path");
    assert!(
        svg.contains("selection path") && svg.contains("lift"),
        "{svg}"
    );
    let (selected, confounded) = named(&d);
    let is_named =
        |t: &str| selected.iter().any(|s| s == t) || confounded.iter().any(|(_, a)| a == t);
    // where the answer is not in the library, right is nothing named
    let right = if row.expect.is_empty() {
        selected.is_empty()
    } else {
        row.expect.iter().all(|t| is_named(t))
    };
    let false_terms: Vec<String> = selected
        .iter()
        .filter(|s| {
            !row.expect.contains(&s.as_str())
                && !confounded
                    .iter()
                    .any(|(c, a)| c == *s && row.expect.contains(&a.as_str()))
        })
        .cloned()
        .collect();
    let hint_right = match row.hint {
        None => true,
        Some(h) => d
            .verdict
            .hint
            .regressors
            .first()
            .is_some_and(|r| r.name.starts_with(h)),
    };
    let before = excess(&d.baseline, &d.floor);
    let after = if d.selection.selected.is_empty() {
        before
    } else {
        excess(&d.selection.errors_after, &d.floor)
    };
    let covered = truths(row, &drawn)
        .into_iter()
        .filter_map(|(name, truth)| {
            let s = d.selection.selected.iter().find(|s| match &s.term {
                Term::Effect { effect } => *effect == name,
                Term::Calibration { parameter } => parameter.name() == name,
            })?;
            let iv = match s.term {
                Term::Effect { .. } => s.reference_interval,
                Term::Calibration { .. } => s.interval,
            };
            Some(iv[0] <= truth && truth <= iv[1])
        })
        .collect();
    eprintln!(
        "{} seed {seed} (tools/tethered_rig.py {}): named {selected:?} confounded {confounded:?} excess {before:.4} -> {after:.4}; {}",
        row.name,
        args.join(" "),
        d.verdict
    );
    Draw {
        right,
        false_terms,
        hint_right,
        excess_before: before,
        excess_after: after,
        covered,
    }
}

/// A row's summary over its draws.
struct RowResult {
    right: usize,
    with_false: usize,
    hint_right: usize,
    draws: usize,
    excess_drop: f64,
    coverage: (usize, usize),
}

fn run_row(py: &Path, row: &Row, draws: usize, seed0: u64) -> RowResult {
    let results: Vec<Draw> = (0..draws)
        .map(|k| draw(py, row, seed0 + k as u64))
        .collect();
    let before: f64 = results.iter().map(|d| d.excess_before).sum();
    let after: f64 = results.iter().map(|d| d.excess_after).sum();
    RowResult {
        right: results.iter().filter(|d| d.right).count(),
        with_false: results.iter().filter(|d| !d.false_terms.is_empty()).count(),
        hint_right: results.iter().filter(|d| d.hint_right).count(),
        draws,
        excess_drop: 1.0 - after / before.max(f64::MIN_POSITIVE),
        coverage: (
            results
                .iter()
                .flat_map(|d| &d.covered)
                .filter(|c| **c)
                .count(),
            results.iter().map(|d| d.covered.len()).sum(),
        ),
    }
}

fn table_line(row: &Row, r: &RowResult) -> String {
    format!(
        "| {} | {}/{} | {} | {}/{} | {:.0} % | {} |",
        row.name,
        r.right,
        r.draws,
        r.with_false,
        r.hint_right,
        r.draws,
        100.0 * r.excess_drop,
        if r.coverage.1 == 0 {
            "-".to_string()
        } else {
            format!("{}/{}", r.coverage.0, r.coverage.1)
        }
    )
}

/// The study: every row over 20 draws (or `FLAPSIM_STUDY_DRAWS`), the table docs/MEASUREMENTS.md
/// quotes.
#[test]
#[ignore = "a study: about 18 rows x 20 draws (run in release, about 20 minutes on 2 cores)"]
fn study_of_every_row_over_20_draws() {
    let Some(py) = rig_python() else { return };
    let mut lines = vec![
        "| row | right | draws with a false attribution | hint right | error above the floor removed | 95 % intervals holding the truth |".to_string(),
        "|---|---|---|---|---|---|".to_string(),
    ];
    // FLAPSIM_STUDY_DRAWS=3 for a quick check of every row with the same seeds' first draws
    let draws = std::env::var("FLAPSIM_STUDY_DRAWS")
        .ok()
        .and_then(|d| d.parse().ok())
        .unwrap_or(20);
    // FLAPSIM_STUDY_ROWS="added mass (library form);C_n a fifth low" for some rows only (the
    // names' beginnings, separated by semicolons), as the coverage study of 50 draws does
    let only: Vec<String> = std::env::var("FLAPSIM_STUDY_ROWS")
        .map(|v| v.split(';').map(str::to_string).collect())
        .unwrap_or_default();
    for (k, row) in ROWS.iter().enumerate() {
        if !only.is_empty() && !only.iter().any(|o| row.name.starts_with(o.as_str())) {
            continue;
        }
        let r = run_row(&py, row, draws, 100 * k as u64);
        lines.push(table_line(row, &r));
        eprintln!("{}", lines.last().unwrap());
    }
    let text = lines.join("\n") + "\n";
    println!("{text}");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("form_mismatch.md");
    std::fs::write(&out, &text).unwrap();
}

/// Three draws of each row that meets the targets in the study: right in every draw, no
/// false attribution, and where the answer is in the library the error above the floor down by
/// at least three quarters.
#[test]
fn rows_that_meet_the_targets_hold_over_three_draws() {
    let Some(py) = rig_python() else { return };
    let meets = [
        "added mass (library form)",
        "added mass + rotational force",
        "C_n a fifth low",
        "3 ms clock offset",
        "added mass + C_n a fifth low",
        "normal force a tenth of a wingbeat late (not in the library)",
        "weight removed pose by pose, undeclared (a convention)",
        "moment about a point 4 mm ahead and 3 mm below, undeclared (a convention)",
        "the same with the reference point in [calibrate]",
    ];
    let mut failures = Vec::new();
    for (k, row) in ROWS.iter().enumerate() {
        if !meets.contains(&row.name) {
            continue;
        }
        let r = run_row(&py, row, 3, 7000 + 100 * k as u64);
        eprintln!("{}", table_line(row, &r));
        let in_library = !row.expect.is_empty();
        if r.right < 3
            || r.with_false > 0
            || r.hint_right < 3
            || (in_library && r.excess_drop < 0.75)
        {
            failures.push(table_line(row, &r));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The weight removed pose by pose (issue 37, item 4): undeclared, the moment's error stands
/// far above its floor; declared in the sidecar (`[rig] weight_removed = "pose_by_pose"`), the
/// convention governs the comparison over the scene's `[run] tare` and the moment comes to its
/// floor. An unknown convention is refused with the sidecar and the key named.
#[test]
fn the_sidecar_says_how_the_weight_was_removed() {
    let Some(py) = rig_python() else { return };
    let moment = |declare: bool| -> (f64, f64) {
        let dir = temp_dir(&format!("pose-{declare}"));
        let mut args = vec!["--seed", "45", "--weight-removed", "pose"];
        if declare {
            args.push("--declare-weight-removed");
        }
        let (sidecar, scene) = generate_rig(&py, &dir, &args);
        let m = flapsim::measure::spec::load(&sidecar).unwrap();
        let s = flapsim::scene::Scene::load(&scene).unwrap();
        let b = flapsim::compare::baseline(&s, &m).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        (b.normalized_errors()[2].1, b.floor[2])
    };
    let (undeclared, floor) = moment(false);
    assert!(undeclared > 5.0 * floor, "{undeclared} against {floor}");
    let (declared, floor) = moment(true);
    assert!(declared < 1.3 * floor, "{declared} against {floor}");

    let dir = temp_dir("pose-unknown");
    let (sidecar, _) = generate_rig(&py, &dir, &["--seed", "45", "--wingbeats", "2"]);
    let text = std::fs::read_to_string(&sidecar)
        .unwrap()
        .replace("[rig]\n", "[rig]\nweight_removed = \"sideways\"\n");
    std::fs::write(&sidecar, text).unwrap();
    let e = flapsim::measure::spec::load(&sidecar)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("measurement.toml")
            && e.contains("rig.weight_removed")
            && e.contains("pose_by_pose"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The moment taken about another point than the tether's (issue 37, item 4): declared in the
/// sidecar (`[rig] moment_reference_m`), the moment comes to its floor; a reference point that
/// cannot be fitted (no moment column) is refused with the sidecar and the key named.
#[test]
fn the_moment_reference_is_a_convention_of_the_sidecar() {
    let Some(py) = rig_python() else { return };
    let dir = temp_dir("moment-reference");
    let args = ["--seed", "46", "--moment-reference-m", "0.004", "-0.003"];
    let (sidecar, scene) = generate_rig(
        &py,
        &dir,
        &[&args[..], &["--declare-moment-reference"]].concat(),
    );
    let m = flapsim::measure::spec::load(&sidecar).unwrap();
    assert_eq!(m.rig.moment_reference, Some([0.004, -0.003]));
    let s = flapsim::scene::Scene::load(&scene).unwrap();
    let b = flapsim::compare::baseline(&s, &m).unwrap();
    let (declared, floor) = (b.normalized_errors()[2].1, b.floor[2]);
    // measured: 0.033 against a floor of 0.031 (0.337 undeclared)
    assert!(declared < 1.3 * floor, "{declared} against {floor}");
    let text = std::fs::read_to_string(&sidecar).unwrap();
    let forces = dir.join("forces.csv");
    let csv = std::fs::read_to_string(&forces).unwrap();
    let without_moment: String = csv
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head).to_string() + "\n")
        .collect();
    std::fs::write(&forces, without_moment).unwrap();
    std::fs::write(
        &sidecar,
        format!("{text}\n[calibrate]\n\"rig.moment_reference_x_m\" = [-0.02, 0.02]\n"),
    )
    .unwrap();
    let e = flapsim::measure::spec::load(&sidecar)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("measurement.toml")
            && e.contains("rig.moment_reference_x_m")
            && e.contains("moment"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
