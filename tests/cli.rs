//! End-to-end tests of the `flapsim` command (issue 2): every shipped scene runs and writes its
//! files; every kind of bad scene gets one clear message and exit code 2; a run that blows up
//! exits 1 and keeps what it computed.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

fn flapsim(args: &[&str], dir: &Path) -> Output {
    common::flapsim(env!("CARGO_BIN_EXE_flapsim"), args, dir)
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flapsim-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_shipped_scene_runs_and_writes_its_files() {
    let scenes = common::repo().join("scenes");
    let mut count = 0;
    for entry in std::fs::read_dir(&scenes).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        count += 1;
        let out = temp_dir(path.file_stem().unwrap().to_str().unwrap());
        let o = flapsim(
            &[
                "run",
                path.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            &common::repo(),
        );
        assert!(
            o.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
        assert!(csv.lines().count() > 10, "{}: too few rows", path.display());
        assert!(csv.starts_with("t [s],x [m],z [m],theta_t [deg]"));
        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap())
                .unwrap();
        assert_eq!(manifest["status"], "ok");
        assert_eq!(
            manifest["rows"].as_u64().unwrap() as usize,
            csv.lines().count() - 1
        );
        for key in [
            "flapsim_version",
            "git_revision",
            "scene_hash",
            "backend_requested",
            "steps",
            "wall_time",
        ] {
            assert!(!manifest[key].is_null(), "manifest lacks {key}");
        }
        // the time-series plots sit next to the CSV and are listed in the manifest
        let free = manifest["mode"] == "free";
        for plot in ["forces.svg", "moment.svg", "phase.svg", "path.svg"] {
            let wanted = plot != "path.svg" || free;
            assert_eq!(
                out.join(plot).exists(),
                wanted,
                "{}: {plot}",
                path.display()
            );
            if wanted {
                let svg = std::fs::read_to_string(out.join(plot)).unwrap();
                assert!(svg.contains("<polyline"), "{plot}");
                let files = manifest["files"].as_array().unwrap();
                assert!(
                    files.iter().any(|f| f == plot),
                    "{plot} not in the manifest"
                );
            }
        }
    }
    assert!(count >= 2, "found {count} scenes");
}

#[test]
fn run_without_a_scene_runs_the_shipped_butterfly_from_anywhere() {
    let dir = temp_dir("default");
    let o = flapsim(&["run", "--out", "o"], &dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m = std::fs::read_to_string(dir.join("o/manifest.json")).unwrap();
    assert!(m.contains("butterfly_senda"));
}

#[test]
fn check_prints_the_resolved_scene_and_help_exists_everywhere() {
    let o = flapsim(&["check", "scenes/butterfly_senda.toml"], &common::repo());
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    let (first, resolved) = text.split_once('\n').unwrap();
    assert!(first.ends_with("valid"), "{text}");
    // the resolved scene is TOML in SI units, with the derived quantities
    let doc: toml::Table = resolved.parse().unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(doc["kinematics"]["frequency_hz"].as_float(), Some(6.0));
    let derived = &doc["derived"];
    // Table 1 of seed 000: 0.095 + 0.105 + 2 x 0.019 g
    let mass = derived["total_mass_kg"].as_float().unwrap();
    assert!((mass - 0.238e-3).abs() < 1e-12, "{mass}");
    assert_eq!(derived["strips_per_wing"].as_integer(), Some(20));
    assert!((derived["wing_area_m2"].as_float().unwrap() - 0.118e-2).abs() < 1e-5);
    for args in [
        vec!["--help"],
        vec!["run", "--help"],
        vec!["check", "--help"],
    ] {
        let o = flapsim(&args, &common::repo());
        assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("Usage"));
    }
    let o = flapsim(&["frobnicate"], &common::repo());
    assert_eq!(o.status.code(), Some(2));
}

/// Runs a bad scene and returns stderr after checking exit code 2 and no panic.
fn rejected(name: &str, text: &str) -> String {
    let dir = temp_dir(name);
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    for cmd in ["run", "check"] {
        let o = flapsim(
            &[cmd, file.to_str().unwrap(), "--out", "o"][..if cmd == "run" { 4 } else { 2 }],
            &dir,
        );
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(o.status.code(), Some(2), "{name} ({cmd}): {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(
            err.contains(&format!("{name}.toml")),
            "{name}: message names no file: {err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{name}: one message: {err}");
    }
    let o = flapsim(&["check", file.to_str().unwrap()], &dir);
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// The message names the line (of `needle` in the text) and column.
fn names_line(err: &str, name: &str, text: &str, needle: &str) {
    let line = text
        .lines()
        .position(|l| l.contains(needle))
        .expect("needle in text")
        + 1;
    assert!(
        err.contains(&format!("{name}.toml:{line}:")),
        "{name}: expected line {line}: {err}"
    );
}

#[test]
fn syntax_error_names_line_and_column() {
    let text = common::butterfly_text().replace("strips = 20", "strips = = 20");
    let err = rejected("syntax", &text);
    names_line(&err, "syntax", &text, "strips = = 20");
}

#[test]
fn unknown_field_is_named() {
    let text = common::butterfly_text().replace("strips = 20", "strips = 20\ncolour = \"blue\"");
    let err = rejected("unknown", &text);
    assert!(err.contains("unknown field `colour`"), "{err}");
    names_line(&err, "unknown", &text, "colour");
}

#[test]
fn missing_field_is_named() {
    let text = common::edited(&[("wing.strips", None)]);
    let err = rejected("missing", &text);
    assert!(err.contains("missing field `strips`"), "{err}");
}

#[test]
fn wrong_type_is_named() {
    let text = common::butterfly_text().replace("strips = 20", "strips = \"twenty\"");
    let err = rejected("wrongtype", &text);
    assert!(err.contains("invalid type"), "{err}");
    names_line(&err, "wrongtype", &text, "\"twenty\"");
}

#[test]
fn out_of_range_values_name_field_line_and_range() {
    let cases: [(&str, &str, &str, &str); 7] = [
        // a mass has a physical upper bound too (scene::validate's limits)
        ("negmass", "body.thorax.mass_kg", "-1.0", "in (0, 1000]"),
        ("zeromass", "wing.mass_kg", "0.0", "in (0, 1000]"),
        ("nanmass", "body.abdomen.mass_kg", "nan", "finite"),
        ("infspeed", "flow.speed_m_s", "inf", "finite"),
        ("zerostrips", "wing.strips", "0", "[1, 10000]"),
        (
            "badspacing",
            "wing.strip_spacing",
            "\"spiral\"",
            "expected \"uniform\" or \"cosine\"",
        ),
        ("bigstep", "run.dt_s", "1.0", "no larger than the run"),
    ];
    for (name, field, value, expect) in cases {
        let text = common::edited(&[(field, Some(value))]);
        let err = rejected(name, &text);
        assert!(err.contains(&format!("field `{field}`")), "{name}: {err}");
        assert!(err.contains(expect), "{name}: expected '{expect}': {err}");
        // the line is the first one holding the key after its table's header
        let (table, key) = field.rsplit_once('.').unwrap();
        let header = text
            .lines()
            .position(|l| l.trim() == format!("[{table}]"))
            .unwrap();
        let line = header
            + text
                .lines()
                .skip(header)
                .position(|l| l.trim_start().starts_with(key))
                .unwrap()
            + 1;
        assert!(
            err.contains(&format!(":{line}:")),
            "{name}: expected line {line}: {err}"
        );
    }
}

#[test]
fn empty_and_self_crossing_planforms_are_rejected() {
    let empty = common::edited(&[("wing.planform.points_m", Some("[]"))]);
    let err = rejected("emptyplanform", &empty);
    assert!(
        err.contains("wing.planform.points_m") && err.contains("at least 3 points"),
        "{err}"
    );
    let bowtie = common::edited(&[(
        "wing.planform.points_m",
        Some("[[0.0, 0.0], [0.01, 0.05], [0.0, 0.05], [0.01, 0.0]]"),
    )]);
    let err = rejected("bowtie", &bowtie);
    assert!(err.contains("crosses itself"), "{err}");
}

#[test]
fn a_diverging_run_exits_1_and_keeps_the_rows_before_the_failure() {
    // vanishing masses with large steps make the free flight's RK4 blow up within a few steps
    let text = common::edited(&[
        ("run.mode", Some("\"free\"")),
        ("run.dt_s", Some("0.02")),
        ("run.cycles", Some("10")),
        ("body.thorax.mass_kg", Some("1e-9")),
        ("body.abdomen.mass_kg", Some("1e-9")),
        ("wing.mass_kg", Some("1e-9")),
        ("aero.effects.added_mass", Some("false")),
    ]);
    let dir = temp_dir("diverge");
    std::fs::write(dir.join("diverge.toml"), &text).unwrap();
    let o = flapsim(&["run", "diverge.toml", "--out", "o"], &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("non-finite at t =") && err.contains("coordinate"),
        "{err}"
    );
    let csv = std::fs::read_to_string(dir.join("o/timeseries.csv")).unwrap();
    assert!(csv.lines().count() >= 2, "rows before the failure are kept");
    let m = std::fs::read_to_string(dir.join("o/manifest.json")).unwrap();
    assert!(m.contains("\"failed\""));
}

#[test]
fn bench_quick_prints_a_table_and_writes_json() {
    let dir = temp_dir("bench");
    let json = dir.join("b.json");
    let o = flapsim(
        &["bench", "--quick", "--out", json.to_str().unwrap()],
        &common::repo(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("pairs/s") && table.contains("peak"),
        "{table}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("b.json")).unwrap()).unwrap();
    assert!(report["peak"]["gflops"].as_f64().unwrap() > 0.0);
    let rows = report["throughput"].as_array().unwrap();
    assert!(
        rows.iter()
            .any(|r| r["backend"].as_str().unwrap().starts_with("cpu-fast")
                && r["pairs_per_s"].as_f64().is_some())
    );
    assert!(!report["step_calls"].as_array().unwrap().is_empty());
    // the vortex runs are the shipped scenes, found from the repository root
    let runs = report["vortex_runs"].as_array().unwrap();
    assert!(
        runs.iter()
            .any(|r| r["note"].is_null() && r["steps"].as_u64().unwrap() > 10),
        "{runs:?}"
    );
    // sweep throughput on one worker and on every core; the GPU case (software adapter) batched
    // and not, skipped only where there is no adapter
    let sweeps = report["sweeps"].as_array().unwrap();
    assert!(sweeps.len() >= 4, "{sweeps:?}");
    for r in sweeps {
        let ran = r["note"].is_null() && r["runs_per_s_per_core"].as_f64().unwrap() > 0.0;
        if r["backend"] == "scene's" {
            assert!(ran, "{r:?}");
        } else {
            assert!(
                ran || r["note"].as_str().unwrap().starts_with("skipped"),
                "{r:?}"
            );
        }
    }
    let gpu_rows = sweeps
        .iter()
        .filter(|r| r["backend"] == "gpu-software" && r["note"].is_null());
    for r in gpu_rows {
        // batched rows say how many calls a dispatch served; unbatched ones do not
        assert_eq!(
            r["gpu_batch"].as_bool().unwrap(),
            r["calls_per_dispatch"].is_number(),
            "{r:?}"
        );
    }
    assert!(table.contains("runs/s/core"), "{table}");
}

/// `flapsim check` shows the vortex method's settings as the solver gets them, the remeshing of
/// the old wake with its default interval included, and leaves out the options not set.
#[test]
fn check_shows_the_vortex_settings() {
    let shipped = common::repo().join("scenes/butterfly_vortex.toml");
    let text = std::fs::read_to_string(&shipped).unwrap();
    let remeshed = common::edit_text(
        &text,
        &[
            ("aero.vortex.particle_after_rows", Some("10")),
            ("aero.vortex.particle_remesh_m", Some("4.0e-3")),
        ],
    );
    let dir = temp_dir("check-vortex");
    let file = dir.join("remeshed.toml");
    std::fs::write(&file, remeshed).unwrap();
    let o = flapsim(&["check", file.to_str().unwrap()], &dir);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    let (_, body) = out.split_once('\n').unwrap();
    let resolved: toml::Table = body.parse().expect("check prints TOML");
    let vortex = &resolved["aero"]["vortex"];
    assert_eq!(vortex["core_model"].as_str(), Some("lamb_oseen"));
    assert_eq!(vortex["max_wake_rows"].as_integer(), Some(80));
    assert_eq!(vortex["particle_after_rows"].as_integer(), Some(10));
    assert_eq!(vortex["particle_remesh_m"].as_float(), Some(4e-3));
    assert_eq!(vortex["particle_remesh_every"].as_integer(), Some(4));
    let o = flapsim(&["check", shipped.to_str().unwrap()], &common::repo());
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    let (_, body) = out.split_once('\n').unwrap();
    let resolved: toml::Table = body.parse().unwrap();
    let vortex = resolved["aero"]["vortex"].as_table().unwrap();
    assert!(!vortex.contains_key("particle_remesh_m") && !vortex.contains_key("far_field_theta"));
}

/// `flapsim check` warns, on stderr and without failing, of a vortex lattice whose tip strip's
/// last collocation point lies inside the wake core of its trailing edge (the butterfly outline
/// with its slanted tip: docs/VORTEX.md, the trailing-edge line's core); the shipped vortex
/// butterfly, its tip cut square, gets no warning.
#[test]
fn check_warns_of_a_tip_strip_inside_the_wake_core() {
    let shipped = common::repo().join("scenes/butterfly_vortex.toml");
    let o = flapsim(&["check", shipped.to_str().unwrap()], &common::repo());
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!err.contains("warning:"), "{err}");
    let text = std::fs::read_to_string(&shipped).unwrap();
    let slanted = text.replace("  [-0.10, 1.00],", "  [-0.10, 0.98],");
    assert_ne!(slanted, text, "the outline's trailing tip corner");
    let dir = temp_dir("slanted-tip");
    let file = dir.join("slanted.toml");
    std::fs::write(&file, slanted).unwrap();
    let o = flapsim(&["check", file.to_str().unwrap()], &dir);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(err.matches("warning: wing ").count(), 2, "{err}");
    assert!(
        err.contains("strip(s) 19 lies within the wake core"),
        "{err}"
    );
    // `run` warns before the run starts (ahead of its summary line) and does not repeat the
    // warning at the end; the manifest keeps it (one wingbeat of 10 steps)
    let short = std::fs::read_to_string(&file)
        .unwrap()
        .replace("cycles = 3", "cycles = 1")
        .replace(
            "dt_s = 2.0833333333333333e-3",
            "dt_s = 1.6666666666666666e-2",
        );
    std::fs::write(&file, &short).unwrap();
    let out = dir.join("out");
    let o = flapsim(
        &[
            "run",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
            file.to_str().unwrap(),
        ],
        &dir,
    );
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{err}");
    assert_eq!(err.matches("warning: wing ").count(), 2, "{err}");
    let summary = err
        .find("butterfly_vortex: 11 rows")
        .expect("the run's summary line");
    assert!(err.find("warning: wing ").unwrap() < summary, "{err}");
    let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    assert_eq!(manifest.matches("lies within the wake core").count(), 2);
}

#[test]
fn a_successful_vortex_run_prints_no_error_lines_without_a_runtime_directory() {
    // the engine probes the GPU adapters (backend "auto"); without XDG_RUNTIME_DIR the Wayland
    // client library behind the Vulkan loader used to print an `error:` line on each probe
    let dir = temp_dir("no-runtime-dir");
    let mut doc = common::cheap_vortex_butterfly();
    doc["run"]["cycles"] = toml_edit::value(0.25);
    doc["run"]["backend"] = toml_edit::value("auto");
    let scene = dir.join("vortex.toml");
    std::fs::write(&scene, doc.to_string()).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_flapsim"))
        .args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ])
        .env_remove("XDG_RUNTIME_DIR")
        .current_dir(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let errors: Vec<&str> = stderr
        .lines()
        .filter(|l| l.to_ascii_lowercase().contains("error"))
        .collect();
    assert!(errors.is_empty(), "a successful run printed: {errors:?}");
}
