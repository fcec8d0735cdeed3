//! The diagnosis on data with a hidden effect (issue 5, first part): data synthesized from the
//! model with an effect on, through a realistic rig (video-rate kinematics with marker noise,
//! force noise, balance resonance, filter); a model with the effect off. The hidden effect must
//! rank first and cut the error at least in half; data with no hidden effect must give nothing
//! significant.

mod common;

use flapsim::compare::synth::{Rig, synthesize};
use flapsim::diagnose::{Finding, diagnose};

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
    // seeded, non-default physical parameters
    let mut rng = flapsim::rng::SplitMix64(2024);
    let coefficient = 2.75 + 1.25 * rng.symmetric();
    let rear_fraction = 0.75 + 0.15 * rng.symmetric();
    let truth = butterfly(&[(
        "damming",
        &format!("{{ coefficient = {coefficient:.3}, rear_fraction = {rear_fraction:.3} }}"),
    )]);
    let spec = synthesize(&truth, &Rig::default(), &dir("dam")).unwrap();
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let model = butterfly(&[("damming", "false")]);
    let d = diagnose(&model, &m).unwrap();
    eprintln!("{}", flapsim::diagnose::table(&d));
    let best = &d.candidates[0];
    assert_eq!(best.effect, "damming", "{}", d.verdict);
    assert!(best.significant && best.explained > 0.9, "{}", d.verdict);
    // damming acts while the wings close, i.e. in the upstroke: there it explains nearly all
    let up = best
        .explained_by_window
        .iter()
        .find(|w| w.0 == "upstroke")
        .map(|w| w.1);
    assert!(
        up.is_some_and(|v| v > 0.9),
        "{:?}",
        best.explained_by_window
    );
    // the channel it affects most (the largest error before) is cut at least in half
    let worst = d
        .baseline
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|b| b.0.clone())
        .unwrap();
    let share = best
        .explained_by_channel
        .iter()
        .find(|c| c.0 == worst)
        .map_or(0.0, |c| c.1);
    assert!(share >= 0.75, "{worst}: {share}");
    // and there it explains the most, window by window. (Until issue 19 it was significant in
    // the upstroke only; with kinematics that follow each wingbeat the residual elsewhere is no
    // longer the fit's noise but the tail of the damming's own force through the 52.3 Hz
    // balance, which rings for 1 / (zeta w) = 61 ms, a third of a wingbeat, and the 30 Hz
    // filter, so the signature explains most of it in every window: that is the instrument's
    // doing, and the window where it explains the most is still the upstroke.)
    assert!(
        best.significant_in_windows
            .contains(&"upstroke".to_string())
    );
    let most = best
        .explained_by_window
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|w| w.0.as_str());
    assert_eq!(most, Some("upstroke"), "{:?}", best.explained_by_window);
    // the force scales as C (f^2 - (1 - f)^2) (the gap limit does not bind on this butterfly):
    // only that product is identifiable from the force; the fitted amplitude multiplies C
    let truth_product = coefficient * (2.0 * rear_fraction - 1.0);
    let param = |n: &str| best.parameters.iter().find(|p| p.0 == n).unwrap().1;
    let (f, c) = (param("rear_fraction"), param("coefficient"));
    let product = best.amplitude * c * (f * f - (1.0 - f) * (1.0 - f));
    assert!(
        (product / truth_product - 1.0).abs() < 0.1,
        "C (f^2 - (1-f)^2) = {product} (amplitude {}, f {f})",
        best.amplitude
    );
}

