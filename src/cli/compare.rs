//! `flapsim compare`: the model against a measurement, and the error ladder.

use super::*;

/// The arguments of `flapsim compare`.
#[derive(Debug, clap::Args)]
pub(crate) struct CompareArgs {
    /// Scene file.
    scene: PathBuf,
    /// Measurement sidecar TOML (docs/MEASUREMENTS.md).
    measurement: PathBuf,
    /// Report directory (default: out/compare-<scene name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Switch these effects on first (comma-separated names; docs/EFFECTS.md).
    #[arg(long, value_delimiter = ',')]
    with: Vec<String>,
    /// Add the diagnosed effects one at a time and report the error after each (ladder.csv).
    #[arg(long)]
    ladder: bool,
}

impl CompareArgs {
    /// Runs the command.
    pub(crate) fn run(self) -> Result<(), Failure> {
        let CompareArgs {
            scene,
            measurement,
            out,
            with,
            ladder,
        } = self;
        let sc = Scene::load(&scene)?;
        let names: Vec<&str> = with.iter().map(String::as_str).collect();
        let sc = flapsim::diagnose::with_effects(&sc, &names).map_err(|e| Failure {
            code: EXIT_BAD_INPUT,
            error: anyhow::anyhow!("--with: {e}"),
        })?;
        let m = load_measurement(&measurement)?;
        let base = flapsim::compare::baseline(&sc, &m).map_err(|e| Failure {
            code: EXIT_BAD_INPUT,
            error: e.into(),
        })?;
        let c = base.comparison();
        let dir = out.unwrap_or_else(|| PathBuf::from("out").join(format!("compare-{}", sc.name)));
        flapsim::compare::write_report(&dir, &c)
            .with_context(|| format!("cannot write the report in {}", dir.display()))
            .map_err(io_failure)?;
        let _ = writeln!(
            std::io::stdout(),
            "{}wrote {}",
            flapsim::compare::table(&c),
            dir.display()
        );
        let not_finite: Vec<String> = c
            .channels
            .iter()
            .filter(|ch| !(ch.normalized_rms_error.is_finite() && ch.correlation.is_finite()))
            .map(|ch| ch.channel.clone())
            .collect();
        non_finite_failure("the errors", &not_finite)?;
        if ladder {
            let rungs = flapsim::diagnose::ladder_from(base, &sc, &m, 4).map_err(|e| Failure {
                code: EXIT_BAD_INPUT,
                error: e.into(),
            })?;
            let mut csv_text = String::from(
                "rung,added,channel,normalized_rms_error,floor,calibrated_normalized_rms_error\n",
            );
            for (k, r) in rungs.iter().enumerate() {
                for (c, ((ch, v), f)) in r.errors.iter().zip(&r.floor).enumerate() {
                    // empty where nothing was calibrated
                    let calibrated = r
                        .calibrated_errors
                        .as_ref()
                        .and_then(|e| e.get(c))
                        .map_or(String::new(), |(_, e)| format!("{e:.6}"));
                    csv_text.push_str(&format!(
                        "{k},{},{ch},{v:.6},{f:.6},{calibrated}\n",
                        r.added.as_deref().unwrap_or("none")
                    ));
                }
            }
            std::fs::write(dir.join("ladder.csv"), csv_text)
                .with_context(|| format!("cannot write the ladder in {}", dir.display()))
                .map_err(io_failure)?;
            std::fs::write(
                dir.join("ladder.svg"),
                flapsim::diagnose::ladder_plot(&rungs),
            )
            .with_context(|| format!("cannot write the ladder in {}", dir.display()))
            .map_err(io_failure)?;
            let _ = write!(
                std::io::stdout(),
                "{}",
                flapsim::diagnose::ladder_table(&rungs)
            );
        }
        match c.run_error {
            Some(e) => Err(Failure {
                code: EXIT_RUN_FAILED,
                error: anyhow::anyhow!("the model stopped early: {e}"),
            }),
            None => Ok(()),
        }
    }
}
