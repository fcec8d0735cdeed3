//! `flapsim inertia`: the inertial force of a measured deforming wing, part by part (seed 001).

use super::*;
use flapsim::deform::{DeformError, DeformingWing, inertia, report, shape};

/// The arguments of `flapsim inertia`.
#[derive(Debug, clap::Args)]
pub(crate) struct InertiaArgs {
    /// The wing description (TOML: marker roles, rods, film, weighed mass; docs/DOVE.md).
    wing: PathBuf,
    /// The markers CSV (`t [s]`, `flap [deg]`, `<marker>_x [mm]`, `_y`, `_z`).
    markers: PathBuf,
    /// Output folder (default `out/inertia-<wing name>`).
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

impl From<DeformError> for Failure {
    fn from(e: DeformError) -> Self {
        Failure {
            code: EXIT_BAD_INPUT,
            error: e.into(),
        }
    }
}

impl InertiaArgs {
    /// Runs the command.
    pub(crate) fn run(self) -> Result<(), Failure> {
        let wing = DeformingWing::load(&self.wing, &self.markers)?;
        let samples = self.samples.unwrap_or(wing.build.samples_per_cycle);
        if samples < 8 {
            return Err(Failure {
                code: EXIT_BAD_INPUT,
                error: anyhow::anyhow!(
                    "--samples {samples}: expected at least 8 instants per cycle"
                ),
            });
        }
        let series = inertia::inertia(&wing, samples);
        let twist = shape::rib_twist(&wing, &series.phase);
        let expansion = shape::expansion(&wing, &series.phase);
        let summary = report::summarise(&wing, &series, &twist, expansion);
        let out = self
            .out
            .unwrap_or_else(|| PathBuf::from(format!("out/inertia-{}", wing.build.name)));
        let mut files =
            report::write_outputs(&out, &series, &twist, &summary, wing.stroke.period_s)
                .with_context(|| format!("cannot write the outputs in {}", out.display()))
                .map_err(io_failure)?;
        if self.frames > 0 {
            files.push(
                write_frames(&out, &wing, self.frames)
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
        for f in files {
            println!("wrote {}", f.display());
        }
        let json = serde_json::to_value(&summary).unwrap_or_default();
        let mut bad = Vec::new();
        non_finite(&json, "summary", &mut bad);
        non_finite_failure("the summary's figures", &bad)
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
            "{:<10} {:>8.3} {:>9.3} {:>9.2} @ {:.3} {:>9.2} @ {:.3} {:>9.2} @ {:.3} {:>9.2} @ {:.3}",
            p.name,
            p.mass_kg * 1e3,
            p.thrust.mean_gf,
            p.thrust.max_n * gf,
            p.thrust.phase_of_max,
            p.thrust.min_n * gf,
            p.thrust.phase_of_min,
            p.lift.max_n * gf,
            p.lift.phase_of_max,
            p.lift.min_n * gf,
            p.lift.phase_of_min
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
}
