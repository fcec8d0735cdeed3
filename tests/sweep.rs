//! Parameter sweeps (issue 7): sampling, scene edits by dotted path, figures, and the
//! end-to-end guarantees: a killed sweep resumed gives the rows of an uninterrupted one, shards
//! merged equal the unsharded sweep, and an invalid value fails only its own run.

mod common;

use flapsim::scene::edit;
use flapsim::sweep::spec::{SweepSpec, latin_hypercube};
use flapsim::sweep::{Shard, Sweep};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flapsim-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn flapsim(args: &[&str], dir: &Path) -> Output {
    common::flapsim(env!("CARGO_BIN_EXE_flapsim"), args, dir)
}

/// Runs a sweep into `dir/out`, asserts it succeeded, and returns its rows.
fn sweep_rows(sweep: &Path, out: &str, dir: &Path) -> Vec<Vec<String>> {
    let o = flapsim(
        &["sweep", sweep.to_str().unwrap(), "--out", out, "--quiet"],
        dir,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    rows_without_timing(&dir.join(out).join("runs.csv"))
}

/// Writes `base.toml` (the butterfly with `edits`) and `sweep.toml` (`body`, with `base`
/// pointing at it) into `dir`.
fn write_sweep(dir: &Path, edits: &[(&str, Option<&str>)], body: &str) -> PathBuf {
    std::fs::write(dir.join("base.toml"), common::edited(edits)).unwrap();
    let path = dir.join("sweep.toml");
    std::fs::write(&path, format!("base = \"base.toml\"\n{body}")).unwrap();
    path
}

/// The rows of a runs CSV, sorted by run id, without the wall-time column (timing is not a
/// result).
fn rows_without_timing(path: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    assert_eq!(header.last().unwrap(), "wall_s [s]");
    let mut rows: Vec<Vec<String>> = r
        .records()
        .map(|x| {
            let x = x.unwrap();
            x.iter().take(x.len() - 1).map(str::to_string).collect()
        })
        .collect();
    rows.sort_by_key(|f| f[0].parse::<usize>().unwrap());
    rows
}

const TWO_BY_THREE: &str = r#"
method = "grid"
keep = ["lift_mean", "drag_amplitude", "muscle_power_mean"]
[[parameter]]
path = "kinematics.theta_t.constant_deg"
values = [10.0, 31.0]
[[parameter]]
path = "kinematics.beta.fourier_deg.cos[0]"
from = 45.0
to = 55.0
count = 3
"#;

#[test]
fn a_grid_is_the_product_with_the_first_parameter_slowest() {
    let dir = temp_dir("grid");
    let spec = SweepSpec::load(&write_sweep(&dir, &[], TWO_BY_THREE)).unwrap();
    let runs: Vec<(f64, f64)> = spec
        .runs
        .iter()
        .map(|r| (r[0].as_float().unwrap(), r[1].as_float().unwrap()))
        .collect();
    assert_eq!(
        runs,
        vec![
            (10.0, 45.0),
            (10.0, 50.0),
            (10.0, 55.0),
            (31.0, 45.0),
            (31.0, 50.0),
            (31.0, 55.0)
        ]
    );
}

#[test]
fn a_list_zips_and_rejects_unequal_lengths_with_the_place() {
    let dir = temp_dir("list");
    let body = r#"
method = "list"
[[parameter]]
path = "kinematics.theta_t.constant_deg"
values = [10.0, 20.0, 30.0]
[[parameter]]
path = "flow.speed_m_s"
values = [0.5, 1.0]
"#;
    let err = SweepSpec::load(&write_sweep(&dir, &[], body))
        .unwrap_err()
        .to_string();
    assert!(err.contains("sweep.toml:9:"), "{err}");
    assert!(err.contains("parameter[1].values"), "{err}");
    assert!(err.contains("expected 3 values"), "{err}");
    let ok = body.replace("[0.5, 1.0]", "[0.5, 1.0, 2.0]");
    let spec = SweepSpec::load(&write_sweep(&dir, &[], &ok)).unwrap();
    assert_eq!(spec.runs.len(), 3);
    assert_eq!(spec.runs[2][1].as_float(), Some(2.0));
}

#[test]
fn a_latin_hypercube_fills_every_stratum_once_and_repeats_with_its_seed() {
    let ranges = [(0.0, 1.0), (10.0, 30.0), (-5.0, 5.0)];
    let n = 17;
    let a = latin_hypercube(&ranges, n, 7);
    assert_eq!(a, latin_hypercube(&ranges, n, 7));
    assert_ne!(a, latin_hypercube(&ranges, n, 8));
    for (p, (lo, hi)) in ranges.iter().enumerate() {
        let mut strata: Vec<usize> = a
            .iter()
            .map(|row| (((row[p] - lo) / (hi - lo)) * n as f64).floor() as usize)
            .collect();
        strata.sort();
        assert_eq!(strata, (0..n).collect::<Vec<_>>(), "parameter {p}");
    }
}

#[test]
fn bad_sweep_files_name_the_file_the_place_and_what_was_expected() {
    let dir = temp_dir("bad");
    let cases = [
        (
            "method = \"random\"\n[[parameter]]\npath = \"run.dt_s\"\nvalues = [1e-3]\n",
            "unknown method",
        ),
        (
            "[[parameter]]\npath = \"run..dt_s\"\nvalues = [1e-3]\n",
            "dotted scene path",
        ),
        ("[[parameter]]\npath = \"run.dt_s\"\n", "expected either"),
        (
            "method = \"latin_hypercube\"\nsamples = 4\n[[parameter]]\npath = \"run.dt_s\"\nmin = 2.0\nmax = 1.0\n",
            "min < max",
        ),
        (
            "[[parameter]]\npath = \"run.dt_s\"\nvalues = [1e-3]\nstep = 2\n",
            "unknown field",
        ),
    ];
    for (body, want) in cases {
        let err = SweepSpec::load(&write_sweep(&dir, &[], body))
            .unwrap_err()
            .to_string();
        assert!(err.contains("sweep.toml:"), "{body}: {err}");
        assert!(err.contains(want), "{body}: {err}");
    }
    // a base scene that is not there, named with the place in the sweep file
    let missing = dir.join("missing.toml");
    std::fs::write(
        &missing,
        "base = \"nowhere.toml\"\n[[parameter]]\npath = \"run.dt_s\"\nvalues = [1e-3]\n",
    )
    .unwrap();
    let err = SweepSpec::load(&missing).unwrap_err().to_string();
    assert!(
        err.contains("missing.toml:1:") && err.contains("nowhere.toml"),
        "{err}"
    );
    let spec = SweepSpec::load(&write_sweep(
        &dir,
        &[],
        "keep = [\"floquet_margin\"]\n[[parameter]]\npath = \"run.dt_s\"\nvalues = [1e-3]\n",
    ))
    .unwrap();
    let err = Sweep::new(spec).err().unwrap().to_string();
    assert!(
        err.contains("keep") && err.contains("stability_margin"),
        "{err}"
    );
}

/// A float field written as an integer (`cycles = 3`) takes a fractional value through an edit
/// (written as a float, the scene validates); an integer field (`wing.strips`) refuses one with
/// the edit's words, naming the path.
#[test]
fn an_edited_scene_takes_a_fraction_where_the_field_is_a_float() {
    let base = common::butterfly_text();
    assert!(
        base.contains("\ncycles = 3"),
        "the base writes cycles as an integer"
    );
    let f = |x: f64| toml::Value::Float(x);
    let path = Path::new("base.toml");
    let (scene, text) = edit::edited_scene(path, &base, &[("run.cycles", &f(0.5))]).unwrap();
    assert!(text.contains("cycles = 0.5"), "{text}");
    assert!((scene.duration_s * scene.frequency_hz - 0.5).abs() < 1e-12);
    let err = edit::edited_scene(path, &base, &[("wing.strips", &f(12.5))]).unwrap_err();
    assert!(
        matches!(
            &err,
            edit::EditedSceneError::Edit(edit::EditError::NotAnInteger { value: 12.5, .. })
        ),
        "{err}"
    );
    assert!(
        err.to_string().contains("`wing.strips` is an integer"),
        "{err}"
    );
}

#[test]
fn edits_set_nested_indexed_and_missing_fields_and_keep_integers_integers() {
    let base = common::butterfly_text();
    let f = |x: f64| toml::Value::Float(x);
    let text = edit::apply(
        &base,
        &[
            ("kinematics.beta.fourier_deg.cos[0]", &f(42.0)),
            ("wing.strips", &f(12.0)),
            ("aero.effects.damming.on", &toml::Value::Boolean(true)),
        ],
    )
    .unwrap();
    let scene = common::scene(&text);
    assert_eq!(scene.wing.strips, 12);
    assert!(text.contains("# Table 1, m_Bt"), "comments survive");
    let doc: toml::Table = text.parse().unwrap();
    assert_eq!(
        doc["kinematics"]["beta"]["fourier_deg"]["cos"][0].as_float(),
        Some(42.0)
    );
    assert!(doc["wing"]["strips"].is_integer());
    assert_eq!(
        doc["aero"]["effects"]["damming"]["on"].as_bool(),
        Some(true)
    );
    // the errors are typed, and their words name the path and what is wrong
    let err = edit::apply(&base, &[("wing.strips", &f(12.5))]).unwrap_err();
    assert!(
        matches!(err, edit::EditError::NotAnInteger { value: 12.5, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("integer"), "{err}");
    let err = edit::apply(&base, &[("kinematics.beta.fourier_deg.cos[3]", &f(1.0))]).unwrap_err();
    assert!(
        matches!(err, edit::EditError::IndexOutOfRange { index: 3, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("no [3]"), "{err}");
    let err = edit::apply(&base, &[("run.dt_s.x", &f(1.0))]).unwrap_err();
    assert!(matches!(err, edit::EditError::NotATable { .. }), "{err}");
    assert!(err.to_string().contains("not a table"), "{err}");
}

#[test]
fn shards_partition_the_runs() {
    let shards: Vec<Shard> = (0..3)
        .map(|k| Shard::parse(&format!("{k}/3")).unwrap())
        .collect();
    for id in 0..20 {
        assert_eq!(shards.iter().filter(|s| s.owns(id)).count(), 1);
    }
    for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
}

/// The last-wingbeat mean lift computed here from `flapsim run`'s CSV, independently of the
/// sweep's figure code, equals the sweep's `lift_mean` of the same scene.
#[test]
fn a_figure_is_the_last_wingbeat_of_the_run_it_names() {
    let dir = temp_dir("figure");
    let sweep = write_sweep(
        &dir,
        &[],
        "keep = [\"lift_mean\", \"muscle_power_mean\", \"froude_efficiency\"]\n[[parameter]]\npath = \"kinematics.theta_t.constant_deg\"\nvalues = [25.0]\n",
    );
    let row = &sweep_rows(&sweep, "sw", &dir)[0];
    let lift_mean: f64 = row[4].parse().unwrap();
    let power: f64 = row[5].parse().unwrap();
    assert!(power > 0.0, "flapping costs the muscles power: {power}");
    assert!(
        !row[6].is_empty(),
        "1 m/s of flow: a Froude efficiency is defined"
    );

    std::fs::write(
        dir.join("one.toml"),
        common::edited(&[("kinematics.theta_t.constant_deg", Some("25.0"))]),
    )
    .unwrap();
    let out = flapsim(&["run", "one.toml", "--out", "one", "--quiet"], &dir);
    assert!(out.status.success());
    let mut r = csv::Reader::from_path(dir.join("one/timeseries.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let ti = h.iter().position(|c| c.starts_with("t ")).unwrap();
    let li = h.iter().position(|c| c.starts_with("lift")).unwrap();
    let rows: Vec<(f64, f64)> = r
        .records()
        .map(|x| {
            let x = x.unwrap();
            (x[ti].parse().unwrap(), x[li].parse().unwrap())
        })
        .collect();
    let end = rows.last().unwrap().0;
    let period = 1.0 / 6.0;
    let window: Vec<f64> = rows
        .iter()
        .filter(|(t, _)| *t >= end - period - 1e-9 && *t < end - 1e-9)
        .map(|p| p.1)
        .collect();
    let expected = window.iter().sum::<f64>() / window.len() as f64;
    assert!(
        (lift_mean - expected).abs() <= 1e-9 * expected.abs().max(1e-12),
        "{lift_mean} vs {expected}"
    );
}

#[test]
fn shards_merged_equal_the_unsharded_sweep() {
    let dir = temp_dir("shards");
    let sweep = write_sweep(&dir, &[], TWO_BY_THREE);
    let s = sweep.to_str().unwrap();
    let whole = flapsim(&["sweep", s, "--out", "whole", "--quiet"], &dir);
    assert!(
        whole.status.success(),
        "{}",
        String::from_utf8_lossy(&whole.stderr)
    );
    assert!(
        dir.join("whole/plots/lift_mean.svg").exists(),
        "the heat map of two parameters"
    );
    for k in 0..4 {
        let shard = format!("{k}/4");
        let out = flapsim(
            &["sweep", s, "--out", "sharded", "--shard", &shard, "--quiet"],
            &dir,
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let out = flapsim(&["sweep-merge", s, "--out", "sharded"], &dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        rows_without_timing(&dir.join("sharded/runs.csv")),
        rows_without_timing(&dir.join("whole/runs.csv"))
    );
    let jsonl = std::fs::read_to_string(dir.join("sharded/runs.jsonl")).unwrap();
    assert_eq!(jsonl.lines().count(), 6);
    // with a shard's file lost, the merge keeps the rest and names the missing run
    std::fs::remove_file(dir.join("sharded/runs-shard-2-of-4.csv")).unwrap();
    let out = flapsim(&["sweep-merge", s, "--out", "sharded"], &dir);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("1 of 6 runs are in no shard") && err.contains(": 2\n"),
        "{err}"
    );
    assert_eq!(rows_without_timing(&dir.join("sharded/runs.csv")).len(), 5);
}

#[test]
fn an_invalid_value_fails_its_run_only_and_the_sweep_finishes() {
    let dir = temp_dir("invalid");
    let body = r#"
keep = ["lift_mean"]
[[parameter]]
path = "wing.strips"
values = [6, -3, 10]
"#;
    let sweep = write_sweep(&dir, &[], body);
    let out = flapsim(
        &["sweep", sweep.to_str().unwrap(), "--out", "sw", "--quiet"],
        &dir,
    );
    assert_eq!(
        out.status.code(),
        Some(1),
        "a failed run makes the exit code 1"
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("1 of 3 runs failed"), "{stderr}");
    let rows = rows_without_timing(&dir.join("sw/runs.csv"));
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[0][1], "ok");
    assert_eq!(rows[2][1], "ok");
    assert_eq!(rows[1][1], "failed");
    assert!(
        rows[1][2].contains("wing.strips") && rows[1][2].contains("base.toml"),
        "{:?}",
        rows[1]
    );
    assert!(rows[1][4].is_empty(), "no figure for a failed run");
    let line = std::fs::read_to_string(dir.join("sw/plots/lift_mean.svg")).unwrap();
    assert!(line.contains("<polyline"), "one parameter: a line plot");
    // the two good runs differ: the strip count does change the answer a little
    assert_ne!(rows[0][4], rows[2][4]);
}

#[test]
fn a_sweep_killed_mid_way_and_resumed_gives_the_uninterrupted_rows() {
    let dir = temp_dir("resume");
    // runs of about a second each (10 us steps), one worker: the kill lands mid-sweep
    let body = r#"
keep = ["lift_mean", "moment_amplitude"]
[[parameter]]
path = "kinematics.theta_t.constant_deg"
values = [0.0, 8.0, 16.0, 24.0, 32.0, 40.0]
"#;
    let sweep = write_sweep(&dir, &[("run.dt_s", Some("1e-5"))], body);
    let s = sweep.to_str().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_flapsim"))
        .args(["sweep", s, "--out", "killed", "--jobs", "1", "--quiet"])
        .current_dir(&dir)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let csv = dir.join("killed/runs.csv");
    let start = Instant::now();
    let finished = || {
        std::fs::read_to_string(&csv)
            .map(|t| t.lines().count().saturating_sub(1))
            .unwrap_or(0)
    };
    while finished() < 2 && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(
        child.try_wait().unwrap().is_none(),
        "the sweep ended before it could be killed"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = finished();
    assert!((2..6).contains(&kept), "{kept} rows survived the kill");

    // without --resume the finished rows are never overwritten
    let out = flapsim(&["sweep", s, "--out", "killed", "--quiet"], &dir);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));
    assert_eq!(finished(), kept);

    let out = flapsim(
        &["sweep", s, "--out", "killed", "--resume", "--quiet"],
        &dir,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&format!("{kept} already done")), "{stderr}");
    let out = flapsim(&["sweep", s, "--out", "whole", "--quiet"], &dir);
    assert!(out.status.success());
    let resumed = rows_without_timing(&csv);
    assert_eq!(resumed.len(), 6);
    assert_eq!(resumed, rows_without_timing(&dir.join("whole/runs.csv")));
    let jsonl = std::fs::read_to_string(dir.join("killed/runs.jsonl")).unwrap();
    let mut ids: Vec<u64> = jsonl
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["run"]
                .as_u64()
                .unwrap()
        })
        .collect();
    ids.sort();
    assert_eq!(ids, (0..6).collect::<Vec<u64>>(), "one JSON line per run");
}

#[test]
fn resume_refuses_a_table_of_another_sweep() {
    let dir = temp_dir("other");
    let sweep = write_sweep(&dir, &[], TWO_BY_THREE);
    let s = sweep.to_str().unwrap();
    assert!(
        flapsim(&["sweep", s, "--out", "sw", "--quiet"], &dir)
            .status
            .success()
    );
    let changed = TWO_BY_THREE.replace("[10.0, 31.0]", "[12.0, 31.0]");
    let sweep = write_sweep(&dir, &[], &changed);
    let out = flapsim(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            "sw",
            "--resume",
            "--quiet",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("runs.csv") && err.contains("not this sweep's"),
        "{err}"
    );
}

/// A sweep against a measurement: synthetic data made with the simple method's C_n = 2, a model
/// swept over three C_n; the comparison error is smallest at the value the data was made with.
/// (A kinematic parameter would not do: the comparison drives the model with the measured
/// kinematics.)
#[test]
fn a_sweep_with_a_measurement_finds_the_coefficient_the_data_was_made_with() {
    let dir = temp_dir("measured");
    std::fs::write(dir.join("truth.toml"), common::butterfly_text()).unwrap();
    let out = flapsim(
        &["synth", "truth.toml", "--out", "data", "--wingbeats", "4"],
        &dir,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let body = r#"
measurement = "data/measurement.toml"
keep = ["nrmse_lift", "nrmse_drag", "lift_mean"]
[[parameter]]
path = "aero.c_n"
values = [1.5, 2.0, 2.5]
"#;
    let sweep = write_sweep(&dir, &[], body);
    let rows = sweep_rows(&sweep, "sw", &dir);
    let nrmse: Vec<f64> = rows.iter().map(|r| r[4].parse().unwrap()).collect();
    assert!(nrmse[1] < nrmse[0] && nrmse[1] < nrmse[2], "{nrmse:?}");
    assert!(
        nrmse[1] < 0.1,
        "at the true C_n only noise and instrument remain: {nrmse:?}"
    );
    // a channel the measurement lacks is refused before any run
    let sweep = write_sweep(&dir, &[], &body.replace("nrmse_drag", "nrmse_p_blue"));
    let out = flapsim(
        &["sweep", sweep.to_str().unwrap(), "--out", "sw2", "--quiet"],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nrmse_p_blue"));
}

#[test]
fn every_shipped_sweep_runs() {
    let dir = temp_dir("shipped");
    let mut count = 0;
    for entry in std::fs::read_dir(common::repo().join("sweeps")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        let out = flapsim(
            &["sweep", path.to_str().unwrap(), "--out", &name, "--quiet"],
            &dir,
        );
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(dir.join(&name).join("runs.csv").exists());
        count += 1;
    }
    assert!(count >= 1);
}

/// On a GPU (here the software adapter) a sweep's runs share one device, and the engine calls
/// of runs running at the same time go out batched, several problems in one dispatch: two runs
/// at a time, batched (the default) or not, give the rows one at a time gives, and the batched
/// sweep did put more than one call in some dispatch.
#[test]
fn gpu_runs_batched_or_not_give_the_rows_of_runs_one_at_a_time() {
    if flapsim::induced::Engine::new(flapsim::induced::Backend::GpuSoftware).is_err() {
        if std::env::var("FLAPSIM_REQUIRE_GPU").is_ok_and(|v| v == "1") {
            panic!("FLAPSIM_REQUIRE_GPU=1 but no software adapter");
        }
        eprintln!("skipped: no GPU adapter; tools/setup.sh installs lavapipe");
        return;
    }
    let dir = temp_dir("gpu");
    let mut doc = common::cheap_vortex_butterfly();
    doc["run"]["backend"] = toml_edit::value("gpu-software");
    doc["run"]["cycles"] = toml_edit::value(1.0);
    std::fs::write(dir.join("base.toml"), doc.to_string()).unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        "base = \"base.toml\"\nkeep = [\"lift_mean\", \"drag_mean\"]\n[[parameter]]\npath = \"kinematics.theta_t.constant_deg\"\nvalues = [10.0, 20.0, 30.0, 40.0]\n",
    )
    .unwrap();
    let s = dir.join("sweep.toml");
    let mut batch_lines = Vec::new();
    for (out, jobs, wait) in [("one", "1", "2"), ("two", "2", "2"), ("alone", "2", "0")] {
        let o = flapsim(
            &[
                "sweep",
                s.to_str().unwrap(),
                "--out",
                out,
                "--jobs",
                jobs,
                "--gpu-batch-wait-ms",
                wait,
                "--quiet",
            ],
            &dir,
        );
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(o.status.success(), "{err}");
        batch_lines.push(err.lines().find(|l| l.starts_with("GPU: ")).map(|l| {
            let n: Vec<u64> = l
                .split_whitespace()
                .filter_map(|w| w.parse().ok())
                .collect();
            (n[0], n[1])
        }));
    }
    let one = rows_without_timing(&dir.join("one/runs.csv"));
    assert_eq!(one.len(), 4);
    assert!(one.iter().all(|r| r[1] == "ok"));
    assert_eq!(one, rows_without_timing(&dir.join("two/runs.csv")));
    assert_eq!(one, rows_without_timing(&dir.join("alone/runs.csv")));
    let (calls, dispatches) = batch_lines[0].expect("one worker: batching on, each call alone");
    assert_eq!(calls, dispatches, "one worker has no one to batch with");
    let (calls, dispatches) = batch_lines[1].expect("the batched sweep reports its dispatches");
    assert!(
        calls > dispatches,
        "two runs at a time never shared a dispatch: {calls} calls, {dispatches} dispatches"
    );
    assert_eq!(
        batch_lines[2], None,
        "--gpu-batch-wait-ms 0 turns batching off"
    );
}

/// Stability figures: each run's orbit is searched by its `[trim]`, then its Floquet
/// multipliers. The fruit fly's periodic flight at the shipped +-70 deg stroke is unstable (a
/// negative margin, the growing pair of `flapsim stability`); at +-60 deg it carries less of its
/// weight, sinks faster and is stable (seed 002 Fig. 4: below a descent speed the flight is
/// intrinsically stable). A tethered base cannot have the figure.
#[test]
fn a_sweep_keeps_the_stability_margin_of_each_runs_orbit() {
    let dir = temp_dir("stability");
    let fly = std::fs::read_to_string(common::repo().join("scenes/fruitfly_wang_prescribed.toml"))
        .unwrap();
    std::fs::write(dir.join("base.toml"), fly).unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        "base = \"base.toml\"\nkeep = [\"stability_margin\", \"floquet_max_modulus\", \"lift_mean\"]\n[[parameter]]\npath = \"kinematics.eta.fourier_deg.cos[0]\"\nvalues = [60.0, 70.0]\n",
    )
    .unwrap();
    let rows = sweep_rows(&dir.join("sweep.toml"), "sw", &dir);
    assert_eq!(rows.len(), 2);
    let margins: Vec<f64> = rows
        .iter()
        .map(|r| {
            assert_eq!(r[1], "ok", "{r:?}");
            let margin: f64 = r[4].parse().unwrap();
            let modulus: f64 = r[5].parse().unwrap();
            assert!((margin - (1.0 - modulus)).abs() < 1e-12, "{r:?}");
            margin
        })
        .collect();
    assert!(
        margins[0] > 0.0 && margins[1] < 0.0,
        "+-60 deg stable, +-70 deg not: {margins:?}"
    );
    let bad = write_sweep(
        &dir,
        &[],
        "keep = [\"stability_margin\"]\n[[parameter]]\npath = \"run.dt_s\"\nvalues = [1e-3]\n",
    );
    let o = flapsim(
        &["sweep", bad.to_str().unwrap(), "--out", "b", "--quiet"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("[trim]"));
}

/// Every figure has its formula: on the tethered butterfly in its 1 m/s tunnel all that apply
/// are numbers, and in free flight the speeds are added.
#[test]
fn every_figure_is_computed() {
    for (text, free) in [
        (common::butterfly_text(), false),
        (
            std::fs::read_to_string(common::repo().join("scenes/butterfly_free_flight.toml"))
                .unwrap(),
            true,
        ),
    ] {
        let scene = common::scene(&text);
        let out = flapsim::sim::run::run(
            &flapsim::sim::Model::from_scene(&scene),
            &scene,
            &mut |_| {},
        );
        assert!(out.error.is_none());
        let figs = flapsim::sweep::figures::compute(&scene, &out);
        assert_eq!(
            figs.len(),
            flapsim::sweep::figures::applicable(&scene).len()
        );
        assert_eq!(figs.iter().any(|(n, _)| *n == "x_speed_mean"), free);
        for (name, v) in figs {
            // still air in the free flight: no Froude efficiency; power loading needs lift
            let undefined_here = free && (name == "froude_efficiency" || name == "power_loading");
            assert!(v.is_finite() || undefined_here, "{name} = {v}");
        }
    }
}
