//! `flapsim sweep`: a parameter sweep (and the helpers `sweep-merge` shares).

use super::*;

/// The arguments of `flapsim sweep`.
#[derive(Debug, clap::Args)]
pub(crate) struct SweepArgs {
    /// Sweep file (TOML: base scene, parameters by dotted path, method, figures to keep).
    sweep: PathBuf,
    /// Output directory (default: out/sweep-<sweep name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue a sweep in DIR: skip the runs already written.
    #[arg(long)]
    resume: bool,
    /// Run only share K of N (runs with id % N == K, K from 0), into
    /// runs-shard-K-of-N.csv; join the shards with `flapsim sweep-merge`.
    #[arg(long)]
    shard: Option<String>,
    /// Worker threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// On a GPU backend, batch the engine calls of the runs running at the same time into
    /// one dispatch, each call waiting at most this long for the others (0: no batching).
    #[arg(long, default_value_t = 2.0)]
    gpu_batch_wait_ms: f64,
    /// Never draw a progress bar.
    #[arg(long)]
    quiet: bool,
}

impl SweepArgs {
    /// Runs the command.
    pub(crate) fn run(self) -> Result<(), Failure> {
        let SweepArgs {
            sweep,
            out,
            resume,
            shard,
            jobs,
            gpu_batch_wait_ms,
            quiet,
        } = self;
        sweep_command(
            &sweep,
            out,
            resume,
            shard.as_deref(),
            jobs,
            gpu_batch_wait_ms,
            quiet,
        )
    }
}

pub(super) fn load_sweep(path: &Path) -> Result<flapsim::sweep::Sweep, Failure> {
    let bad = |e: anyhow::Error| Failure {
        code: EXIT_BAD_INPUT,
        error: e,
    };
    let spec = flapsim::sweep::spec::SweepSpec::load(path).map_err(|e| bad(e.into()))?;
    flapsim::sweep::Sweep::new(spec).map_err(|e| bad(e.into()))
}

pub(super) fn sweep_error(e: flapsim::sweep::SweepError) -> Failure {
    let code = match e {
        flapsim::sweep::SweepError::Output { .. } => EXIT_IO,
        _ => EXIT_BAD_INPUT,
    };
    Failure {
        code,
        error: e.into(),
    }
}

pub(super) fn sweep_plots(
    sweep: &flapsim::sweep::Sweep,
    table: &Path,
    dir: &Path,
) -> Result<(), Failure> {
    let plots = flapsim::sweep::plots::write(sweep, table, dir).map_err(sweep_error)?;
    if !plots.is_empty() {
        eprintln!(
            "summary plots: {} in {}",
            plots.len(),
            dir.join("plots").display()
        );
    }
    Ok(())
}

fn sweep_command(
    path: &Path,
    out: Option<PathBuf>,
    resume: bool,
    shard: Option<&str>,
    jobs: Option<usize>,
    gpu_batch_wait_ms: f64,
    quiet: bool,
) -> Result<(), Failure> {
    if !(gpu_batch_wait_ms.is_finite() && gpu_batch_wait_ms >= 0.0) {
        return Err(Failure {
            code: EXIT_BAD_INPUT,
            error: anyhow::anyhow!(
                "--gpu-batch-wait-ms: expected a finite time >= 0 in milliseconds, got {gpu_batch_wait_ms}"
            ),
        });
    }
    let sweep = load_sweep(path)?;
    let shard = shard
        .map(flapsim::sweep::Shard::parse)
        .transpose()
        .map_err(|e| Failure {
            code: EXIT_BAD_INPUT,
            error: e.into(),
        })?;
    let out =
        out.unwrap_or_else(|| PathBuf::from("out").join(format!("sweep-{}", sweep.spec.name)));
    let opts = flapsim::sweep::Options {
        out: out.clone(),
        resume,
        shard,
        jobs,
        gpu_batch_wait: (gpu_batch_wait_ms > 0.0)
            .then(|| std::time::Duration::from_secs_f64(gpu_batch_wait_ms * 1e-3)),
    };
    let bar = std::sync::Mutex::new(progress::Progress::new(!quiet));
    let failed = std::sync::atomic::AtomicUsize::new(0);
    let summary = flapsim::sweep::run_sweep(&sweep, &opts, &|rec, done, total| {
        if let Some(e) = &rec.error {
            failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if let Ok(mut b) = bar.lock() {
                b.finish();
            }
            eprintln!("run {} failed: {e}", rec.run);
        }
        if let Ok(mut b) = bar.lock() {
            let f = failed.load(std::sync::atomic::Ordering::Relaxed);
            b.update_with(
                done as f64 / total.max(1) as f64,
                &format!("{done}/{total} runs, {f} failed"),
            );
        }
    })
    .map_err(sweep_error)?;
    if let Ok(mut b) = bar.lock() {
        b.finish();
    }
    eprintln!(
        "{}: {} runs planned{}, {} already done, {} run now, {} failed; wrote {} and {}",
        sweep.spec.name,
        summary.planned,
        shard.map_or(String::new(), |s| format!(
            " in shard {}/{}",
            s.index, s.count
        )),
        summary.skipped,
        summary.ran,
        summary.failed,
        summary.csv.display(),
        summary.jsonl.display()
    );
    if let Some(b) = summary.gpu_batch.filter(|b| b.calls > 0) {
        eprintln!(
            "GPU: {} engine calls in {} batched dispatches ({:.2} calls per dispatch)",
            b.calls,
            b.dispatches,
            b.calls as f64 / b.dispatches.max(1) as f64
        );
    }
    if shard.is_none() {
        sweep_plots(&sweep, &summary.csv, &out)?;
    }
    if summary.failed > 0 {
        return Err(Failure {
            code: EXIT_RUN_FAILED,
            error: anyhow::anyhow!(
                "{} of {} runs failed (their errors are in {})",
                summary.failed,
                summary.planned,
                summary.csv.display()
            ),
        });
    }
    Ok(())
}
