//! The comparison (issue 5, first part) on data made from the model itself through a realistic
//! instrument: the same model compares closely, a model with a changed coefficient does not, and
//! the residual is located in the stroke. Bad measurement files end with exit code 2.

mod common;

use flapsim::measure::filter::{balance, filtfilt_lowpass};
use flapsim::sim::{Model, run::run};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Writes a measurement of the shipped butterfly (simple method) run for `wingbeats`: kinematics
/// at 125 frames/s, balance channels at 1 kHz through a 52.3 Hz balance and a 30 Hz filter.
fn synthesize(dir: &Path, wingbeats: f64) -> PathBuf {
    synthesize_through(
        dir,
        wingbeats,
        &|v, rate| filtfilt_lowpass(&balance(&v, rate, 52.3, 0.05), rate, 30.0, 1),
        "lowpass_hz = 30.0\nbalance_hz = 52.3\nbalance_damping = 0.05\n",
        false,
    )
}

/// [`synthesize`] with the balance channels through `through` (the sidecar's `[instrument]`
/// says `instrument`), and the drag written as `thrust` (its negative) when `thrust`.
fn synthesize_through(
    dir: &Path,
    wingbeats: f64,
    through: &dyn Fn(Vec<f64>, f64) -> Vec<f64>,
    instrument: &str,
    thrust: bool,
) -> PathBuf {
    let text = common::edited(&[("run.cycles", Some(&wingbeats.to_string()))]);
    let scene = common::scene(&text);
    let model = Model::from_scene(&scene);
    let out = run(&model, &scene, &mut |_| {});
    std::fs::create_dir_all(dir).unwrap();
    let mut kin = String::from("t [s],beta [deg],eta [deg],theta [deg]\n");
    let frames = (wingbeats / 6.0 * 125.0) as usize;
    for i in 0..=frames {
        let t = i as f64 / 125.0;
        let (q, _, _) = model.prescribed(t);
        writeln!(
            kin,
            "{t},{},{},{}",
            q[4].to_degrees(),
            q[5].to_degrees(),
            q[6].to_degrees()
        )
        .unwrap();
    }
    std::fs::write(dir.join("kinematics.csv"), kin).unwrap();
    let rate = 1.0 / scene.dt_s;
    let through = |v: Vec<f64>| through(v, rate);
    let (l, d, m) = (
        through(out.rows.iter().map(|r| r.lift).collect()),
        through(out.rows.iter().map(|r| r.drag).collect()),
        through(out.rows.iter().map(|r| r.moment).collect()),
    );
    let (x_name, x_sign) = if thrust {
        ("thrust", -1.0)
    } else {
        ("drag", 1.0)
    };
    let mut forces = format!("t [s],lift [mN],{x_name} [mN],moment [mN m]\n");
    for (k, r) in out.rows.iter().enumerate() {
        writeln!(
            forces,
            "{},{},{},{}",
            r.t,
            1e3 * l[k],
            1e3 * x_sign * d[k],
            1e3 * m[k]
        )
        .unwrap();
    }
    std::fs::write(dir.join("forces.csv"), forces).unwrap();
    let spec = dir.join("measurement.toml");
    std::fs::write(&spec, format!("[files]\nkinematics = \"kinematics.csv\"\nforces = \"forces.csv\"\n\n[instrument]\n{instrument}")).unwrap();
    spec
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("flapsim-compare-{}-{name}", std::process::id()))
}