#[test]
fn a_hidden_skin_friction_is_found_and_its_product_with_the_amplitude_recovered() {
    // the worked example of docs/EFFECTS.md, at a seeded coefficient
    let c_f = 0.04 + 0.03 * flapsim::rng::SplitMix64(77).symmetric();
    let truth = butterfly(&[("skin_friction", &format!("{{ c_f = {c_f:.4} }}"))]);
    let spec = synthesize(&truth, &Rig::default(), &dir("friction")).unwrap();
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let model = butterfly(&[("skin_friction", "false")]);
    let d = diagnose(&model, &m).unwrap();
    eprintln!("{}", flapsim::diagnose::table(&d));
    let best = &d.candidates[0];
    assert_eq!(best.effect, "skin_friction", "{}", d.verdict);
    assert!(best.significant, "{}", d.verdict);
    // the force is linear in c_f: only amplitude x c_f is identifiable
    let fitted = best.amplitude * best.parameters[0].1;
    assert!((fitted / c_f - 1.0).abs() < 0.1, "{fitted} vs {c_f}");
    // friction is a drag: the drag channel's error is cut at least in half
    let drag = best
        .explained_by_channel
        .iter()
        .find(|c| c.0 == "drag")
        .map_or(0.0, |c| c.1);
    assert!(drag >= 0.75, "drag: {drag}");
    // the ladder adds it at that product (the amplitude applied through c_f, the parameter the
    // force is proportional to), and the drag's error falls
    let rungs = flapsim::diagnose::ladder(&model, &m, 1).unwrap();
    assert_eq!(rungs[1].added.as_deref(), Some("skin_friction"));
    let rung_c_f = rungs[1].parameters.iter().find(|p| p.0 == "c_f").unwrap().1;
    assert!(
        (rung_c_f / fitted - 1.0).abs() < 1e-9,
        "{rung_c_f} vs {fitted}"
    );
    let drag_error =
        |r: &flapsim::diagnose::Rung| r.errors.iter().find(|e| e.0 == "drag").unwrap().1;
    assert!(
        drag_error(&rungs[1]) < 0.5 * drag_error(&rungs[0]),
        "{} -> {}",
        drag_error(&rungs[0]),
        drag_error(&rungs[1])
    );
}

/// No candidate is significant, overall or in any stroke window on its own.
fn assert_nothing_significant(d: &flapsim::diagnose::Diagnosis) {
    assert!(d.candidates.iter().all(|c| !c.significant), "{}", d.verdict);
    for c in &d.candidates {
        assert!(
            c.significant_in_windows.is_empty(),
            "{} in {:?}",
            c.effect,
            c.significant_in_windows
        );
    }
}

