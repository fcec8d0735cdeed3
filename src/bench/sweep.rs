//! Sweep throughput: a sweep of a shipped scene with one worker and with every core.

use super::*;

/// Sweep throughput: a sweep of a shipped scene run with one worker and with every core.
#[derive(Debug, Clone, Serialize)]
pub struct SweepThroughput {
    /// Scene name.
    pub case: String,
    /// Runs in the sweep.
    pub runs: usize,
    /// Worker threads.
    pub workers: usize,
    /// Wall time of the whole sweep (rows written), s.
    pub wall_s: f64,
    /// Runs per second.
    pub runs_per_s: f64,
    /// Runs per second per worker.
    pub runs_per_s_per_core: f64,
    /// The backend the runs asked for (the base scene's, or the case's override).
    pub backend: String,
    /// Whether the runs' GPU calls were batched (`induced::batch`).
    pub gpu_batch: bool,
    /// Engine calls per dispatch, when batched and on a GPU.
    pub calls_per_dispatch: Option<f64>,
    /// Why it did not run, if it did not.
    pub note: Option<String>,
}

/// One sweep-throughput case.
#[derive(Debug, Clone)]
pub struct SweepCase {
    /// Base scene file.
    pub scene: &'static str,
    /// Runs.
    pub runs: usize,
    /// Run on this backend rather than the scene's, for one wingbeat (the GPU cases: every
    /// core, batched and not, side by side), or `None` (the scene as shipped, one worker and
    /// every core).
    pub gpu: Option<Backend>,
}

/// A sweep of `case.runs` thorax angles (0 to 40 deg) of a shipped scene on `workers` threads,
/// rows written to a temporary folder as a real sweep does; a GPU case runs one wingbeat on its
/// backend, its calls batched (`induced::batch`, 2 ms wait as `flapsim sweep`) or not.
pub(super) fn sweep_throughput(case: &SweepCase, workers: usize, batch: bool) -> SweepThroughput {
    let path = case.scene;
    let runs = case.runs;
    let mut row = SweepThroughput {
        case: path.into(),
        runs,
        workers,
        wall_s: 0.0,
        runs_per_s: 0.0,
        runs_per_s_per_core: 0.0,
        backend: "scene's".into(),
        gpu_batch: batch,
        calls_per_dispatch: None,
        note: None,
    };
    let out = std::env::temp_dir().join(format!(
        "flapsim-bench-sweep-{}-{workers}-{batch}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&out);
    let base = match base_scene(case, &out) {
        Ok(b) => b,
        Err(e) => {
            row.note = Some(format!("skipped: {path}: {e:#}"));
            return row;
        }
    };
    if let Some(b) = case.gpu {
        row.backend = b.name().into();
        if let Err(e) = Engine::new(b) {
            row.note = Some(format!("skipped: {e}"));
            return row;
        }
    }
    let text = format!(
        "base = {:?}\n[[parameter]]\npath = \"kinematics.theta_t.constant_deg\"\nfrom = 0.0\nto = 40.0\ncount = {runs}\n",
        base.display().to_string()
    );
    let spec =
        crate::sweep::spec::SweepSpec::parse(std::path::Path::new("bench-sweep.toml"), &text);
    let sweep = match spec
        .map_err(|e| e.to_string())
        .and_then(|s| crate::sweep::Sweep::new(s).map_err(|e| e.to_string()))
    {
        Ok(s) => s,
        Err(e) => {
            row.note = Some(format!("skipped: {e}"));
            return row;
        }
    };
    if let Ok(scene) = crate::scene::Scene::parse(&sweep.spec.base, &sweep.spec.base_src) {
        row.case = scene.name;
    }
    let opts = crate::sweep::Options {
        out: out.clone(),
        resume: false,
        shard: None,
        jobs: Some(workers),
        gpu_batch_wait: batch.then(|| std::time::Duration::from_millis(2)),
    };
    let start = Instant::now();
    let result = crate::sweep::run_sweep(&sweep, &opts, &|_, _, _| {});
    row.wall_s = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&out);
    match result {
        Ok(s) if s.failed == 0 => {
            row.runs_per_s = runs as f64 / row.wall_s;
            row.runs_per_s_per_core = row.runs_per_s / workers as f64;
            row.calls_per_dispatch = s
                .gpu_batch
                .filter(|b| b.dispatches > 0)
                .map(|b| b.calls as f64 / b.dispatches as f64);
        }
        Ok(s) => row.note = Some(format!("{} runs failed", s.failed)),
        Err(e) => row.note = Some(format!("failed: {e}")),
    }
    row
}

/// The base scene of a sweep case: the shipped file, or (a GPU case) a copy in `dir` on the
/// case's backend for one wingbeat.
pub(super) fn base_scene(
    case: &SweepCase,
    dir: &std::path::Path,
) -> anyhow::Result<std::path::PathBuf> {
    use anyhow::Context;
    let path = std::fs::canonicalize(case.scene).with_context(|| case.scene.to_string())?;
    let Some(backend) = case.gpu else {
        return Ok(path);
    };
    let src = std::fs::read_to_string(&path).with_context(|| path.display().to_string())?;
    let edited = crate::scene::edit::apply(
        &src,
        &[
            ("run.backend", &toml::Value::String(backend.name().into())),
            ("run.cycles", &toml::Value::Float(1.0)),
        ],
    )
    .with_context(|| path.display().to_string())?;
    std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
    let copy = dir.join("base.toml");
    std::fs::write(&copy, edited).with_context(|| copy.display().to_string())?;
    Ok(copy)
}

/// Each sweep case with one worker and every core (a CPU case), or every core without and with
/// the GPU batching (a GPU case).
pub(super) fn sweeps(
    settings: &Settings,
    peak: &Peak,
    log: &mut dyn FnMut(&str),
) -> Vec<SweepThroughput> {
    let mut sweeps = Vec::new();
    for case in &settings.sweep_cases {
        let variants: Vec<(usize, bool)> = match case.gpu {
            None => vec![(1, false), (peak.threads, false)],
            Some(_) => vec![(peak.threads, false), (peak.threads, true)],
        };
        for (workers, batch) in variants {
            let row = sweep_throughput(case, workers, batch);
            match &row.note {
                Some(n) => log(&format!("sweep {}: {n}", case.scene)),
                None => log(&format!(
                    "sweep {} ({}{}) {} runs on {} workers: {:.3} s, {:.1} runs/s, {:.1} runs/s/core",
                    row.case,
                    row.backend,
                    if row.gpu_batch { ", batched" } else { "" },
                    row.runs,
                    row.workers,
                    row.wall_s,
                    row.runs_per_s,
                    row.runs_per_s_per_core
                )),
            }
            sweeps.push(row);
        }
    }
    sweeps
}