#[test]
fn a_causal_filter_and_a_thrust_channel_are_compared_as_the_rig_wrote_them() {
    // seed 001's rig: a causal Butterworth (order 4 here) that lags, and thrust = -drag
    let dir = temp("causal");
    let spec = synthesize_through(
        &dir,
        4.0,
        &|v, rate| flapsim::measure::filter::causal_lowpass(&v, rate, 30.0, 4),
        "lowpass_hz = 30.0\nlowpass_order = 4\nlowpass_phase = \"causal\"\n",
        true,
    );
    let same = common::scene(&common::butterfly_text());
    let errors = |spec: &Path| {
        let m = flapsim::measure::spec::load(spec).unwrap();
        let (c, _) = flapsim::compare::compare(&same, &m).unwrap();
        c.channels
            .iter()
            .map(|ch| (ch.channel.clone(), ch.normalized_rms_error))
            .collect::<Vec<_>>()
    };
    let causal = errors(&spec);
    assert_eq!(
        causal.iter().map(|c| c.0.as_str()).collect::<Vec<_>>(),
        ["lift", "thrust", "moment"]
    );
    for (ch, e) in &causal {
        assert!(*e < 0.02, "{ch}: {e} through the same causal filter");
    }
    // the same data read as if the filter had no phase: the lag is a misfit
    let text = std::fs::read_to_string(&spec)
        .unwrap()
        .replace("\"causal\"", "\"zero\"");
    std::fs::write(&spec, text).unwrap();
    let zero = errors(&spec);
    eprintln!("causal filter read as causal: {causal:?}; as zero-phase: {zero:?}");
    assert!(zero[0].1 > 0.1, "lift {} without the lag", zero[0].1);
    // a phase that is neither
    let text = std::fs::read_to_string(&spec)
        .unwrap()
        .replace("\"zero\"", "\"linear\"");
    std::fs::write(&spec, text).unwrap();
    let e = flapsim::measure::spec::load(&spec).unwrap_err().to_string();
    assert!(e.contains("lowpass_phase") && e.contains("causal"), "{e}");
}

