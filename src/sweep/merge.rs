//! Merging the shards of a sweep run on several machines into one table, and reading a table
//! back.

use super::*;

/// What a merge found.
#[derive(Debug, Clone, Default)]
pub struct MergeSummary {
    /// Shard files read.
    pub shards: usize,
    /// Runs in the merged table.
    pub runs: usize,
    /// Planned runs missing from every shard.
    pub missing: Vec<usize>,
    /// Failed runs.
    pub failed: usize,
}

/// Joins the shard outputs `runs-shard-K-of-N.{csv,jsonl}` in `dir` into `runs.csv` and
/// `runs.jsonl`, ordered by run id. Runs missing from every shard are listed (the merged
/// table keeps what exists).
pub fn merge(sweep: &Sweep, dir: &Path) -> Result<MergeSummary, SweepError> {
    let header = sweep.columns.header();
    let entries = std::fs::read_dir(dir).map_err(|e| io_error(dir, "list", e))?;
    let mut shard_files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("runs-shard-") && n.ends_with(".csv"))
        })
        .collect();
    shard_files.sort();
    if shard_files.is_empty() {
        return Err(SweepError::Output {
            path: dir.to_path_buf(),
            message: "no shard outputs (runs-shard-K-of-N.csv) to merge".into(),
        });
    }
    let mut rows: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    let mut json: BTreeMap<usize, String> = BTreeMap::new();
    for f in &shard_files {
        for (id, fields) in read_finished(f, &header, sweep)? {
            if rows.insert(id, fields).is_some() {
                return Err(SweepError::Output {
                    path: f.clone(),
                    message: format!("run {id} is in more than one shard file"),
                });
            }
        }
        let jf = f.with_extension("jsonl");
        for line in std::fs::read_to_string(&jf).unwrap_or_default().lines() {
            if let Some(id) = serde_json::from_str::<serde_json::Value>(line)
                .ok()
                .and_then(|v| v.get("run").and_then(serde_json::Value::as_u64))
            {
                json.insert(id as usize, line.to_string());
            }
        }
    }
    let mut csv_text = csv_line(&header);
    let mut json_text = String::new();
    for (id, fields) in &rows {
        csv_text.push_str(&csv_line(fields));
        if let Some(j) = json.get(id) {
            json_text.push_str(j);
            json_text.push('\n');
        }
    }
    let csv_path = dir.join("runs.csv");
    std::fs::write(&csv_path, csv_text).map_err(|e| io_error(&csv_path, "write", e))?;
    let jsonl_path = dir.join("runs.jsonl");
    std::fs::write(&jsonl_path, json_text).map_err(|e| io_error(&jsonl_path, "write", e))?;
    Ok(MergeSummary {
        shards: shard_files.len(),
        runs: rows.len(),
        missing: (0..sweep.spec.runs.len())
            .filter(|id| !rows.contains_key(id))
            .collect(),
        failed: rows.values().filter(|f| f[1] == "failed").count(),
    })
}

/// One row of a finished table as numbers.
#[derive(Debug, Clone)]
pub struct TableRow {
    /// Parameter values (`NaN` where not a number).
    pub parameters: Vec<f64>,
    /// Figures (`NaN` where empty).
    pub figures: Vec<f64>,
}

/// Reads a finished sweep table back: per run, the parameter values and figures as numbers
/// (`NaN` for empty or non-numeric cells).
pub fn read_table(sweep: &Sweep, path: &Path) -> Result<Vec<TableRow>, SweepError> {
    let rows = read_finished(path, &sweep.columns.header(), sweep)?;
    let np = sweep.columns.parameters.len();
    let nf = sweep.columns.figures.len();
    let num = |s: &String| s.parse::<f64>().unwrap_or(f64::NAN);
    Ok(rows
        .values()
        .map(|f| TableRow {
            parameters: f[3..3 + np].iter().map(num).collect(),
            figures: f[3 + np..3 + np + nf].iter().map(num).collect(),
        })
        .collect())
}
