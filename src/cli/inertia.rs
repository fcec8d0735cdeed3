//! `flapsim inertia` and `flapsim wing-loads`: the inertial force of a measured deforming wing,
//! part by part, and its aerodynamic force and their sum against a load cell (seed 001).

use super::*;
use flapsim::compare::load_cell;
use flapsim::deform::{DeformError, DeformingWing, aero, inertia, report, shape};

/// The files and output options `flapsim inertia` and `flapsim wing-loads` share.
#[derive(Debug, clap::Args)]
pub(crate) struct WingFiles {
    /// The wing description (TOML: marker roles, rods, film, weighed mass; docs/DOVE.md).
    wing: PathBuf,
    /// The markers CSV (`t [s]`, `flap [deg]`, `<marker>_x [mm]`, `_y`, `_z`).
    markers: PathBuf,
    /// Output folder (default `out/<command>-<wing name>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Instants per cycle in the outputs (default: the description's, 500).
    #[arg(long)]
    samples: Option<usize>,
    /// Also write this many VTK frames over the cycle (DIR/frames/wing_NNNN.vtp and wing.pvd):
    /// the film's triangles and the rods' segments, coloured by acceleration.
    #[arg(long, default_value_t = 0)]
    frames: usize,
}

/// The arguments of `flapsim inertia`.
#[derive(Debug, clap::Args)]
pub(crate) struct InertiaArgs {
    #[command(flatten)]
    files: WingFiles,
}

/// The arguments of `flapsim wing-loads`.
#[derive(Debug, clap::Args)]
pub(crate) struct WingLoadsArgs {
    #[command(flatten)]
    files: WingFiles,
    /// The load cell's record (CSV: `t [s]` on the markers' clock, `lift [N]` and/or `thrust
    /// [N]`): the model (both wings, aerodynamic plus inertial, through the description's
    /// `[rig]` low-pass) is compared with it into DIR/load_cell/.
    #[arg(long)]
    load_cell: Option<PathBuf>,
}

impl From<DeformError> for Failure {
    fn from(e: DeformError) -> Self {
        bad_input(e)
    }
}

fn bad_input(e: impl Into<anyhow::Error>) -> Failure {
    Failure {
        code: EXIT_BAD_INPUT,
        error: e.into(),
    }
}

impl InertiaArgs {
    /// Runs the command.
    pub(crate) fn run(self) -> Result<(), Failure> {
        run_wing(self.files, "inertia", false, None)
    }
}

impl WingLoadsArgs {
    /// Runs the command.
    pub(crate) fn run(self) -> Result<(), Failure> {
        run_wing(self.files, "wing-loads", true, self.load_cell)
    }
}

/// The inertia (and with `with_aero` the aerodynamic force and a load cell's comparison) of the
/// wing in `files`, written into its output folder.
fn run_wing(
    files: WingFiles,
    command: &str,
    with_aero: bool,
    load_cell: Option<PathBuf>,
) -> Result<(), Failure> {
    let wing = DeformingWing::load(&files.wing, &files.markers)?;
    let samples = files.samples.unwrap_or(wing.build.samples_per_cycle);
    if samples < 8 {
        return Err(bad_input(anyhow::anyhow!(
            "--samples {samples}: expected at least 8 instants per cycle"
        )));
    }
    let series = inertia::inertia(&wing, samples);
    let twist = shape::rib_twist(&wing, &series.phase);
    let expansion = shape::expansion(&wing, &series.phase);
    let mut summary = report::summarise(&wing, &series, &twist, expansion);
    let aero_series = if with_aero {
        let a = aero::aero(&wing, samples).map_err(bad_input)?;
        summary.aero = Some(report::summarise_aero(&wing.build.aero, &a, &series));
        Some(a)
    } else {
        None
    };
    let out = files
        .out
        .unwrap_or_else(|| PathBuf::from(format!("out/{command}-{}", wing.build.name)));
    let mut written = report::write_outputs(
        &out,
        &series,
        aero_series.as_ref(),
        &twist,
        &summary,
        wing.stroke.period_s,
    )
    .with_context(|| format!("cannot write the outputs in {}", out.display()))
    .map_err(io_failure)?;
    if files.frames > 0 {
        written.push(
            write_frames(&out, &wing, files.frames)
                .with_context(|| {
                    format!(
                        "cannot write the frames in {}",
                        out.join("frames").display()
                    )
                })
                .map_err(io_failure)?,
        );
    }
    print_table(&summary);
    let comparison = match &load_cell {
        Some(path) => {
            let baseline = load_cell::load_cell_baseline(&wing, path).map_err(bad_input)?;
            let c = baseline.comparison();
            let diagnosis = flapsim::diagnose::load_cell::diagnose_load_cell(&baseline);
            let dir = out.join("load_cell");
            flapsim::compare::write_report(&dir, &c.comparison)
                .and_then(|()| write_json(&dir.join("means.json"), &c.means))
                .and_then(|()| write_json(&dir.join("diagnosis.json"), &diagnosis))
                .with_context(|| format!("cannot write the comparison in {}", dir.display()))
                .map_err(io_failure)?;
            print_load_cell(&c, path);
            print_wing_diagnosis(&diagnosis);
            written.push(dir.join("report.html"));
            written.push(dir.join("diagnosis.json"));
            Some(c)
        }
        None => None,
    };
    for f in written {
        println!("wrote {}", f.display());
    }
    let mut bad = Vec::new();
    non_finite(
        &serde_json::to_value(&summary).unwrap_or_default(),
        "summary",
        &mut bad,
    );
    if let Some(c) = &comparison {
        non_finite(
            &serde_json::to_value(&c.comparison.channels).unwrap_or_default(),
            "load_cell",
            &mut bad,
        );
    }
    non_finite_failure("the summary's figures", &bad)
}

