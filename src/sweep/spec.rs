//! The sweep file: a base scene, the parameters to vary (any scene field by its dotted path),
//! how to sample them, and which figures to keep.
//!
//! ```toml
//! name = "theta_t_and_amplitude"
//! base = "../scenes/butterfly_senda.toml"   # relative to this file
//! method = "grid"                            # grid | list | latin_hypercube
//! keep = ["lift_mean", "drag_mean"]          # figures per run (default: all)
//! # measurement = "../data/yeo2011/measurement.toml"   # adds nrmse_<channel> figures
//! # samples = 16                             # latin_hypercube: how many runs
//! # seed = 1                                 # latin_hypercube: the sampling seed
//!
//! [[parameter]]
//! path = "kinematics.theta_t.constant_deg"
//! values = [10.0, 20.0, 31.0]                # grid or list
//!
//! [[parameter]]
//! path = "kinematics.beta.fourier_deg.cos[0]"
//! from = 40.0                                # grid: count values from..=to
//! to = 60.0
//! count = 3
//! # min = 40.0, max = 60.0                   # latin_hypercube: the range
//! ```
//!
//! A grid is the Cartesian product, the first parameter varying slowest. A list zips the
//! parameters' `values` (all of one length): run i takes every parameter's i-th value. A Latin
//! hypercube (McKay, Beckman & Conover, Technometrics 21:239, 1979) splits each range into
//! `samples` equal strata, draws one value uniformly inside each stratum and shuffles the strata
//! independently per parameter (Fisher-Yates with the seeded SplitMix64 of [`crate::rng`]), so
//! every one-dimensional projection is evenly covered.

use crate::rng::SplitMix64;
use crate::scene::SceneError;
use crate::scene::error::{ErrorContext, line_col};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: Option<String>,
    base: String,
    #[serde(default = "default_method")]
    method: String,
    keep: Option<Vec<String>>,
    measurement: Option<String>,
    samples: Option<i64>,
    seed: Option<u64>,
    parameter: Vec<ParameterFile>,
}

fn default_method() -> String {
    "grid".to_string()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParameterFile {
    path: String,
    values: Option<Vec<toml::Value>>,
    from: Option<f64>,
    to: Option<f64>,
    count: Option<i64>,
    min: Option<f64>,
    max: Option<f64>,
}

/// How the parameter space is sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Cartesian product.
    Grid,
    /// Zipped lists.
    List,
    /// Latin hypercube with a seed.
    LatinHypercube {
        /// Runs.
        samples: usize,
        /// Seed of the stratum shuffles and draws.
        seed: u64,
    },
}

/// A validated sweep.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// The sweep file.
    pub path: PathBuf,
    /// Name (default: the file stem).
    pub name: String,
    /// The base scene file (resolved against the sweep file's folder).
    pub base: PathBuf,
    /// The base scene's text.
    pub base_src: String,
    /// Sampling method.
    pub method: Method,
    /// Dotted scene paths of the swept parameters, in file order.
    pub parameters: Vec<String>,
    /// Figures to keep (`None`: all that apply).
    pub keep: Option<Vec<String>>,
    /// Measurement sidecar for comparison errors, resolved.
    pub measurement: Option<PathBuf>,
    /// Planned runs: the values of every parameter, run by run (run id = index).
    pub runs: Vec<Vec<toml::Value>>,
}