#[test]
fn the_model_matches_its_own_measurement_and_not_a_changed_one() {
    let spec = synthesize(&temp("self"), 4.0);
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let same = common::scene(&common::butterfly_text());
    let (c, _) = flapsim::compare::compare(&same, &m).unwrap();
    assert!((c.period - 1.0 / 6.0).abs() < 1e-3, "period {}", c.period);
    assert!(c.cycles >= 2);
    for ch in &c.channels {
        // the same model and instrument: what is left is the Fourier refit of the kinematics and
        // the filter's edges
        assert!(
            ch.normalized_rms_error < 0.02 && ch.correlation > 0.999,
            "{}: {} {}",
            ch.channel,
            ch.normalized_rms_error,
            ch.correlation
        );
        // noise-free kinematics: what their order-8 fits leave is the motion's own higher
        // harmonics, which the floor treats as noise: it is an upper estimate here (measured
        // 0.002-0.003 against errors of 0.0003-0.0007), still small
        assert!(
            ch.kinematics_floor >= ch.normalized_rms_error && ch.kinematics_floor < 0.01,
            "{}: error {} floor {}",
            ch.channel,
            ch.normalized_rms_error,
            ch.kinematics_floor
        );
    }
    // the same data against a model with half the normal-force coefficient
    let changed = common::scene(&common::edited(&[("aero.c_n", Some("1.0"))]));
    let (c2, _) = flapsim::compare::compare(&changed, &m).unwrap();
    let lift = c2.channels.iter().find(|ch| ch.channel == "lift").unwrap();
    assert!(
        lift.normalized_rms_error > 0.2,
        "{}",
        lift.normalized_rms_error
    );
    assert_eq!(lift.worst.len(), 3);
    assert!(!lift.worst[0].1.is_empty());
    let dir = temp("report");
    flapsim::compare::write_report(&dir, &c2).unwrap();
    let csv = std::fs::read_to_string(dir.join("compare.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 * flapsim::compare::BINS);
    assert!(
        std::fs::read_to_string(dir.join("summary.json"))
            .unwrap()
            .contains("normalized_rms_error")
    );
    let svg = std::fs::read_to_string(dir.join("lift.svg")).unwrap();
    assert!(
        svg.starts_with("<svg")
            && svg.trim_end().ends_with("</svg>")
            // the measured and the model's lines solid, the residual dashed, and a legend
            && common::plotted_lines(&svg, 300.0) == 2
            && svg.matches("stroke-width=\"2\"").count() > 10
            && svg.contains("residual (model - measured)")
    );
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        html.contains("<table>")
            && html.contains("kinematics floor")
            && html.matches("<svg").count() == 3
            && html.trim_end().ends_with("</html>")
    );
    // the errors in prefixed units, each worst window named once per channel, the fits listed
    assert!(
        html.contains(" mN</td>") || html.contains(" \u{b5}N</td>"),
        "no force in mN or uN"
    );
    for row in html.lines().filter(|l| l.starts_with("<tr><td>")) {
        let windows = row.rsplit("<td style=\"text-align:left\">").next().unwrap();
        let names: Vec<&str> = windows
            .trim_end_matches("</td></tr>")
            .split("; ")
            .map(|w| w.split(" (phase").next().unwrap())
            .collect();
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(names.len(), unique.len(), "{row}");
        assert!(!row.contains("e-"), "an exponent in the table: {row}");
    }
    assert!(html.contains("Kinematics fitted:") && !html.contains("Fourier fits"));
}

#[test]
fn compare_on_the_command_line_reports_and_rejects_bad_files() {
    let dir = temp("cli");
    let spec = synthesize(&dir, 3.0);
    let bin = env!("CARGO_BIN_EXE_flapsim");
    let scene = common::repo().join("scenes/butterfly_senda.toml");
    let o = std::process::Command::new(bin)
        .args([
            "compare",
            scene.to_str().unwrap(),
            spec.to_str().unwrap(),
            "--out",
        ])
        .arg(dir.join("r"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("norm. RMS"));
    // a kinematics file without beta
    std::fs::write(
        dir.join("kinematics.csv"),
        "t [s],eta [deg]\n0,1\n0.1,2\n0.2,3\n",
    )
    .unwrap();
    let o = std::process::Command::new(bin)
        .args(["compare", scene.to_str().unwrap(), spec.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("kinematics.csv") && err.contains("beta"),
        "{err}"
    );
}

/// The sidecar's `[rig]`: the flow speed (the scene's direction kept) and the tethered thorax
/// angle drive the model; the balance moment is taken about the rig's reference point, which
/// through the linear instrument is the tether point's moment plus `d_z F_x - d_x F_z` of the
/// instrumented forces; declared sampling rates are checked against the files.
#[test]
fn the_rig_sets_flow_speed_thorax_angle_and_moment_reference() {
    let dir = temp("rig");
    let spec = synthesize(&dir, 3.0);
    let base = std::fs::read_to_string(&spec).unwrap();
    let with_rig = dir.join("rig.toml");
    std::fs::write(
        &with_rig,
        format!(
            "{base}\n[rig]\nflow_speed_m_s = 2.5\nthorax_angle_deg = 12.0\nmoment_reference_m = [0.01, -0.005]\nkinematics_hz = 125.0\n"
        ),
    )
    .unwrap();
    let m = flapsim::measure::spec::load(&with_rig).unwrap();
    let scene = common::scene(&common::butterfly_text());
    let p = flapsim::compare::prepare(&scene, &m).unwrap();
    let air = p.scene.air_velocity;
    assert!((air.length() - 2.5).abs() < 1e-12, "{air}");
    if scene.air_velocity.length() > 0.0 {
        assert!(air.normalize().dot(scene.air_velocity.normalize()) > 1.0 - 1e-12);
    }
    // the synthetic kinematics have no theta_t: the rig's angle holds the thorax
    assert_eq!(
        p.scene.motions[2],
        flapsim::kinematics::Motion::Constant(12f64.to_radians())
    );
    let (moved, _) = flapsim::compare::instrumented(&p, &p.scene, &m);
    let mut at_tether = m.clone();
    at_tether.rig.moment_reference = None;
    let (tether, _) = flapsim::compare::instrumented(&p, &p.scene, &at_tether);
    assert_eq!(&p.channels[..3], ["lift", "drag", "moment"]);
    let (lift_dir, drag_dir) = flapsim::sim::run::lift_drag_axes(air);
    let scale = tether[2].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for k in 0..tether[2].len() {
        let f = tether[0][k] * lift_dir + tether[1][k] * drag_dir;
        let expected = tether[2][k] + (-0.005) * f.x - 0.01 * f.z;
        assert!(
            (moved[2][k] - expected).abs() <= 1e-9 * scale,
            "sample {k}: {} vs {expected}",
            moved[2][k]
        );
    }
    assert!(moved[2] != tether[2], "the reference moved the moment");
    // a declared rate the file does not have
    std::fs::write(&with_rig, format!("{base}\n[rig]\nforces_hz = 250.0\n")).unwrap();
    let e = flapsim::measure::spec::load(&with_rig)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("forces.csv") && e.contains("rig.forces_hz") && e.contains("250"),
        "{e}"
    );
}

/// Replaces the cell of `column` on file line `line` (the header is line 1) of a CSV.
fn set_cell(path: &Path, line: usize, column: usize, value: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(k, l)| {
            if k + 1 != line {
                return l.to_string();
            }
            let mut cells: Vec<&str> = l.split(',').collect();
            cells[column] = value;
            cells.join(",")
        })
        .collect();
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

/// Issue 19, item 6 (a user's report: one cell of 1e308 in forces.csv gave `inf` and `NaN` in
/// the table with exit 0; in kinematics.csv a NaN table and a failed run): such a value is
/// refused by file, row and column with exit 2, and `[screen] bad_values = "drop"` leaves its row
/// out, says so, and compares the rest with finite figures.
#[test]
fn a_wild_value_is_named_or_its_row_left_out_never_a_nan_table() {
    let bin = env!("CARGO_BIN_EXE_flapsim");
    let scene = common::repo().join("scenes/butterfly_senda.toml");
    let compare = |spec: &Path, out: &Path| {
        std::process::Command::new(bin)
            .args([
                "compare",
                scene.to_str().unwrap(),
                spec.to_str().unwrap(),
                "--out",
            ])
            .arg(out)
            .output()
            .unwrap()
    };
    for (file, line, column, name) in [
        ("forces.csv", 200, 1, "lift"),
        ("kinematics.csv", 30, 1, "beta"),
    ] {
        let dir = temp(&format!("wild-{name}"));
        let spec = synthesize(&dir, 3.0);
        set_cell(&dir.join(file), line, column, "1e308");
        let o = compare(&spec, &dir.join("r"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(file)
                && err.contains(&format!("row {line}, column `{name}`"))
                && err.contains("bad_values"),
            "{name}: {err}"
        );
        // the sidecar's switch: the row is left out, the comparison's figures are finite
        let text = std::fs::read_to_string(&spec).unwrap();
        std::fs::write(&spec, text + "\n[screen]\nbad_values = \"drop\"\n").unwrap();
        let o = compare(&spec, &dir.join("r"));
        let err = String::from_utf8_lossy(&o.stderr);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{name}: {err}");
        assert!(
            err.contains(&format!(
                "{file}: left out 1 row with a bad value (first: row {line}"
            )),
            "{name}: {err}"
        );
        assert!(
            !out.contains("NaN") && !out.contains("inf"),
            "{name}: a non-finite figure in\n{out}"
        );
        let summary = std::fs::read_to_string(dir.join("r/summary.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
        for ch in v["channels"].as_array().unwrap() {
            let e = ch["normalized_rms_error"].as_f64().unwrap();
            // the model's own data: the error stays small without the row
            assert!(
                e.is_finite() && e < 0.05,
                "{name}: {} error {e}",
                ch["channel"]
            );
        }
    }
}

/// Issue 19, item 7: the stroke windows come from the scene's geometry. The butterfly's wings
/// (flapping to 75 deg) meet at the top, so its windows name the clap and the peel; flapping to
/// 40 deg they do not, and a single wing (data/yeo2011's ornithopter wing) never does.
#[test]
fn clap_and_peel_are_named_only_where_the_wings_meet() {
    use flapsim::compare::wings_meet;
    let butterfly = common::scene(&common::edited(&[]));
    // t = 0 is the top of its stroke (beta = 20 + 55 cos wt)
    assert!(wings_meet(&butterfly, 0.0));
    let low = common::scene(&common::edited(&[(
        "kinematics.beta.fourier_deg.cos",
        Some("[20.0]"),
    )]));
    assert!(!wings_meet(&low, 0.0), "tips 40 deg up do not meet");
    let yeo = flapsim::scene::Scene::load(&common::repo().join("scenes/yeo2011.toml")).unwrap();
    assert!(!wings_meet(&yeo, 0.0), "one wing meets nothing");
    // through a comparison: the butterfly's windows name the clap and the peel
    let dir = temp("windows");
    let spec = synthesize(&dir, 3.0);
    let m = flapsim::measure::spec::load(&spec).unwrap();
    let b = flapsim::compare::baseline(&butterfly, &m).unwrap();
    assert!(
        b.bin_windows.iter().any(|w| w.contains("clap")),
        "{:?}",
        b.bin_windows
    );
    assert!(
        b.bin_windows.iter().any(|w| w.contains("peel")),
        "{:?}",
        b.bin_windows
    );
}

/// The sidecar's `[calibrate]` (issue 19, item 3): dotted and quoted names read into SI bounds,
/// bad entries refused with the sidecar named, and the values set where they belong: an
/// offset added to the thorax angle, `C_n` into the simple method, a clock offset that reads
/// the run one force sample late (the instrument is linear and time-invariant, so the channels
/// come out one sample late), and `C_n` refused on a model without one.
#[test]
fn the_calibrate_table_is_read_checked_and_applied() {
    use flapsim::measure::spec::CalibrationParameter as P;
    let dir = temp("calibrate");
    let spec = synthesize(&dir, 6.0);
    let base = std::fs::read_to_string(&spec).unwrap();
    let with = dir.join("calibrate.toml");
    let load = |table: &str| {
        std::fs::write(&with, format!("{base}\n[calibrate]\n{table}\n")).unwrap();
        flapsim::measure::spec::load(&with)
    };
    let m = load(
        "aero.c_n = [1, 4]\n\"thorax_offset_deg\" = [-5.0, 5.0]\ntime_offset_s = [-0.01, 0.01]",
    )
    .unwrap();
    let names: Vec<P> = m.calibrate.iter().map(|c| c.parameter).collect();
    assert!(names.contains(&P::NormalForceCoefficient) && names.contains(&P::TimeOffset));
    let thorax = m
        .calibrate
        .iter()
        .find(|c| c.parameter == P::ThoraxOffset)
        .unwrap();
    assert!((thorax.max - 5f64.to_radians()).abs() < 1e-15, "{thorax:?}");
    for (table, says) in [
        ("aero.cn = [1, 4]", "calibrate.aero.cn: unknown parameter"),
        ("aero.c_n = [4, 1]", "expected [min, max] with min < max"),
        ("wing.mass_kg = [0.0, 1e-4]", "expected positive bounds"),
        ("aero.c_n = 2.0", "expected [min, max]"),
    ] {
        let e = load(table).unwrap_err().to_string();
        assert!(
            e.contains("calibrate.toml") && e.contains(says),
            "{table}: {e}"
        );
    }
    let scene = common::scene(&common::butterfly_text());
    let p = flapsim::compare::prepare(&scene, &m).unwrap();
    let (s, reading) =
        flapsim::compare::calibrate::calibrated(&p.scene, &m, &[(P::ThoraxOffset, 0.1)]).unwrap();
    let before = p.scene.motions[2].sample(0.05).value;
    assert!((s.motions[2].sample(0.05).value - before - 0.1).abs() < 1e-12);
    assert_eq!(reading, flapsim::compare::Reading::of(&m));
    let (s, _) =
        flapsim::compare::calibrate::calibrated(&p.scene, &m, &[(P::NormalForceCoefficient, 3.3)])
            .unwrap();
    assert!(matches!(
        s.aero,
        flapsim::aero::AeroModel::Strips(flapsim::aero::StripModel::Simple(ref q)) if q.c_n == 3.3
    ));
    // the clock: one force sample late
    let (nominal, out) = flapsim::compare::instrumented(&p, &p.scene, &m);
    let late = flapsim::compare::Reading {
        time_offset: 1.0 / p.rate,
        ..flapsim::compare::Reading::of(&m)
    };
    let shifted = flapsim::compare::read_through(&p, &p.scene, &m, &out.rows, &late);
    for (a, b) in nominal.iter().zip(&shifted) {
        let scale = a.iter().fold(0.0f64, |x, v| x.max(v.abs()));
        // the two inputs differ only at the record's first instant (read before the run
        // starts), whose trace the balance (1 / (zeta w) = 61 ms) carries at e^(-t / 61 ms):
        // under 1e-3 of the scale by the second half, where one sample moves the channel by
        // about 2 pi 6 Hz x 1 ms = 4 % of it
        let (mut late_err, mut moved) = (0.0f64, 0.0f64);
        for k in a.len() / 2..a.len() {
            late_err = late_err.max((b[k] - a[k - 1]).abs());
            moved = moved.max((b[k] - a[k]).abs());
        }
        assert!(late_err <= 1e-3 * scale, "{late_err} of {scale}");
        assert!(moved > 10.0 * late_err, "{moved} vs {late_err}");
    }
    // C_n on the vortex method
    let vortex = common::scene(&common::cheap_vortex_butterfly().to_string());
    let e = flapsim::compare::calibrate::nominal(P::NormalForceCoefficient, &vortex, &m)
        .unwrap_err()
        .to_string();
    assert!(e.contains("aero.c_n") && e.contains("vortex"), "{e}");
}

/// The report's table in the unit people quote, each worst window named once (issue 42).
#[test]
fn the_report_table_reads_in_human_units() {
    assert_eq!(flapsim::render::plot::three_figures(630.188), "630");
    assert_eq!(flapsim::render::plot::three_figures(6.6128), "6.61");
    assert_eq!(flapsim::render::plot::three_figures(-0.014234), "-0.0142");
}
