//! Determinism on the CPU backends: the same scene run twice gives a byte-identical time series,
//! and a sweep run with one worker and with two gives bit-identical figures in every run (the
//! rows, ordered by run id, without the wall-time column: the rows are written as runs finish,
//! and wall time is the one column that measures the machine rather than the model).

mod common;

use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flapsim-det-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn flapsim(args: &[&str], dir: &Path) {
    let o = common::flapsim(env!("CARGO_BIN_EXE_flapsim"), args, dir);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn the_same_scene_twice_gives_the_same_bytes_on_both_cpu_backends() {
    let dir = temp_dir("scene");
    let mut doc = common::cheap_vortex_butterfly();
    doc["run"]["cycles"] = toml_edit::value(0.5);
    doc["aero"]["vortex"]["wake"] = toml_edit::value("free");
    doc["aero"]["vortex"]["far_field_theta"] = toml_edit::value(0.5);
    for backend in ["cpu", "cpu-reference"] {
        doc["run"]["backend"] = toml_edit::value(backend);
        let scene = dir.join(format!("{backend}.toml"));
        std::fs::write(&scene, doc.to_string()).unwrap();
        let mut series = Vec::new();
        for k in 0..2 {
            let out = dir.join(format!("{backend}-{k}"));
            flapsim(
                &[
                    "run",
                    scene.to_str().unwrap(),
                    "--quiet",
                    "--out",
                    out.to_str().unwrap(),
                ],
                &dir,
            );
            series.push(std::fs::read(out.join("timeseries.csv")).unwrap());
        }
        assert!(series[0].len() > 1000, "{backend}");
        assert!(series[0] == series[1], "{backend}: the two runs differ");
    }
}

/// The rows of a sweep's runs.csv by run id, each without its last column (wall time).
fn figures(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<(usize, String)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let id: usize = l.split(',').next().unwrap().parse().unwrap();
            let kept = l.rsplit_once(',').map_or(l, |(a, _)| a).to_string();
            (id, kept)
        })
        .collect();
    lines.sort();
    let header = text.lines().next().unwrap();
    assert!(header.ends_with("wall_s [s]"), "{header}");
    lines.into_iter().map(|(_, l)| l).collect()
}

#[test]
fn a_sweep_with_one_and_two_workers_gives_the_same_figures() {
    let dir = temp_dir("sweep");
    let sweep = common::repo().join("sweeps/butterfly_posture.toml");
    let mut rows = Vec::new();
    for jobs in ["1", "2"] {
        let out = dir.join(format!("jobs-{jobs}"));
        flapsim(
            &[
                "sweep",
                sweep.to_str().unwrap(),
                "--jobs",
                jobs,
                "--quiet",
                "--out",
                out.to_str().unwrap(),
            ],
            &dir,
        );
        rows.push(figures(&out.join("runs.csv")));
    }
    assert_eq!(rows[0].len(), 20);
    assert_eq!(rows[0], rows[1]);
}
