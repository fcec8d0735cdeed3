//! Parameter sweeps: a base scene, parameters varied by dotted path ([`spec`]), one run per
//! sample in parallel on the CPU cores, one row per run written and flushed as it finishes
//! (`runs.csv` and `runs.jsonl`), so a killed sweep keeps every finished run and `resume`
//! skips them; deterministic shards for batch schedulers and a merge that joins them.
//!
//! A run that fails (its values make an invalid scene, the run diverges, or the code panics)
//! is a row with status `failed` and its error; the sweep goes on.

pub mod figures;
mod merge;
pub mod plots;
mod record;
pub mod spec;

pub use merge::{MergeSummary, TableRow, merge, read_table};
pub use record::{Columns, Record, number_text, value_text};

use crate::flight::trim::TrimError;
use crate::scene::Scene;
use crate::scene::edit;
use crate::sim::Model;
use spec::SweepSpec;
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Errors of a sweep as a whole (a run's own failure is a row, not an error).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file or its base scene is invalid.
    #[error(transparent)]
    Spec(#[from] crate::scene::SceneError),
    /// The measurement named by the sweep cannot be read.
    #[error("{0}")]
    Measurement(String),
    /// A figure named in `keep` does not exist.
    #[error("{file}: field `keep`: {message}")]
    Keep {
        /// The sweep file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Output files cannot be read or written, or do not belong to this sweep.
    #[error("{path}: {message}")]
    Output {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// `--shard` is malformed.
    #[error("--shard {0}: expected K/N with 0 <= K < N (K counts from 0, like a job array index)")]
    Shard(String),
}

/// A deterministic share of a sweep: run ids `r` with `r % count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, from 0.
    pub index: usize,
    /// Shards in all.
    pub count: usize,
}

impl Shard {
    /// Parses `K/N`.
    pub fn parse(s: &str) -> Result<Self, SweepError> {
        let bad = || SweepError::Shard(s.to_string());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether run `id` belongs to this shard.
    pub fn owns(&self, id: usize) -> bool {
        id % self.count == self.index
    }

    /// The file stem of this shard's outputs.
    pub fn stem(&self) -> String {
        format!("runs-shard-{}-of-{}", self.index, self.count)
    }
}

/// Figures from the Floquet analysis of each run's periodic orbit (its `[trim]` search first):
/// `stability_margin = 1 - max |mu|` (positive: stable) and `floquet_max_modulus = max |mu|`,
/// over the multipliers that are not within `NEUTRAL_BAND` of +1: those come from a symmetry or
/// a conserved quantity (z when it is not a trimmed state, the momenta in vacuum) and would pin
/// the margin at 0; with only such multipliers the maximum is 1.
pub const STABILITY_FIGURES: [&str; 2] = ["stability_margin", "floquet_max_modulus"];

/// The largest Floquet multiplier modulus of a run's orbit: the run's `[trim]` search, then the
/// stability of the trimmed scene; `Err` says why there is none.
fn floquet_max(scene: &Scene, src: &str) -> Result<f64, StabilityFigureError> {
    use crate::flight::trim::{PeriodicProblem, stability_problem, trim_problem};
    let spec = scene
        .trim
        .clone()
        .ok_or(StabilityFigureError::NoTrimTable)?;
    let problem = PeriodicProblem::with_text(scene, src.to_string(), spec.periods)?;
    let found = trim_problem(&problem, &spec)?;
    if !found.search.converged {
        return Err(StabilityFigureError::NoOrbit(found.search.message));
    }
    let trimmed = Scene::parse(&scene.path, &found.trimmed).map_err(TrimError::from)?;
    let problem = PeriodicProblem::with_text(&trimmed, found.trimmed.clone(), spec.periods)?;
    Ok(stability_problem(&problem, &spec)?.largest_non_neutral())
}

/// Why a run has no stability figures (written on its row).
#[derive(Debug, thiserror::Error)]
enum StabilityFigureError {
    /// The scene has no `[trim]` table to search its orbit by.
    #[error("no [trim] table")]
    NoTrimTable,
    /// The search did not converge (its message).
    #[error("no periodic orbit: {0}")]
    NoOrbit(String),
    /// The search or the Floquet analysis could not be made.
    #[error(transparent)]
    Trim(#[from] TrimError),
}

/// Why one run of a sweep has no scene (written on its row, not raised: the sweep goes on):
/// a value that cannot be written, or an edited scene that does not validate.
pub type RunSceneError = edit::EditedSceneError;

/// What one run gave.
struct Evaluated {
    figures: Vec<f64>,
    steps: usize,
    t_end: f64,
    error: Option<String>,
}

/// A sweep ready to run: its spec, columns and the measurement for comparison errors.
pub struct Sweep {
    /// The spec.
    pub spec: SweepSpec,
    /// Columns.
    pub columns: Columns,
    measurement: Option<crate::measure::spec::Measurement>,
}

impl Sweep {
    /// Validates the figures to keep against the base scene and loads the measurement.
    pub fn new(spec: SweepSpec) -> Result<Self, SweepError> {
        let base = Scene::parse(&spec.base, &spec.base_src)?;
        let measurement =
            match &spec.measurement {
                Some(p) => Some(crate::measure::spec::load(p).map_err(|e| {
                    SweepError::Measurement(format!("{}: {e}", spec.path.display()))
                })?),
                None => None,
            };
        let channels: Vec<String> = match &measurement {
            Some(m) => {
                crate::compare::prepare(&base, m)
                    .map_err(|e| SweepError::Measurement(format!("{}: {e}", spec.path.display())))?
                    .channels
            }
            None => Vec::new(),
        };
        let applicable = figures::applicable(&base);
        let wanted: Vec<String> = match &spec.keep {
            Some(k) => k.clone(),
            None => applicable
                .iter()
                .map(|s| s.to_string())
                .chain(channels.iter().map(|c| format!("nrmse_{c}")))
                .collect(),
        };
        let mut names = Vec::new();
        let mut units = Vec::new();
        for w in &wanted {
            if let Some(f) = figures::figure(w) {
                names.push(w.clone());
                units.push(f.unit.to_string());
            } else if STABILITY_FIGURES.contains(&w.as_str()) {
                if base.trim.is_none() || base.mode != crate::scene::RunMode::Free {
                    return Err(SweepError::Keep {
                        file: spec.path.clone(),
                        message: format!(
                            "`{w}` needs a free-flight base scene with a [trim] table (each run's orbit is searched, then its Floquet multipliers)"
                        ),
                    });
                }
                names.push(w.clone());
                units.push("-".into());
            } else if let Some(c) = w.strip_prefix("nrmse_") {
                if !channels.iter().any(|x| x == c) {
                    return Err(SweepError::Keep {
                        file: spec.path.clone(),
                        message: format!(
                            "`{w}` needs a measurement with channel `{c}`; the sweep's measurement has [{}]",
                            channels.join(", ")
                        ),
                    });
                }
                names.push(w.clone());
                units.push("-".into());
            } else {
                let known: Vec<&str> = figures::FIGURES.iter().map(|f| f.name).collect();
                let hint = if w.contains("stabil") || w.contains("floquet") {
                    " (the stability figures are stability_margin and floquet_max_modulus)"
                } else {
                    ""
                };
                return Err(SweepError::Keep {
                    file: spec.path.clone(),
                    message: format!(
                        "unknown figure `{w}`{hint}; expected one of {}, {} or nrmse_<channel>",
                        known.join(", "),
                        STABILITY_FIGURES.join(", ")
                    ),
                });
            }
        }
        let columns = Columns {
            parameters: spec.parameters.clone(),
            figures: names,
            units,
        };
        Ok(Sweep {
            spec,
            columns,
            measurement,
        })
    }

    /// The scene of run `id`: the base with the run's values set, validated. An error names the
    /// base file and the field, like any scene error (the row carries the run and its values).
    pub fn scene(&self, id: usize) -> Result<Scene, RunSceneError> {
        self.scene_and_text(id).map(|(s, _)| s)
    }

    /// The scene of run `id` and its text.
    pub fn scene_and_text(&self, id: usize) -> Result<(Scene, String), RunSceneError> {
        let values = &self.spec.runs[id];
        let assignments: Vec<(&str, &toml::Value)> = self
            .spec
            .parameters
            .iter()
            .map(String::as_str)
            .zip(values)
            .collect();
        edit::edited_scene(&self.spec.base, &self.spec.base_src, &assignments)
    }

    /// Runs one sample and gathers its figures. Never panics: a panic inside the run is caught
    /// and recorded as the run's error.
    pub fn execute(&self, id: usize) -> Record {
        let t0 = Instant::now();
        let values: Vec<String> = self.spec.runs[id].iter().map(value_text).collect();
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.evaluate(id)));
        let (error, figures, steps, t_end) = match outcome {
            Ok(Ok(e)) => (e.error, e.figures, e.steps, e.t_end),
            Ok(Err(e)) => (
                Some(e.to_string()),
                vec![f64::NAN; self.columns.figures.len()],
                0,
                0.0,
            ),
            Err(p) => {
                let msg = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "unknown".into());
                (
                    Some(format!("internal error (panic): {msg}")),
                    vec![f64::NAN; self.columns.figures.len()],
                    0,
                    0.0,
                )
            }
        };
        Record {
            run: id,
            error,
            values,
            figures,
            steps,
            t_end,
            wall_s: t0.elapsed().as_secs_f64(),
        }
    }

    /// The run's figures, steps, end time and run error; `Err` when its scene is invalid.
    fn evaluate(&self, id: usize) -> Result<Evaluated, RunSceneError> {
        let (scene, src) = self.scene_and_text(id)?;
        let model = Model::from_scene(&scene);
        let out = crate::sim::run::run(&model, &scene, &mut |_| {});
        let computed = figures::compute(&scene, &out);
        // figures that need more than the run: comparison errors, stability
        let mut extra: BTreeMap<String, f64> = BTreeMap::new();
        let mut error = out.error.as_ref().map(|e| e.to_string());
        let wants_compare = self.columns.figures.iter().any(|f| f.starts_with("nrmse_"));
        if let (Some(m), true, None) = (&self.measurement, wants_compare, &error) {
            match crate::compare::compare(&scene, m) {
                Ok((c, _)) => {
                    for ch in &c.channels {
                        extra.insert(format!("nrmse_{}", ch.channel), ch.normalized_rms_error);
                    }
                    if let Some(e) = c.run_error {
                        error = Some(format!("comparison run: {e}"));
                    }
                }
                Err(e) => error = Some(format!("comparison: {e}")),
            }
        }
        let wants_stability = self
            .columns
            .figures
            .iter()
            .any(|f| STABILITY_FIGURES.contains(&f.as_str()));
        if wants_stability && error.is_none() {
            match floquet_max(&scene, &src) {
                Ok(mu) => {
                    extra.insert("floquet_max_modulus".into(), mu);
                    extra.insert("stability_margin".into(), 1.0 - mu);
                }
                Err(e) => error = Some(format!("stability: {e}")),
            }
        }
        let figs = self
            .columns
            .figures
            .iter()
            .map(|name| {
                computed
                    .iter()
                    .find(|(n, _)| n == name)
                    .map(|(_, v)| *v)
                    .or_else(|| extra.get(name).copied())
                    .unwrap_or(f64::NAN)
            })
            .collect();
        Ok(Evaluated {
            figures: figs,
            steps: out.steps,
            t_end: out.rows.last().map_or(0.0, |r| r.t),
            error,
        })
    }
}

/// The outputs of a sweep (or of one shard) in `dir`.
struct Writers {
    csv: std::fs::File,
    jsonl: std::fs::File,
}

/// Reads a runs CSV written by this sweep: the complete rows by run id. A torn last line (the
/// process killed mid-write) is dropped; a header that is not this sweep's is an error.
fn read_finished(
    path: &Path,
    header: &[String],
    sweep: &Sweep,
) -> Result<BTreeMap<usize, Vec<String>>, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|e| SweepError::Output {
        path: path.to_path_buf(),
        message: format!("cannot read: {e}"),
    })?;
    let complete = match text.rfind('\n') {
        Some(i) => &text[..=i],
        None => "",
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(complete.as_bytes());
    let found: Vec<String> = reader
        .headers()
        .map_err(|e| SweepError::Output {
            path: path.to_path_buf(),
            message: format!("cannot read the header: {e}"),
        })?
        .iter()
        .map(str::to_string)
        .collect();
    if found != header {
        return Err(SweepError::Output {
            path: path.to_path_buf(),
            message: format!(
                "written by a different sweep (header [{}], this sweep's is [{}]); choose another --out",
                found.join(", "),
                header.join(", ")
            ),
        });
    }
    let mut rows = BTreeMap::new();
    for (line, rec) in reader.records().enumerate() {
        let Ok(rec) = rec else { continue };
        if rec.len() != header.len() {
            continue;
        }
        let fields: Vec<String> = rec.iter().map(str::to_string).collect();
        let Ok(id) = fields[0].parse::<usize>() else {
            continue;
        };
        let planned = sweep
            .spec
            .runs
            .get(id)
            .map(|v| v.iter().map(value_text).collect::<Vec<_>>());
        let n = sweep.columns.parameters.len();
        if planned.as_deref() != Some(&fields[3..3 + n]) {
            return Err(SweepError::Output {
                path: path.to_path_buf(),
                message: format!(
                    "line {}: run {id} has values [{}], not this sweep's; the sweep file changed, choose another --out",
                    line + 2,
                    fields[3..3 + n].join(", ")
                ),
            });
        }
        rows.insert(id, fields);
    }
    Ok(rows)
}

