//! The diagnosis on data with a hidden effect (issue 5, first part): data synthesized from the
//! model with an effect on, through a realistic rig (video-rate kinematics with marker noise,
//! force noise, balance resonance, filter); a model with the effect off. The hidden effect must
//! rank first and cut the error at least in half; data with no hidden effect must give nothing
//! significant.

mod common;

use flapsim::compare::synth::{Rig, synthesize};
use flapsim::diagnose::diagnose;

fn dir(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("flapsim-diagnose-{}-{name}", std::process::id()))
}

/// The butterfly (simple method) with the given effects set.
fn butterfly(effects: &[(&str, &str)]) -> flapsim::scene::Scene {
    let edits: Vec<(String, Option<&str>)> = effects
        .iter()
        .map(|(n, v)| (format!("aero.effects.{n}"), Some(*v)))
        .collect();
    let edits: Vec<(&str, Option<&str>)> = edits.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    common::scene(&common::edited(&edits))
}

#[test]
fn a_hidden_added_mass_is_found_and_adding_it_halves_the_error() {
    let truth = butterfly(&[("added_mass", "true"), ("damming", "false")]);
    let spec = synthesize(&truth, &Rig::default(), &dir("am")).unwrap();
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let model = butterfly(&[("added_mass", "false"), ("damming", "false")]);
    let d = diagnose(&model, &m).unwrap();
    eprintln!("{}", flapsim::diagnose::table(&d));
    let best = &d.candidates[0];
    assert_eq!(best.effect, "added_mass", "{}", d.verdict);
    assert!(
        best.significant && (best.amplitude - 1.0).abs() < 0.1,
        "amplitude {}",
        best.amplitude
    );
    // adding it (amplitude 1) cuts the normalised error of each channel at least in half
    let (before, _) = flapsim::compare::compare(&model, &m).unwrap();
    let (after, _) = flapsim::compare::compare(&truth, &m).unwrap();
    for (b, a) in before.channels.iter().zip(&after.channels) {
        assert!(
            a.normalized_rms_error < 0.5 * b.normalized_rms_error,
            "{}: {} -> {}",
            b.channel,
            b.normalized_rms_error,
            a.normalized_rms_error
        );
    }
}

#[test]
fn a_hidden_damming_is_found_with_its_amplitude() {
    let truth = butterfly(&[("damming", "{ coefficient = 3.0 }")]);
    let spec = synthesize(&truth, &Rig::default(), &dir("dam")).unwrap();
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let model = butterfly(&[("damming", "false")]);
    let d = diagnose(&model, &m).unwrap();
    eprintln!("{}", flapsim::diagnose::table(&d));
    let best = &d.candidates[0];
    assert_eq!(best.effect, "damming", "{}", d.verdict);
    // the data were made at coefficient 3, the signature at the default 1: the force is linear in it
    assert!(
        best.significant && (best.amplitude - 3.0).abs() < 0.3,
        "amplitude {}",
        best.amplitude
    );
}

#[test]
fn data_with_no_hidden_effect_give_nothing_significant() {
    let truth = butterfly(&[("damming", "false")]);
    let spec = synthesize(&truth, &Rig::default(), &dir("none")).unwrap();
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let d = diagnose(&truth, &m).unwrap();
    eprintln!("{}", flapsim::diagnose::table(&d));
    assert!(d.candidates.iter().all(|c| !c.significant), "{}", d.verdict);
    assert!(
        d.verdict.starts_with("no candidate explains the residual"),
        "{}",
        d.verdict
    );
}

#[test]
fn synth_and_diagnose_on_the_command_line() {
    let d = dir("cli");
    let bin = env!("CARGO_BIN_EXE_flapsim");
    let scene = common::repo().join("scenes/butterfly_senda.toml");
    let o = std::process::Command::new(bin)
        .args(["synth", scene.to_str().unwrap(), "--out"])
        .arg(&d)
        .args(["--wingbeats", "3"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = std::process::Command::new(bin)
        .args(["diagnose", scene.to_str().unwrap()])
        .arg(d.join("measurement.toml"))
        .arg("--out")
        .arg(d.join("r"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("verdict: no candidate explains the residual"),
        "{text}"
    );
    assert!(d.join("r/diagnosis.json").exists());
}
