//! Inputs that cannot break flapsim: seeded mutations of the shipped scene, sweep and
//! measurement-sidecar files (a line deleted or duplicated, two values swapped, a number made
//! extreme or non-finite, a value of the wrong type, the file truncated, stray characters) fed
//! to their parsers. None may panic; each is either a valid input (and then its model builds) or
//! an error that names the file. At least 20 000 cases run in the suite;
//! `FLAPSIM_MUTATION_CASES=N` sets the cases per file for a longer run
//! (`tools/mutation_fuzz.sh`). The command line's exit code on such a file is checked on a few.

mod common;

use flapsim::rng::SplitMix64;
use flapsim::scene::Scene;
use flapsim::sim::Model;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// Cases per file in the suite: 8 scenes, one sweep and one sidecar give 20 000.
const DEFAULT_CASES: usize = 2_000;

fn cases() -> usize {
    std::env::var("FLAPSIM_MUTATION_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_CASES)
}

/// Values a mutation writes in place of a number or a value.
const EXTREMES: [&str; 14] = [
    "1e308",
    "-1e308",
    "1e-308",
    "0",
    "-0.0",
    "-1",
    "nan",
    "inf",
    "-inf",
    "4294967296",
    "-9223372036854775808",
    "1e400",
    "0.5",
    "1e15",
];
const WRONG_TYPES: [&str; 7] = [
    "\"text\"",
    "true",
    "[1, 2]",
    "{ a = 1 }",
    "[]",
    "\"\"",
    "1979-05-27",
];

/// A char boundary of `s` at or before `i`.
fn floor_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The `key = value` lines of `lines` (their indices).
fn assignments(lines: &[&str]) -> Vec<usize> {
    lines
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_start();
            !t.starts_with('#') && !t.starts_with('[') && t.contains('=')
        })
        .map(|(i, _)| i)
        .collect()
}

/// The value of an assignment line (after the first `=`, comment dropped).
fn value_of(line: &str) -> &str {
    let v = line.split_once('=').map_or("", |(_, v)| v);
    v.split(" #").next().unwrap_or(v).trim()
}

fn with_value(line: &str, value: &str) -> String {
    match line.split_once('=') {
        Some((k, _)) => format!("{k}= {value}"),
        None => line.to_string(),
    }
}

/// One seeded mutation of `text`.
fn mutate(text: &str, rng: &mut SplitMix64) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let pick = |rng: &mut SplitMix64, n: usize| (rng.next_u64() % n.max(1) as u64) as usize;
    let assigned = assignments(&lines);
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    match pick(rng, 8) {
        0 => {
            out.remove(pick(rng, out.len()));
        }
        1 => {
            let i = pick(rng, out.len());
            out.insert(i, out[i].clone());
        }
        2 if assigned.len() >= 2 => {
            let (a, b) = (
                assigned[pick(rng, assigned.len())],
                assigned[pick(rng, assigned.len())],
            );
            let (va, vb) = (
                value_of(lines[a]).to_string(),
                value_of(lines[b]).to_string(),
            );
            out[a] = with_value(lines[a], &vb);
            out[b] = with_value(lines[b], &va);
        }
        3 if !assigned.is_empty() => {
            let a = assigned[pick(rng, assigned.len())];
            out[a] = with_value(lines[a], EXTREMES[pick(rng, EXTREMES.len())]);
        }
        4 if !assigned.is_empty() => {
            let a = assigned[pick(rng, assigned.len())];
            out[a] = with_value(lines[a], WRONG_TYPES[pick(rng, WRONG_TYPES.len())]);
        }
        5 => {
            // every number on one line made extreme (arrays of coefficients, vectors)
            let a = pick(rng, out.len());
            let extreme = EXTREMES[pick(rng, EXTREMES.len())];
            let mut s = String::new();
            let mut in_number = false;
            for c in out[a].chars() {
                let numeric = c.is_ascii_digit() || c == '.';
                if numeric && !in_number {
                    s.push_str(extreme);
                }
                if !numeric {
                    s.push(c);
                }
                in_number = numeric;
            }
            out[a] = s;
        }
        6 => {
            let joined = out.join("\n");
            let cut = floor_boundary(&joined, pick(rng, joined.len() + 1));
            return joined[..cut].to_string();
        }
        _ => {
            let joined = out.join("\n");
            let at = floor_boundary(&joined, pick(rng, joined.len() + 1));
            let junk = [
                "=",
                "[",
                "]]",
                "\"",
                "{",
                ",",
                "\u{fffd}",
                "\n[run]\n",
                "= =",
            ];
            return format!(
                "{}{}{}",
                &joined[..at],
                junk[pick(rng, junk.len())],
                &joined[at..]
            );
        }
    }
    out.join("\n")
}

