//! The measured deforming wing's pipeline timed by stage (issue 21: the whole pipeline on the
//! synthetic Dove, 3 cycles of free wake, in under a minute on the 2-core development machine):
//! the files read and fitted (markers, Fourier series, map, mass model), the inertia over a
//! cycle, the aerodynamic model the description names (the vortex lattice with its free wake,
//! or the blade elements), and with a load cell the comparison and its diagnosis.

use crate::deform::{DeformingWing, aero, inertia};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// The files of one pipeline run: a folder as `tools/dove_markers.py` writes it (`wing.toml`,
/// `markers.csv` and, when present, `load_cell.csv`).
#[derive(Debug, Clone)]
pub struct WingLoadsCase {
    /// The folder.
    pub dir: PathBuf,
}

/// Its timing, s per stage.
#[derive(Debug, Clone, Serialize)]
pub struct WingLoadsTiming {
    /// The folder.
    pub dir: String,
    /// The aerodynamic model as the summary names it.
    pub model: String,
    /// Reading the files, the fits, the map and the mass model.
    pub load_s: f64,
    /// The inertia over one cycle (340 instants).
    pub inertia_s: f64,
    /// The aerodynamic model over one cycle (340 instants; the lattice's whole run).
    pub aero_s: f64,
    /// The load cell's comparison (the model at its instants) and the diagnosis, when there is
    /// a load cell.
    pub load_cell_s: Option<f64>,
    /// The sum.
    pub total_s: f64,
    /// Both wings' mean aerodynamic thrust, gram-force.
    pub mean_thrust_gf: f64,
    /// Why it did not run, when it did not.
    pub note: Option<String>,
}

/// Runs the pipeline on `case`, stage by stage.
pub(super) fn wing_loads_timing(case: &WingLoadsCase) -> WingLoadsTiming {
    let mut row = WingLoadsTiming {
        dir: case.dir.display().to_string(),
        model: String::new(),
        load_s: f64::NAN,
        inertia_s: f64::NAN,
        aero_s: f64::NAN,
        load_cell_s: None,
        total_s: f64::NAN,
        mean_thrust_gf: f64::NAN,
        note: None,
    };
    let result = (|| -> anyhow::Result<()> {
        let file = |name: &str| case.dir.join(name);
        let start = Instant::now();
        let wing = DeformingWing::load(&file("wing.toml"), &file("markers.csv"))?;
        row.load_s = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let series = inertia::inertia(&wing, 340);
        row.inertia_s = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let a = aero::aero(&wing, 340)?;
        row.aero_s = start.elapsed().as_secs_f64();
        let summary = crate::deform::report::summarise_aero(&wing.build.aero, &a, &series);
        row.model = summary.model;
        row.mean_thrust_gf = summary.both_wings_thrust.mean_gf;
        let cell = file("load_cell.csv");
        if cell.exists() {
            let start = Instant::now();
            let baseline = crate::compare::load_cell::load_cell_baseline(&wing, &cell)?;
            let _ = baseline.comparison();
            let _ = crate::diagnose::load_cell::diagnose_load_cell(&baseline);
            row.load_cell_s = Some(start.elapsed().as_secs_f64());
        }
        row.total_s = row.load_s + row.inertia_s + row.aero_s + row.load_cell_s.unwrap_or(0.0);
        Ok(())
    })();
    if let Err(e) = result {
        row.note = Some(format!("failed: {e:#}"));
    }
    row
}

/// The rows of the pipeline's timing.
pub(super) fn wing_loads_table(rows: &[WingLoadsTiming]) -> String {
    let mut s = String::new();
    if !rows.is_empty() {
        s.push_str("the measured wing's pipeline (s: load and fit, inertia, aerodynamics, load cell and diagnosis, total):\n");
    }
    for r in rows {
        match &r.note {
            Some(n) => s.push_str(&format!("  {}: {n}\n", r.dir)),
            None => s.push_str(&format!(
                "  {}: {:.2} + {:.2} + {:.2} + {} = {:.2} s, mean thrust {:.2} gf; {}\n",
                r.dir,
                r.load_s,
                r.inertia_s,
                r.aero_s,
                r.load_cell_s
                    .map_or_else(|| "-".to_string(), |t| format!("{t:.2}")),
                r.total_s,
                r.mean_thrust_gf,
                r.model
            )),
        }
    }
    s
}