/// Writes `value` as pretty JSON with a final newline.
fn write_json(path: &Path, value: &impl serde::Serialize) -> std::io::Result<()> {
    std::fs::write(
        path,
        serde_json::to_string_pretty(value).map_err(std::io::Error::other)? + "\n",
    )
}

fn print_wing_diagnosis(d: &flapsim::diagnose::load_cell::WingDiagnosis) {
    println!(
        "diagnosis over {} complete cycles (what each part of the model, scaled or added, explains of the residual):",
        d.cycles
    );
    println!(
        "  {:<13} {:>10} {:>10} {:>9}  what it says",
        "candidate", "amplitude", "std error", "explains"
    );
    for c in &d.candidates {
        println!(
            "  {:<13} {:>10.4} {:>10.4} {:>8.1} %  {}{}",
            c.name,
            c.amplitude,
            c.amplitude_sd,
            100.0 * c.explained,
            c.meaning,
            if c.significant { " (significant)" } else { "" }
        );
    }
    println!("verdict: {}", d.verdict);
    let best = &d.candidates[0];
    let steps: Vec<String> = d
        .errors
        .iter()
        .zip(&best.errors_after)
        .map(|((c, e), (_, a))| format!("{c} {e:.3} -> {a:.3}"))
        .collect();
    println!(
        "with {} applied at its amplitude: normalised RMS errors {}",
        best.name,
        steps.join(", ")
    );
}

fn print_load_cell(c: &load_cell::LoadCellComparison, path: &Path) {
    let gf = 1.0 / flapsim::measure::units::GRAM_FORCE_N;
    println!(
        "against the load cell {} ({:.0} Hz, {} complete cycles), both wings, aerodynamic + inertial through the rig's filter:",
        path.display(),
        c.rate_hz,
        c.comparison.cycles
    );
    for (r, (_, model_mean, measured_mean)) in c.comparison.channels.iter().zip(&c.means) {
        let worst = r.worst.first().map_or(String::new(), |w| {
            format!("; worst at t/T = {:.3} ({})", w.0, w.1)
        });
        println!(
            "  {:<7} RMS error {:.2} gf = {:.3} of the measured RMS (floor {:.3}), correlation {:.3}, mean model {:.2} gf / measured {:.2} gf{worst}",
            r.channel,
            r.rms_error * gf,
            r.normalized_rms_error,
            r.floor,
            r.correlation,
            model_mean * gf,
            measured_mean * gf
        );
    }
}

/// Writes `n` frames over the cycle into `out/frames` and their collection; returns its path.
fn write_frames(out: &Path, wing: &DeformingWing, n: usize) -> std::io::Result<PathBuf> {
    let dir = out.join("frames");
    std::fs::create_dir_all(&dir)?;
    let mut list = Vec::with_capacity(n);
    for k in 0..n {
        let phase = k as f64 / n as f64;
        let name = format!("wing_{k:04}.vtp");
        let snapshot = shape::snapshot(wing, phase);
        std::fs::write(
            dir.join(&name),
            flapsim::render::vtk::wing_snapshot(&snapshot),
        )?;
        list.push((phase * wing.stroke.period_s, name));
    }
    let pvd = dir.join("wing.pvd");
    std::fs::write(&pvd, flapsim::render::vtk::collection(&list))?;
    Ok(pvd)
}

/// The paths of the values in `v` that are not finite numbers (serde writes them as null).
fn non_finite(v: &serde_json::Value, path: &str, bad: &mut Vec<String>) {
    match v {
        serde_json::Value::Null => bad.push(path.to_string()),
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                non_finite(x, &format!("{path}[{i}]"), bad);
            }
        }
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                non_finite(x, &format!("{path}.{k}"), bad);
            }
        }
        _ => {}
    }
}