impl SweepSpec {
    /// Reads and validates a sweep file (the base scene is read, and checked as it stands).
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let src = std::fs::read_to_string(path).map_err(|e| SceneError {
            file: path.to_path_buf(),
            line_col: None,
            field: None,
            message: format!("cannot read the sweep file: {e}"),
        })?;
        Self::parse(path, &src)
    }

    /// Validates sweep text (`path` names it in messages and anchors relative paths).
    pub fn parse(path: &Path, src: &str) -> Result<Self, SceneError> {
        let file: SweepFile = toml::from_str(src).map_err(|e| SceneError {
            file: path.to_path_buf(),
            line_col: e.span().map(|s| line_col(src, s.start)),
            field: None,
            message: e.message().trim().to_string(),
        })?;
        let ctx = ErrorContext { file: path, src };
        let folder = path.parent().unwrap_or(Path::new("."));
        let base = folder.join(&file.base);
        let base_src = std::fs::read_to_string(&base).map_err(|e| {
            ctx.field(
                "base",
                format!("cannot read the base scene {}: {e}", base.display()),
            )
        })?;
        // the base must stand on its own: an error there is the user's scene, not a run's
        crate::scene::Scene::parse(&base, &base_src)?;
        if file.parameter.is_empty() {
            return Err(ctx.field("parameter", "a sweep needs at least one [[parameter]]"));
        }
        let method = sampling_method(&ctx, &file)?;
        let mut axes = Vec::new();
        let mut names: Vec<String> = Vec::new();
        for (i, p) in file.parameter.iter().enumerate() {
            let at = |f: &str| format!("parameter[{i}].{f}");
            crate::scene::edit::check_path(&p.path)
                .map_err(|e| ctx.field(&at("path"), e.to_string()))?;
            if names.contains(&p.path) {
                return Err(ctx.field(&at("path"), format!("`{}` is swept twice", p.path)));
            }
            names.push(p.path.clone());
            axes.push(axis(&ctx, method, p, &at)?);
        }
        let runs = match method {
            Method::Grid => grid(&axes),
            Method::List => {
                let n = axes[0].len();
                if let Some(i) = axes.iter().position(|a| a.len() != n) {
                    return Err(ctx.field(
                        &format!("parameter[{i}].values"),
                        format!(
                            "a list sweep zips the parameters: expected {n} values like parameter[0], got {}",
                            axes[i].len()
                        ),
                    ));
                }
                (0..n)
                    .map(|r| axes.iter().map(|a| a[r].clone()).collect())
                    .collect()
            }
            Method::LatinHypercube { samples, seed } => {
                let ranges: Vec<(f64, f64)> = file
                    .parameter
                    .iter()
                    .map(|p| (p.min.unwrap_or(0.0), p.max.unwrap_or(0.0)))
                    .collect();
                latin_hypercube(&ranges, samples, seed)
                    .into_iter()
                    .map(|row| row.into_iter().map(toml::Value::Float).collect())
                    .collect()
            }
        };
        if runs.len() > 10_000_000 {
            return Err(ctx.field(
                "parameter",
                format!(
                    "{} runs: more than the 10 million a sweep may plan",
                    runs.len()
                ),
            ));
        }
        let name = file.name.unwrap_or_else(|| {
            path.file_stem()
                .map_or("sweep".into(), |s| s.to_string_lossy().into_owned())
        });
        Ok(SweepSpec {
            path: path.to_path_buf(),
            name,
            base,
            base_src,
            method,
            parameters: names,
            keep: file.keep,
            measurement: file.measurement.map(|m| folder.join(m)),
            runs,
        })
    }
}

/// The sweep's `method` with its `samples` and `seed`, each checked (only a latin hypercube
/// takes them).
fn sampling_method(ctx: &ErrorContext, file: &SweepFile) -> Result<Method, SceneError> {
    let method = match file.method.as_str() {
        "grid" => Method::Grid,
        "list" => Method::List,
        "latin_hypercube" => {
            let samples = file.samples.ok_or_else(|| {
                ctx.field("samples", "latin_hypercube needs `samples` (runs, >= 1)")
            })?;
            if !(1..=1_000_000).contains(&samples) {
                return Err(ctx.field(
                    "samples",
                    format!("expected 1 to 1000000 runs, got {samples}"),
                ));
            }
            Method::LatinHypercube {
                samples: samples as usize,
                seed: file.seed.unwrap_or(1),
            }
        }
        other => {
            return Err(ctx.field(
                "method",
                format!("unknown method `{other}`; expected grid, list or latin_hypercube"),
            ));
        }
    };
    if !matches!(method, Method::LatinHypercube { .. }) {
        for (field, present) in [
            ("samples", file.samples.is_some()),
            ("seed", file.seed.is_some()),
        ] {
            if present {
                return Err(ctx.field(field, "only a latin_hypercube sweep takes this"));
            }
        }
    }
    Ok(method)
}

