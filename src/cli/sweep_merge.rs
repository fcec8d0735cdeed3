//! `flapsim sweep-merge`: the shards of a sweep joined.

use super::sweep::{load_sweep, sweep_error, sweep_plots};
use super::*;

/// The arguments of `flapsim sweep-merge`.
#[derive(Debug, clap::Args)]
pub(crate) struct SweepMergeArgs {
    /// The sweep file the shards ran.
    sweep: PathBuf,
    /// The directory holding runs-shard-K-of-N.csv (default: out/sweep-<sweep name>).
    #[arg(long)]
    out: Option<PathBuf>,
}

impl SweepMergeArgs {
    /// Runs the command.
    pub(crate) fn run(self) -> Result<(), Failure> {
        let SweepMergeArgs { sweep, out } = self;
        sweep_merge_command(&sweep, out)
    }
}

fn sweep_merge_command(path: &Path, out: Option<PathBuf>) -> Result<(), Failure> {
    let sweep = load_sweep(path)?;
    let dir =
        out.unwrap_or_else(|| PathBuf::from("out").join(format!("sweep-{}", sweep.spec.name)));
    let m = flapsim::sweep::merge(&sweep, &dir).map_err(sweep_error)?;
    let table = dir.join("runs.csv");
    eprintln!(
        "{}: merged {} shard files, {} of {} runs, {} failed; wrote {}",
        sweep.spec.name,
        m.shards,
        m.runs,
        sweep.spec.runs.len(),
        m.failed,
        table.display()
    );
    sweep_plots(&sweep, &table, &dir)?;
    if !m.missing.is_empty() {
        let shown: Vec<String> = m.missing.iter().take(20).map(|i| i.to_string()).collect();
        return Err(Failure {
            code: EXIT_RUN_FAILED,
            error: anyhow::anyhow!(
                "{} of {} runs are in no shard (run their shards again with --resume): {}{}",
                m.missing.len(),
                sweep.spec.runs.len(),
                shown.join(", "),
                if m.missing.len() > 20 { ", ..." } else { "" }
            ),
        });
    }
    if m.failed > 0 {
        return Err(Failure {
            code: EXIT_RUN_FAILED,
            error: anyhow::anyhow!("{} runs failed (errors in {})", m.failed, table.display()),
        });
    }
    Ok(())
}