#[test]
fn data_with_no_hidden_effect_give_nothing_significant() {
    let truth = butterfly(&[("damming", "false")]);
    let spec = synthesize(&truth, &Rig::default(), &dir("none")).unwrap();
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let d = diagnose(&truth, &m).unwrap();
    eprintln!("{}", flapsim::diagnose::table(&d));
    assert_nothing_significant(&d);
    assert!(
        matches!(d.verdict.finding, Finding::Unexplained { .. }),
        "{}",
        d.verdict
    );
    assert!(
        d.verdict
            .to_string()
            .starts_with("no candidate explains the residual"),
        "{}",
        d.verdict
    );
    // and the residual of a model that is the truth is what its fitted kinematics and the
    // rig leave: the verdict says so
    assert!(d.verdict.floor.above.is_empty(), "{}", d.verdict);
    assert!(
        d.verdict
            .to_string()
            .contains("within the floor the measurement sets in every channel"),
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
    // the page a user opens: the verdict in a sentence, the error before and after per
    // channel, the hint and the whole table, self-contained
    let page = std::fs::read_to_string(d.join("r/diagnosis.html")).unwrap();
    assert!(
        page.contains("<b>Verdict.</b> no candidate explains the residual")
            && page.contains("<tr><td>lift</td>")
            && page.contains("What the residual still follows")
            && page.contains("<pre>")
            && page.trim_end().ends_with("</html>"),
        "{page}"
    );
}

#[test]
fn a_strong_balance_resonance_is_not_mistaken_for_physics() {
    // a lightly damped balance (zeta = 0.02: a resonance of 25x) and no hidden effect; the
    // comparison applies the same instrument model to the model's output
    let truth = butterfly(&[("damming", "false")]);
    let rig = Rig {
        balance: Some((52.3, 0.02)),
        ..Rig::default()
    };
    let spec = synthesize(&truth, &rig, &dir("resonance")).unwrap();
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let d = diagnose(&truth, &m).unwrap();
    eprintln!("{}", flapsim::diagnose::table(&d));
    assert_nothing_significant(&d);
}

#[test]
fn two_hidden_effects_are_both_found() {
    let truth = butterfly(&[("added_mass", "true"), ("damming", "{ coefficient = 2.0 }")]);
    let spec = synthesize(&truth, &Rig::default(), &dir("two")).unwrap();
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let model = butterfly(&[("added_mass", "false"), ("damming", "false")]);
    let d = diagnose(&model, &m).unwrap();
    eprintln!("{}", flapsim::diagnose::table(&d));
    // both among the top three, and each significant on its own
    let top: Vec<&str> = d
        .candidates
        .iter()
        .take(3)
        .filter(|c| c.significant)
        .map(|c| c.effect.as_str())
        .collect();
    assert!(
        top.contains(&"added_mass") && top.contains(&"damming"),
        "{top:?}: {}",
        d.verdict
    );
}

/// A cheap vortex butterfly (8 strips, 40 steps a wingbeat, prescribed wake of one wingbeat).
/// The channel with the largest error above the kinematics floor (`excess_over_floor`): once the
/// best candidate is added, what is left above the floor is at most half what it was.
fn assert_error_above_the_floor_halved(d: &flapsim::diagnose::Diagnosis, name: &str) {
    use flapsim::diagnose::excess_over_floor;
    let left = d.error_left(&d.candidates[0]);
    let above = |e: &[(String, f64)], c: usize| excess_over_floor(e[c].1, d.kinematics_floor[c].1);
    let worst = (0..d.baseline.len())
        .max_by(|&a, &b| above(&d.baseline, a).total_cmp(&above(&d.baseline, b)))
        .expect("a channel");
    let (before, after) = (above(&d.baseline, worst), above(&left, worst));
    eprintln!(
        "{name}: {} error {:.3} -> {:.3}, kinematics floor {:.3}: above it {before:.3} -> {after:.3}",
        d.baseline[worst].0, d.baseline[worst].1, left[worst].1, d.kinematics_floor[worst].1
    );
    assert!(
        before > 0.0,
        "{name}: every channel's error is at the floor"
    );
    assert!(
        after <= 0.5 * before,
        "{name}: {} above the floor {before:.3} -> {after:.3}",
        d.baseline[worst].0
    );
}

fn vortex_butterfly(effects: &[(&str, &str)]) -> flapsim::scene::Scene {
    let mut doc = common::cheap_vortex_butterfly();
    for (name, value) in effects {
        let parsed: toml_edit::DocumentMut = format!("v = {value}").parse().unwrap();
        doc["aero"]["effects"][name] = parsed["v"].clone();
    }
    common::scene(&doc.to_string())
}

#[test]
fn hidden_vortex_effects_are_found_each_in_its_turn() {
    // for each effect of the vortex method: the data with it on (peel at seeded, non-default
    // parameters), the model with it off; it must rank first and explain at least 3/4 of the
    // residual (i.e. cut the normalised error at least in half)
    // this LCG, not flapsim::rng::SplitMix64, draws the peel parameters: SplitMix64 from the
    // same seed gives (0.120, 25.1 deg), where the seed's-rig diagnosis misses the peel; that
    // fragility is written down in docs/MEASUREMENTS.md rather than hidden by a seed change
    let mut seed = 12345u64;
    let mut uniform = move |lo: f64, hi: f64| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let peel = format!(
        "{{ duration = {:.3}, max_angle_deg = {:.1} }}",
        uniform(0.1, 0.25),
        uniform(20.0, 45.0)
    );
    // tip_vortex_downwash hidden: the data are the 3-D wings, the model 2-D strips (its
    // solution diverged before the 2-D strips saw their own vortices as infinite lines; now the
    // 2-D model is strip theory, docs/VORTEX.md)
    let cases = [
        ("wing_interaction", "true".to_string()),
        ("peel", peel),
        ("tip_vortex_downwash", "true".to_string()),
    ];
    for (name, truth_value) in &cases {
        let truth = vortex_butterfly(&[(name, truth_value)]);
        let model = vortex_butterfly(&[(name, "false")]);
        // the seed's rig: the hidden effect ranks first and is significant; these effects are a
        // few per cent of the signal, as large as the rig's noise, so a quiet rig (a tenth of the
        // noise) is used for the "error halved" criterion (three quarters of the residual power)
        let default_rig = Rig {
            wingbeats: 3.0,
            ..Rig::default()
        };
        let quiet_rig = Rig {
            angle_noise: 0.02f64.to_radians(),
            force_noise: 2e-7,
            ..default_rig
        };
        let mut floors = Vec::new();
        for (rig, label) in [(default_rig, "default"), (quiet_rig, "quiet")] {
            let spec = synthesize(&truth, &rig, &dir(&format!("vortex-{name}-{label}"))).unwrap();
            let m = flapsim::measure::spec::load(&spec).unwrap();
            let d = diagnose(&model, &m).unwrap();
            eprintln!(
                "hidden {name} = {truth_value}, {label} rig\n{}",
                flapsim::diagnose::table(&d)
            );
            assert_eq!(d.candidates[0].effect, *name, "{}", d.verdict);
            assert!(
                d.candidates[0].significant,
                "{name}, {label}: {}",
                d.verdict
            );
            floors.push(d.kinematics_floor.clone());
            if label == "quiet" {
                assert!(d.candidates[0].explained > 0.75, "{name}: {}", d.verdict);
            } else {
                // the seed's rig: its 0.2 deg marker noise leaves the model driven by fitted
                // kinematics a few per cent off (the drag error left with wing_interaction is
                // that, not the force noise: with quiet markers it goes); what is left above that
                // floor, in the channel where that is largest, is at least halved
                assert_error_above_the_floor_halved(&d, name);
            }
            // peel acts as the wings part: with the seed's rig it is significant at the start
            // of the downstroke and explains more there than in the upstroke, where the wings
            // do not part (the balance carries a tail of it there: see the damming's test)
            if *name == "peel" && label == "default" {
                let c = &d.candidates[0];
                let share = |prefix: &str| {
                    c.explained_by_window
                        .iter()
                        .find(|w| w.0.starts_with(prefix))
                        .map_or(f64::NAN, |w| w.1)
                };
                assert!(
                    c.significant_in_windows
                        .iter()
                        .any(|w| w.starts_with("start of the downstroke"))
                        && share("start of the downstroke") > share("upstroke"),
                    "{:?}",
                    c.explained_by_window
                );
            }
        }
        // the floor follows the marker noise: a tenth of the noise, under 0.3 of it. (Until
        // issue 19, with a fixed Fourier fit, under a fifth: its error is linear in the noise.
        // The smoothing spline's smoothing adapts to the noise, so its error falls more slowly
        // than the noise does: the angles' as about sigma^(6/7), their accelerations' as
        // sigma^(2/7), for a third-difference penalty (Wahba, Spline Models for Observational
        // Data, 1990, ch. 4); a tenth of the noise gave 0.22 of the floor in lift.)
        for ((ch, loud), (_, quiet)) in floors[0].iter().zip(&floors[1]) {
            assert!(
                *quiet < 0.3 * loud,
                "{name}, {ch}: floor {loud:.4} -> {quiet:.4}"
            );
        }
    }
}

#[test]
fn the_error_ladder_adds_the_hidden_effects_and_the_error_falls_at_each_rung() {
    let truth = butterfly(&[("added_mass", "true"), ("damming", "{ coefficient = 2.0 }")]);
    let spec = synthesize(&truth, &Rig::default(), &dir("ladder")).unwrap();
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let model = butterfly(&[("added_mass", "false"), ("damming", "false")]);
    let rungs = flapsim::diagnose::ladder(&model, &m, 4).unwrap();
    eprintln!("{}", flapsim::diagnose::ladder_table(&rungs));
    let added: Vec<&str> = rungs.iter().filter_map(|r| r.added.as_deref()).collect();
    assert!(
        added.contains(&"added_mass") && added.contains(&"damming"),
        "{added:?}"
    );
    let total = |r: &flapsim::diagnose::Rung| r.errors.iter().map(|e| e.1 * e.1).sum::<f64>();
    for w in rungs.windows(2) {
        assert!(
            total(&w[1]) < total(&w[0]),
            "the error rose when {:?} was added",
            w[1].added
        );
    }
    assert!(total(rungs.last().unwrap()) < 0.1 * total(&rungs[0]));
    // each channel's error and its floor (kinematics and force noise), dashed
    let plot = flapsim::diagnose::ladder_plot(&rungs);
    // one solid line a channel (a point a rung), its floor dashed, each in the legend
    let channels = rungs[0].errors.len();
    assert_eq!(common::plotted_lines(&plot, 300.0), channels);
    assert!(plot.matches("stroke-width=\"2\"").count() > 4 * channels);
    assert_eq!(plot.matches(": floor").count(), channels);
    assert!(plot.contains("lift: floor"));
    assert!(rungs.iter().all(|r| r.floor.len() == r.errors.len()));
    // and the last rung's errors are down at that floor (measured 2026-12-17 with the spline:
    // 0.011 / 0.021 / 0.012 against 0.011 / 0.023 / 0.016; with the Fourier fit before issue
    // 19: 0.037 / 0.107 / 0.134 against a kinematics floor of 0.042 / 0.130 / 0.178)
    let last = rungs.last().unwrap();
    for ((ch, e), f) in last.errors.iter().zip(&last.floor) {
        assert!(*e < 1.5 * f, "{ch}: {e} against the floor {f}");
    }
}

#[test]
fn cycle_to_cycle_variation_alone_is_not_mistaken_for_a_missing_effect() {
    // each wingbeat's amplitude varies by up to 3 %; the comparison's Fourier fit sees only the
    // mean wingbeat, so the residual grows, but no effect may claim it
    let truth = butterfly(&[("damming", "false")]);
    let rig = Rig {
        amplitude_variation: 0.03,
        wingbeats: 6.0,
        ..Rig::default()
    };
    let spec = synthesize(&truth, &rig, &dir("variation")).unwrap();
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let d = diagnose(&truth, &m).unwrap();
    eprintln!("{}", flapsim::diagnose::table(&d));
    assert_nothing_significant(&d);
    assert!(d.noise_floor.iter().any(|n| n.1 > 0.0));
    // every stroke window has its own floor, from its own samples; a varying flapping amplitude
    // moves the instant the wings close and part, so the floors differ over the stroke (here
    // about 0.10-0.12 at the top reversal and the start of the downstroke, 0.02-0.03
    // elsewhere), and the record's floor lies within their range
    let windows: Vec<&str> = d.candidates[0]
        .explained_by_window
        .iter()
        .map(|(w, _)| w.as_str())
        .collect();
    let floors: Vec<f64> = d.window_noise_floor.iter().map(|w| w.1).collect();
    assert_eq!(
        d.window_noise_floor
            .iter()
            .map(|w| w.0.as_str())
            .collect::<Vec<_>>(),
        windows
    );
    assert!(
        floors.iter().all(|f| f.is_finite() && *f > 0.0),
        "{floors:?}"
    );
    let whole = d.noise_floor.iter().map(|n| n.1).fold(0.0, f64::max);
    let (lo, hi) = floors
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(*f), b.max(*f)));
    assert!(
        lo <= whole && whole <= hi && hi > 1.2 * lo,
        "{floors:?} vs {whole}"
    );
}

