//! One finished run of a sweep ([`Record`]): its parameter values and figures, and the columns
//! of the table it is written into.

/// One finished run.
#[derive(Debug, Clone)]
pub struct Record {
    /// Run id (index into [`SweepSpec::runs`](super::spec::SweepSpec::runs)).
    pub run: usize,
    /// The error, when it failed.
    pub error: Option<String>,
    /// The parameter values, as written in the CSV.
    pub values: Vec<String>,
    /// Figures in column order (`NaN`: undefined or failed).
    pub figures: Vec<f64>,
    /// Steps taken.
    pub steps: usize,
    /// Simulated time reached, s.
    pub t_end: f64,
    /// Wall time of the run, s (not a result: left out when runs are compared).
    pub wall_s: f64,
}

/// The columns of a sweep's table.
#[derive(Debug, Clone)]
pub struct Columns {
    /// Parameter paths.
    pub parameters: Vec<String>,
    /// Figure names (`nrmse_<channel>` included).
    pub figures: Vec<String>,
    /// Their units.
    pub units: Vec<String>,
}

impl Columns {
    /// The CSV header.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["run".to_string(), "status".into(), "error".into()];
        h.extend(self.parameters.iter().cloned());
        h.extend(
            self.figures
                .iter()
                .zip(&self.units)
                .map(|(f, u)| format!("{f} [{u}]")),
        );
        h.extend(["steps".into(), "t_end [s]".into(), "wall_s [s]".into()]);
        h
    }
}

/// A value as the CSV shows it (numbers in Rust's shortest round-trip form).
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => number_text(*f),
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A number as the tables show it: shortest round-trip form, scientific outside [1e-3, 1e6);
/// empty when undefined.
pub fn number_text(x: f64) -> String {
    if !x.is_finite() {
        String::new()
    } else if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

impl Record {
    fn status(&self) -> &'static str {
        if self.error.is_some() { "failed" } else { "ok" }
    }

    /// The CSV fields.
    pub fn csv_fields(&self) -> Vec<String> {
        let mut f = vec![
            self.run.to_string(),
            self.status().to_string(),
            self.error.clone().unwrap_or_default(),
        ];
        f.extend(self.values.iter().cloned());
        f.extend(self.figures.iter().map(|x| number_text(*x)));
        f.extend([
            self.steps.to_string(),
            number_text(self.t_end),
            format!("{:.6}", self.wall_s),
        ]);
        f
    }

    /// The JSON object (one line of `runs.jsonl`).
    pub fn json(&self, columns: &Columns, planned: &[toml::Value]) -> serde_json::Value {
        let params: serde_json::Map<String, serde_json::Value> = columns
            .parameters
            .iter()
            .zip(planned)
            .map(|(p, v)| (p.clone(), serde_json::to_value(v).unwrap_or_default()))
            .collect();
        let figs: serde_json::Map<String, serde_json::Value> = columns
            .figures
            .iter()
            .zip(&self.figures)
            .map(|(n, x)| {
                let v =
                    serde_json::Number::from_f64(*x).map_or(serde_json::Value::Null, Into::into);
                (n.clone(), v)
            })
            .collect();
        serde_json::json!({
            "run": self.run,
            "status": self.status(),
            "error": self.error,
            "parameters": params,
            "figures": figs,
            "steps": self.steps,
            "t_end_s": self.t_end,
            "wall_s": self.wall_s,
        })
    }
}