/// Runs `parse` on `count` mutants of the file at `path`; each must return (no panic) and an
/// error must name one of `files`. Returns (valid, rejected).
fn mutants(
    path: &Path,
    count: usize,
    seed: u64,
    files: &[&str],
    parse: &dyn Fn(&Path, &str) -> Result<(), String>,
) -> (usize, usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut rng = SplitMix64(seed);
    let (mut valid, mut rejected) = (0, 0);
    for case in 0..count {
        let mutant = mutate(&text, &mut rng);
        match catch_unwind(AssertUnwindSafe(|| parse(path, &mutant))) {
            Err(_) => {
                let kept = std::env::temp_dir().join(format!("flapsim-mutant-{seed}-{case}.txt"));
                let _ = std::fs::write(&kept, &mutant);
                panic!(
                    "{} case {case} panicked; the mutant is in {}",
                    path.display(),
                    kept.display()
                )
            }
            Ok(Ok(())) => valid += 1,
            Ok(Err(message)) => {
                // the file itself, or a file it names (a sweep's base scene, a sidecar's data)
                let folder = path.parent().unwrap().display().to_string();
                assert!(
                    files.iter().any(|f| message.contains(f)) || message.contains(&folder),
                    "{} case {case}: the error does not name the file: {message}",
                    path.display()
                );
                rejected += 1;
            }
        }
    }
    (valid, rejected)
}

/// A scene parses, and when it is valid its model builds.
fn scene_and_model(path: &Path, text: &str) -> Result<(), String> {
    let scene = Scene::parse(path, text).map_err(|e| e.to_string())?;
    let _ = Model::from_scene(&scene);
    Ok(())
}

fn file_name(path: &Path) -> String {
    path.file_name().unwrap().to_string_lossy().into_owned()
}

#[test]
fn mutated_scenes_never_panic_and_their_errors_name_the_file() {
    let scenes = [
        "scenes/butterfly_senda.toml",
        "scenes/butterfly_free_flight.toml",
        "scenes/butterfly_vortex.toml",
        "scenes/fruitfly_wang.toml",
        "scenes/peer_flap_u5.toml",
        "scenes/yeo2011.toml",
        "scenes/validation/wagner_plate.toml",
        "scenes/validation/steady_ellipse.toml",
    ];
    let mut total = (0, 0);
    for (k, s) in scenes.iter().enumerate() {
        let path = common::repo().join(s);
        let name = file_name(&path);
        let (v, r) = mutants(
            &path,
            cases(),
            0x5eed + k as u64,
            &[&name],
            &scene_and_model,
        );
        total = (total.0 + v, total.1 + r);
    }
    eprintln!("scenes: {} valid, {} rejected", total.0, total.1);
    // the mutations reach the validator, not only the TOML parser
    assert!(total.0 > 0 && total.1 > total.0, "{total:?}");
}

#[test]
fn mutated_sweeps_never_panic_and_their_errors_name_the_file() {
    let path = common::repo().join("sweeps/butterfly_posture.toml");
    let parse = |p: &Path, t: &str| {
        flapsim::sweep::spec::SweepSpec::parse(p, t)
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    // an error may name the base scene the sweep reads
    let (v, r) = mutants(
        &path,
        cases(),
        0xba5e,
        &["butterfly_posture.toml", "butterfly_senda.toml"],
        &parse,
    );
    eprintln!("sweeps: {v} valid, {r} rejected");
    assert!(v > 0 && r > 0);
}

#[test]
fn mutated_measurement_sidecars_never_panic_and_their_errors_name_the_file() {
    let path = common::repo().join("data/yeo2011/flapsim/measurement.toml");
    let parse = |p: &Path, t: &str| {
        flapsim::measure::spec::parse(p, t)
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    // an error may name a data file the sidecar points to
    let (v, r) = mutants(
        &path,
        cases(),
        0xda7a,
        &["measurement.toml", "kinematics.csv", "forces.csv"],
        &parse,
    );
    eprintln!("sidecars: {v} valid, {r} rejected");
    assert!(v > 0 && r > 0);
}

/// A physically impossible value is refused with the field named, before any run.
#[test]
fn impossible_physical_values_are_refused() {
    for (path, value) in [
        ("flow.density_kg_m3", "1e308"),
        ("body.thorax.mass_kg", "1e30"),
        ("kinematics.frequency_hz", "1e300"),
        ("flow.speed_m_s", "1e12"),
        ("flow.gravity_m_s2", "[0.0, 0.0, -1e300]"),
        ("wing.planform.span_m", "1e9"),
        ("run.dt_s", "1e-300"),
    ] {
        let text = common::edited(&[(path, Some(value))]);
        let e = Scene::parse(Path::new("s.toml"), &text).expect_err(path);
        let field = path.rsplit_once('.').map_or(path, |(_, f)| f);
        assert!(e.to_string().contains(field), "{path}: {e}");
    }
}

/// The command line on a broken file: exit 2 and the file named on stderr, never a panic.
#[test]
fn the_command_line_exits_2_on_mutated_files() {
    let dir = std::env::temp_dir().join(format!("flapsim-mutants-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(common::repo().join("scenes/butterfly_senda.toml")).unwrap();
    let mut rng = SplitMix64(0xc11);
    let mut checked = 0;
    while checked < 6 {
        let mutant = mutate(&text, &mut rng);
        let path: PathBuf = dir.join(format!("mutant_{checked}.toml"));
        if Scene::parse(&path, &mutant).is_ok() {
            continue;
        }
        std::fs::write(&path, &mutant).unwrap();
        let o = common::flapsim(
            env!("CARGO_BIN_EXE_flapsim"),
            &["check", path.to_str().unwrap()],
            &dir,
        );
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(&file_name(&path)), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        checked += 1;
    }
}