/// The hidden peel at random physical parameters drawn with the crate's SplitMix64 from seed
/// 12345 (the first draw, duration 0.120 s and 25.1 deg, is where a single-start search ended
/// at amplitude 46 explaining 15 %), with the seed's rig: the diagnosis ranks it first and
/// calls it significant, its amplitude near the effect's own strength.
#[test]
fn a_hidden_peel_is_found_from_several_starts() {
    let mut rng = flapsim::rng::SplitMix64(12345);
    let mut uniform = |lo: f64, hi: f64| lo + (hi - lo) * 0.5 * (rng.symmetric() + 1.0);
    let model = vortex_butterfly(&[("peel", "false")]);
    let rig = Rig {
        wingbeats: 3.0,
        ..Rig::default()
    };
    for case in 0..3 {
        let peel = format!(
            "{{ duration = {:.3}, max_angle_deg = {:.1} }}",
            uniform(0.1, 0.25),
            uniform(20.0, 45.0)
        );
        let truth = vortex_butterfly(&[("peel", &peel)]);
        let spec = synthesize(
            &truth,
            &rig,
            &dir(&format!("vortex-peel-multistart-{case}")),
        )
        .unwrap();
        let m = flapsim::measure::spec::load(&spec).unwrap();
        let d = diagnose(&model, &m).unwrap();
        eprintln!("hidden peel {peel}\n{}", flapsim::diagnose::table(&d));
        assert_eq!(d.candidates[0].effect, "peel", "{peel}: {}", d.verdict);
        assert!(d.candidates[0].significant, "{peel}: {}", d.verdict);
        let a = d.candidates[0].amplitude;
        assert!((0.25..=4.0).contains(&a), "{peel}: amplitude {a}");
    }
}