/// One parameter's values (grid, list) or an empty axis (latin hypercube, which draws later).
fn axis(
    ctx: &ErrorContext,
    method: Method,
    p: &ParameterFile,
    at: &dyn Fn(&str) -> String,
) -> Result<Vec<toml::Value>, SceneError> {
    let range = p.from.is_some() || p.to.is_some() || p.count.is_some();
    let bounds = p.min.is_some() || p.max.is_some();
    if let Method::LatinHypercube { .. } = method {
        if p.values.is_some() || range {
            return Err(ctx.field(
                &at("min"),
                "a latin_hypercube parameter takes `min` and `max` only",
            ));
        }
        let (Some(lo), Some(hi)) = (p.min, p.max) else {
            return Err(ctx.field(
                &at("min"),
                "a latin_hypercube parameter needs `min` and `max`",
            ));
        };
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(ctx.field(
                &at("max"),
                format!("expected finite min < max, got min = {lo}, max = {hi}"),
            ));
        }
        return Ok(Vec::new());
    }
    if bounds {
        return Err(ctx.field(
            &at("min"),
            "`min` and `max` belong to latin_hypercube sweeps",
        ));
    }
    match (&p.values, range) {
        (Some(v), false) => {
            if v.is_empty() {
                return Err(ctx.field(&at("values"), "expected at least one value"));
            }
            Ok(v.clone())
        }
        (None, true) if method == Method::Grid => {
            let (Some(from), Some(to), Some(count)) = (p.from, p.to, p.count) else {
                return Err(ctx.field(&at("from"), "a range needs `from`, `to` and `count`"));
            };
            if !(1..=1_000_000).contains(&count) || !from.is_finite() || !to.is_finite() {
                return Err(ctx.field(
                    &at("count"),
                    format!("expected finite from and to and count 1 to 1000000, got {count}"),
                ));
            }
            let n = count as usize;
            Ok((0..n)
                .map(|k| {
                    let f = if n == 1 {
                        0.0
                    } else {
                        k as f64 / (n - 1) as f64
                    };
                    toml::Value::Float(from + (to - from) * f)
                })
                .collect())
        }
        (None, true) => Err(ctx.field(&at("from"), "a list sweep takes `values` only")),
        _ => Err(ctx.field(
            &at("values"),
            "expected either `values = [...]` or `from`, `to`, `count`",
        )),
    }
}

/// The Cartesian product of the axes, the first varying slowest.
fn grid(axes: &[Vec<toml::Value>]) -> Vec<Vec<toml::Value>> {
    let mut runs: Vec<Vec<toml::Value>> = vec![Vec::new()];
    for a in axes {
        runs = runs
            .into_iter()
            .flat_map(|prefix| {
                a.iter().map(move |v| {
                    let mut r = prefix.clone();
                    r.push(v.clone());
                    r
                })
            })
            .collect();
    }
    runs
}

/// Latin hypercube samples: `samples` points in the box `ranges` (McKay, Beckman & Conover
/// 1979), one per stratum of every parameter, strata shuffled per parameter.
pub fn latin_hypercube(ranges: &[(f64, f64)], samples: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64(seed);
    let mut columns = Vec::with_capacity(ranges.len());
    for &(lo, hi) in ranges {
        let mut strata: Vec<usize> = (0..samples).collect();
        for i in (1..samples).rev() {
            let j = (rng.next_u64() % (i as u64 + 1)) as usize;
            strata.swap(i, j);
        }
        let col: Vec<f64> = strata
            .iter()
            .map(|&s| lo + (hi - lo) * (s as f64 + rng.uniform()) / samples as f64)
            .collect();
        columns.push(col);
    }
    (0..samples)
        .map(|r| columns.iter().map(|c| c[r]).collect())
        .collect()
}