fn csv_line(fields: &[String]) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    let _ = w.write_record(fields);
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

pub(crate) fn io_error(path: &Path, what: &str, e: std::io::Error) -> SweepError {
    SweepError::Output {
        path: path.to_path_buf(),
        message: format!("cannot {what}: {e}"),
    }
}

/// What one call of [`run_sweep`] did.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Runs of this shard (all of them when not sharded).
    pub planned: usize,
    /// Already finished before (skipped by resume).
    pub skipped: usize,
    /// Run now.
    pub ran: usize,
    /// Failed, of all the finished runs in the file.
    pub failed: usize,
    /// The CSV written.
    pub csv: PathBuf,
    /// The JSON-lines file written.
    pub jsonl: PathBuf,
    /// GPU engine calls of the runs and the dispatches that served them, when batching was on
    /// (both 0 when no run used a GPU).
    pub gpu_batch: Option<crate::induced::batch::BatchStats>,
}

/// Options of a sweep call.
#[derive(Debug, Clone)]
pub struct Options {
    /// Output folder.
    pub out: PathBuf,
    /// Skip runs already in the output.
    pub resume: bool,
    /// Run one share only.
    pub shard: Option<Shard>,
    /// Worker threads (`None`: all cores).
    pub jobs: Option<usize>,
    /// Batch the GPU calls of runs running at the same time, each call waiting at most this
    /// long for the others (`None`: every run dispatches alone). See `induced::batch`.
    pub gpu_batch_wait: Option<std::time::Duration>,
}