/// A part's mean thrust and the extremes of thrust and lift with their phases, gram-force.
fn extremes(thrust: &report::ChannelStats, lift: &report::ChannelStats) -> String {
    let gf = 1.0 / flapsim::measure::units::GRAM_FORCE_N;
    format!(
        "{:>9.3} {:>9.2} @ {:.3} {:>9.2} @ {:.3} {:>9.2} @ {:.3} {:>9.2} @ {:.3}",
        thrust.mean_gf,
        thrust.max_n * gf,
        thrust.phase_of_max,
        thrust.min_n * gf,
        thrust.phase_of_min,
        lift.max_n * gf,
        lift.phase_of_max,
        lift.min_n * gf,
        lift.phase_of_min
    )
}

fn print_table(s: &report::Summary) {
    let gf = 1.0 / flapsim::measure::units::GRAM_FORCE_N;
    println!(
        "{}: {:.4} Hz, flap +-{:.2} deg, phase origin (flap maximum) at {:.4} s; model mass {:.4} g (the weighed mass), glue x{:.4}",
        s.wing,
        s.frequency_hz,
        s.flap_amplitude_deg,
        s.origin_s,
        s.model_mass_kg * 1e3,
        s.glue_scale
    );
    println!("inertial force of the measured wing, gram-force (phase t/T from the flap maximum):");
    println!(
        "{:<10} {:>8} {:>9} {:>16} {:>16} {:>16} {:>16}",
        "part", "mass g", "thrust", "thrust max", "thrust min", "lift max", "lift min"
    );
    for p in s.parts.iter().chain([&s.wing_total]) {
        println!(
            "{:<10} {:>8.3} {}",
            p.name,
            p.mass_kg * 1e3,
            extremes(&p.thrust, &p.lift)
        );
    }
    let noise = s.wing_total.noise_rms_n;
    println!(
        "noise of the wing's force from the markers' scatter (RMS over the cycle): thrust {:.3} gf, lift {:.3} gf ({:.1} % of the lift's RMS)",
        noise[0] * gf,
        noise[2] * gf,
        100.0 * noise[2] / s.wing_total.lift.rms_n
    );
    println!(
        "both wings: thrust mean {:.3} gf, lift {:.2} to {:.2} gf",
        s.both_wings_thrust.mean_gf,
        s.both_wings_lift.min_n * gf,
        s.both_wings_lift.max_n * gf
    );
    for t in &s.twist {
        println!(
            "twist {:<8} {:>7.2} deg @ {:.3} .. {:>7.2} deg @ {:.3}",
            t.rib, t.max_deg, t.phase_of_max, t.min_deg, t.phase_of_min
        );
    }
    println!(
        "tip travel {:.1} mm (rigid {:.1} mm): expansion {:.1} mm, {:.1} %",
        s.expansion.deformed_m * 1e3,
        s.expansion.rigid_m * 1e3,
        s.expansion.expansion_m * 1e3,
        100.0 * s.expansion.fraction
    );
    if let Some(a) = &s.aero {
        print_aero(a);
    }
}

fn print_aero(a: &report::AeroSummary) {
    let gf = 1.0 / flapsim::measure::units::GRAM_FORCE_N;
    println!(
        "aerodynamic force of the measured wing, gram-force: {}{}",
        a.model,
        if a.strips > 0 {
            format!(", {} strips", a.strips)
        } else {
            String::new()
        }
    );
    for w in &a.warnings {
        eprintln!("warning: {w}");
    }
    println!(
        "{:<14} {:>9} {:>16} {:>16} {:>16} {:>16}",
        "part", "thrust", "thrust max", "thrust min", "lift max", "lift min"
    );
    for p in &a.parts {
        println!("{:<14} {}", p.name, extremes(&p.thrust, &p.lift));
    }
    let both = |label: &str, t: &report::ChannelStats, l: &report::ChannelStats| {
        println!(
            "both wings, {label}: thrust mean {:.2} gf (max {:.2} @ {:.3}), lift {:.2} @ {:.3} to {:.2} @ {:.3} gf",
            t.mean_gf,
            t.max_n * gf,
            t.phase_of_max,
            l.min_n * gf,
            l.phase_of_min,
            l.max_n * gf,
            l.phase_of_max
        );
    };
    both("aerodynamic", &a.both_wings_thrust, &a.both_wings_lift);
    both(
        "aerodynamic + inertial",
        &a.both_wings_total_thrust,
        &a.both_wings_total_lift,
    );
    println!(
        "aerodynamic lift's range over the inertial lift's: {:.2}",
        a.lift_range_ratio_aero_to_inertia
    );
}
