//! `flapsim diagnose`: which effect the model lacks.

use super::*;

/// The arguments of `flapsim diagnose`.
#[derive(Debug, clap::Args)]
pub(crate) struct DiagnoseArgs {
    /// Scene file.
    scene: PathBuf,
    /// Measurement sidecar TOML.
    measurement: PathBuf,
    /// Report directory (default: out/diagnose-<scene name>).
    #[arg(long)]
    out: Option<PathBuf>,
}

impl DiagnoseArgs {
    /// Runs the command.
    pub(crate) fn run(self) -> Result<(), Failure> {
        let DiagnoseArgs {
            scene,
            measurement,
            out,
        } = self;
        let sc = Scene::load(&scene)?;
        let m = load_measurement(&measurement)?;
        let d = flapsim::diagnose::diagnose(&sc, &m).map_err(|e| Failure {
            code: EXIT_BAD_INPUT,
            error: e.into(),
        })?;
        let dir = out.unwrap_or_else(|| PathBuf::from("out").join(format!("diagnose-{}", sc.name)));
        std::fs::create_dir_all(&dir)
            .and_then(|_| {
                std::fs::write(
                    dir.join("diagnosis.json"),
                    serde_json::to_string_pretty(&d).unwrap_or_default() + "\n",
                )
            })
            .and_then(|_| match flapsim::diagnose::selection_path_plot(&d) {
                Some(svg) => std::fs::write(dir.join("selection_path.svg"), svg),
                None => Ok(()),
            })
            .and_then(|_| match d.ladder.len() {
                0 | 1 => Ok(()),
                _ => std::fs::write(
                    dir.join("ladder.svg"),
                    flapsim::diagnose::ladder_plot(&d.ladder),
                ),
            })
            .and_then(|_| std::fs::write(dir.join("diagnosis.html"), flapsim::diagnose::page(&d)))
            .with_context(|| format!("cannot write the report in {}", dir.display()))
            .map_err(io_failure)?;
        let _ = writeln!(
            std::io::stdout(),
            "{}{}wrote {}",
            flapsim::diagnose::table(&d),
            match d.ladder.len() {
                0 | 1 => String::new(),
                _ => flapsim::diagnose::ladder_table(&d.ladder),
            },
            dir.join("diagnosis.json").display()
        );
        let not_finite: Vec<String> = d
            .baseline
            .iter()
            .filter(|(_, e)| !e.is_finite())
            .map(|(ch, _)| ch.clone())
            .collect();
        non_finite_failure("the errors", &not_finite)
    }
}