/// Runs a sweep (or a shard of it): every run not yet finished, in parallel, each row written
/// and flushed as it finishes. `on_finish` sees every record (for a progress bar).
pub fn run_sweep(
    sweep: &Sweep,
    opts: &Options,
    on_finish: &(dyn Fn(&Record, usize, usize) + Sync),
) -> Result<Summary, SweepError> {
    std::fs::create_dir_all(&opts.out).map_err(|e| io_error(&opts.out, "create the folder", e))?;
    let stem = opts.shard.map_or("runs".to_string(), |s| s.stem());
    let csv_path = opts.out.join(format!("{stem}.csv"));
    let jsonl_path = opts.out.join(format!("{stem}.jsonl"));
    let header = sweep.columns.header();
    let exists = csv_path.exists();
    if exists && !opts.resume {
        return Err(SweepError::Output {
            path: csv_path,
            message: "exists; pass --resume to continue that sweep, or choose another --out".into(),
        });
    }
    let finished = if exists {
        read_finished(&csv_path, &header, sweep)?
    } else {
        BTreeMap::new()
    };
    keep_complete_rows(&csv_path, &jsonl_path, &header, &finished)?;
    let open = |p: &Path| {
        std::fs::OpenOptions::new()
            .append(true)
            .open(p)
            .map_err(|e| io_error(p, "open for appending", e))
    };
    let writers = Mutex::new(Writers {
        csv: open(&csv_path)?,
        jsonl: open(&jsonl_path)?,
    });
    let todo: Vec<usize> = (0..sweep.spec.runs.len())
        .filter(|id| opts.shard.is_none_or(|s| s.owns(*id)))
        .filter(|id| !finished.contains_key(id))
        .collect();
    let planned = (0..sweep.spec.runs.len())
        .filter(|id| opts.shard.is_none_or(|s| s.owns(*id)))
        .count();
    let before_failed = finished.values().filter(|f| f[1] == "failed").count();
    let write_error: Mutex<Option<SweepError>> = Mutex::new(None);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let failed = std::sync::atomic::AtomicUsize::new(0);
    let (pool, batch_group) = worker_pool(opts)?;
    pool.install(|| {
        use rayon::prelude::*;
        todo.par_iter().with_max_len(1).for_each(|&id| {
            if write_error.lock().map(|e| e.is_some()).unwrap_or(true) {
                return;
            }
            let rec = sweep.execute(id);
            let json = rec.json(&sweep.columns, &sweep.spec.runs[id]).to_string() + "\n";
            let line = csv_line(&rec.csv_fields());
            let result = writers
                .lock()
                .map_err(|_| "a writer panicked".to_string())
                .and_then(|mut w| {
                    // JSON first: a row in the CSV always has its JSON line
                    w.jsonl
                        .write_all(json.as_bytes())
                        .and_then(|_| w.jsonl.flush())
                        .and_then(|_| w.csv.write_all(line.as_bytes()))
                        .and_then(|_| w.csv.flush())
                        .map_err(|e| e.to_string())
                });
            if let Err(e) = result {
                if let Ok(mut slot) = write_error.lock() {
                    slot.get_or_insert(SweepError::Output {
                        path: csv_path.clone(),
                        message: format!("cannot append run {id}: {e}"),
                    });
                }
                return;
            }
            if rec.error.is_some() {
                failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            on_finish(&rec, n, todo.len());
        });
    });
    if let Some(e) = write_error.into_inner().ok().flatten() {
        return Err(e);
    }
    Ok(Summary {
        planned,
        skipped: planned - todo.len(),
        ran: done.into_inner(),
        failed: before_failed + failed.into_inner(),
        csv: csv_path,
        jsonl: jsonl_path,
        gpu_batch: batch_group.map(|g| g.stats()),
    })
}

/// Rewrites a resumed sweep's two files with the complete rows `finished` only (the CSV's and
/// their JSON lines, each once), so a line torn by a kill never survives.
fn keep_complete_rows(
    csv_path: &Path,
    jsonl_path: &Path,
    header: &[String],
    finished: &BTreeMap<usize, Vec<String>>,
) -> Result<(), SweepError> {
    let mut csv_text = csv_line(header);
    for fields in finished.values() {
        csv_text.push_str(&csv_line(fields));
    }
    let old_json = std::fs::read_to_string(jsonl_path).unwrap_or_default();
    let mut json_text = String::new();
    let mut json_seen = BTreeSet::new();
    for line in old_json.lines() {
        let id = serde_json::from_str::<serde_json::Value>(line)
            .ok()
            .and_then(|v| v.get("run").and_then(serde_json::Value::as_u64));
        if let Some(id) = id.map(|i| i as usize)
            && finished.contains_key(&id)
            && json_seen.insert(id)
        {
            json_text.push_str(line);
            json_text.push('\n');
        }
    }
    std::fs::write(csv_path, &csv_text).map_err(|e| io_error(csv_path, "write", e))?;
    std::fs::write(jsonl_path, &json_text).map_err(|e| io_error(jsonl_path, "write", e))?;
    Ok(())
}

/// The sweep's worker threads (`--jobs`), each entering the GPU batch group when `opts` asks
/// for batching, and that group.
fn worker_pool(
    opts: &Options,
) -> Result<
    (
        rayon::ThreadPool,
        Option<std::sync::Arc<crate::induced::batch::BatchGroup>>,
    ),
    SweepError,
> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(j) = opts.jobs {
        pool = pool.num_threads(j.max(1));
    }
    let batch_group = opts
        .gpu_batch_wait
        .map(crate::induced::batch::BatchGroup::new);
    if let Some(group) = &batch_group {
        let group = group.clone();
        pool = pool.start_handler(move |_| crate::induced::batch::enter(Some(group.clone())));
    }
    let pool = pool.build().map_err(|e| SweepError::Output {
        path: opts.out.clone(),
        message: format!("cannot start the worker threads: {e}"),
    })?;
    Ok((pool, batch_group))
}