/// Issue 20's butterfly: a synthetic measurement of the vortex butterfly made with the
/// leading-edge vortex lift on, given to the model without it: the ladder's first diagnosis
/// takes it (its best candidate, significant) at about its strength, and the error falls when
/// it is added. (The ladder alone: its first rung's diagnosis is the diagnosis.)
#[test]
fn a_hidden_leading_edge_vortex_on_the_vortex_butterfly_is_found_and_the_ladder_falls() {
    let truth = vortex_butterfly(&[("leading_edge_vortex", "true")]);
    let model = vortex_butterfly(&[("leading_edge_vortex", "false")]);
    let rig = Rig {
        wingbeats: 3.0,
        ..Rig::default()
    };
    let spec = synthesize(&truth, &rig, &dir("vortex-lev")).unwrap();
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let rungs = flapsim::diagnose::ladder(&model, &m, 1).unwrap();
    eprintln!("{}", flapsim::diagnose::ladder_table(&rungs));
    assert_eq!(rungs.len(), 2);
    assert_eq!(rungs[1].added.as_deref(), Some("leading_edge_vortex"));
    let strength = rungs[1]
        .parameters
        .iter()
        .find(|p| p.0 == "coefficient")
        .map(|p| p.1)
        .unwrap();
    assert!((strength - 1.0).abs() < 0.2, "strength {strength}");
    let total = |r: &flapsim::diagnose::Rung| r.errors.iter().map(|e| e.1 * e.1).sum::<f64>();
    assert!(
        total(&rungs[1]) < 0.25 * total(&rungs[0]),
        "{} -> {}",
        total(&rungs[0]),
        total(&rungs[1])
    );
}

/// A hint whose regressors all take next to nothing of the residual names none of them (the
/// Yeo 2011 plate flaps without pitching: "pitch rate x speed (0 %)" was named as what it
/// follows best).
#[test]
fn a_hint_names_no_regressor_that_follows_nothing() {
    use flapsim::diagnose::{Hint, Regressor};
    let regressor = |name: &str, share: f64| Regressor {
        name: name.into(),
        suggests: "something".into(),
        share,
    };
    let mut hint = Hint {
        above_noise: true,
        repeatable_share: f64::NAN,
        t_statistic: f64::NAN,
        t_threshold: f64::NAN,
        channel: "lift".into(),
        window: "upstroke".into(),
        harmonic: 1,
        regressors: vec![
            regressor("pitch rate x speed", 0.001),
            regressor("a delay", 0.0),
        ],
        single_wingbeat_floor_ratio: Some(10.6),
    };
    let words = hint.to_string();
    assert!(
        words.contains("none of the kinematic regressors follows it")
            && !words.contains("follows best"),
        "{words}"
    );
    hint.regressors[0].share = 0.4;
    assert!(hint.to_string().contains("follows best pitch rate x speed"));
}
