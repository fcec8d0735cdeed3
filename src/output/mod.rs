//! Run outputs: the time-series CSV and the JSON manifest written next to it.

use crate::dynamics::winged::{COORDINATES, coordinate};
use crate::scene::Scene;
use crate::sim::{Row, RunOutput};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Column header of the time series (units in brackets, angles in degrees).
pub fn csv_header() -> Vec<String> {
    let mut h = vec!["t [s]".to_string(), "x [m]".into(), "z [m]".into()];
    let angles = &COORDINATES[coordinate::THETA_T..];
    for a in angles {
        h.push(format!("{a} [deg]"));
    }
    h.extend(["x_dot [m/s]".into(), "z_dot [m/s]".into()]);
    for a in angles {
        h.push(format!("{a}_dot [deg/s]"));
    }
    h.extend(["lift [N]".into(), "drag [N]".into(), "moment [N m]".into()]);
    for w in ["wing_left", "wing_right"] {
        for c in ["x", "y", "z"] {
            h.push(format!("{w}_force_{c} [N]"));
        }
        for c in ["x", "y", "z"] {
            h.push(format!("{w}_moment_{c} [N m]"));
        }
    }
    h.push("aero_power [W]".into());
    for a in coordinate::JOINTS.map(|j| COORDINATES[j]) {
        h.push(format!("tau_{a} [N m]"));
    }
    h
}

/// One row as numbers in header order.
pub fn csv_values(r: &Row) -> Vec<f64> {
    let mut v = vec![r.t, r.q[0], r.q[1]];
    v.extend(r.q[2..].iter().map(|a| a.to_degrees()));
    v.extend([r.qd[0], r.qd[1]]);
    v.extend(r.qd[2..].iter().map(|a| a.to_degrees()));
    v.extend([r.lift, r.drag, r.moment]);
    for w in 0..2 {
        v.extend(r.aero.wing_force[w].to_array());
        v.extend(r.aero.wing_moment[w].to_array());
    }
    v.push(r.aero.power);
    v.extend(r.joint_torque);
    v
}

/// Writes the rows as CSV.
pub fn write_csv(path: &Path, rows: &[Row]) -> std::io::Result<()> {
    let file = std::fs::File::create(path)?;
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(file));
    w.write_record(csv_header())?;
    for r in rows {
        w.write_record(csv_values(r).iter().map(|x| format!("{x:.9e}")))?;
    }
    w.flush()?;
    Ok(())
}

/// Wall time of each stage, s.
#[derive(Debug, Clone, Default, Serialize)]
pub struct StageTimes {
    /// Reading and validating the scene.
    pub load_s: f64,
    /// Building the model.
    pub build_s: f64,
    /// The time loop.
    pub run_s: f64,
    /// Writing outputs.
    pub write_s: f64,
}

/// The run manifest (`manifest.json`).
#[derive(Debug, Clone, Serialize)]
pub struct Manifest {
    /// flapsim version.
    pub flapsim_version: String,
    /// git revision of the build (`-dirty` when uncommitted changes were built).
    pub git_revision: String,
    /// Scene file.
    pub scene_path: String,
    /// FNV-1a 64 of the scene file.
    pub scene_hash: String,
    /// Scene name.
    pub scene_name: String,
    /// `tethered` or `free`.
    pub mode: String,
    /// Aerodynamic model.
    pub aero_model: String,
    /// Backend requested in the scene.
    pub backend_requested: String,
    /// Backend that evaluated induced velocities.
    pub backend_used: String,
    /// Adapter name and type, when a GPU was used.
    pub adapter: Option<String>,
    /// Engine fallback warnings, then the vortex lattice's (elements inside the wake core).
    pub warnings: Vec<String>,
    /// Vortex method: wall time per stage (geometry, engine, solve, loads, wake), s.
    pub vortex_stages: Option<crate::aero::vortex::StageTimings>,
    /// Vortex method with `far_field_theta`: the treecode's near pairs, far expansions and the
    /// pairs a direct sum would have taken, over the run.
    pub vortex_far_field: Option<crate::induced::tree::TreeStats>,
    /// Vortex method with `particle_remesh_m`: the most sticks the remeshed old wake held.
    pub vortex_wake_sticks_peak: Option<usize>,
    /// Floating-point precision of the physics.
    pub precision: String,
    /// Steps taken.
    pub steps: usize,
    /// Rows written.
    pub rows: usize,
    /// `ok` or `failed`.
    pub status: String,
    /// The error, if the run failed.
    pub error: Option<String>,
    /// Wall time per stage.
    pub wall_time: StageTimes,
    /// Files written.
    pub files: Vec<String>,
}

impl Manifest {
    /// The manifest of a run of `scene`.
    pub fn new(scene: &Scene, out: &RunOutput, times: StageTimes, files: Vec<String>) -> Self {
        Self {
            flapsim_version: env!("CARGO_PKG_VERSION").into(),
            git_revision: env!("FLAPSIM_GIT_REVISION").into(),
            scene_path: scene.path.display().to_string(),
            scene_hash: scene.hash.clone(),
            scene_name: scene.name.clone(),
            mode: format!("{:?}", scene.mode).to_lowercase(),
            aero_model: scene.aero.name().into(),
            backend_requested: scene.backend.name().into(),
            backend_used: out.engine.as_ref().map_or_else(
                || "none (strip model: no induced velocity)".to_string(),
                |e| e.description.clone(),
            ),
            adapter: out
                .engine
                .as_ref()
                .and_then(|e| e.adapter.as_ref().map(|(n, t)| format!("{n} ({t})"))),
            vortex_stages: out.engine.as_ref().map(|e| e.stages),
            vortex_far_field: out.engine.as_ref().and_then(|e| e.tree),
            vortex_wake_sticks_peak: out
                .engine
                .as_ref()
                .map(|e| e.wake_sticks_peak)
                .filter(|n| *n > 0),
            warnings: out
                .engine
                .as_ref()
                .map_or_else(Vec::new, |e| e.warnings.clone()),
            precision: "f64".into(),
            steps: out.steps,
            rows: out.rows.len(),
            status: if out.error.is_some() {
                "failed".into()
            } else {
                "ok".into()
            },
            error: out.error.as_ref().map(|e| e.to_string()),
            wall_time: times,
            files,
        }
    }

    /// Writes the manifest as pretty JSON.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let mut f = std::fs::File::create(path)?;
        f.write_all(
            serde_json::to_string_pretty(self)
                .map_err(std::io::Error::other)?
                .as_bytes(),
        )?;
        f.write_all(b"\n")
    }
}

/// The columns of `element_pressure.csv`: time, then `w{wing}_c{chordwise}_s{spanwise} [Pa]`
/// for every element, wing by wing, chordwise row by row.
pub fn element_pressure_header(lattices: &[crate::aero::vortex::Lattice]) -> Vec<String> {
    let mut header = vec!["t [s]".to_string()];
    for (wing, l) in lattices.iter().enumerate() {
        for i in 0..l.nc {
            for j in 0..l.ns {
                header.push(format!("w{wing}_c{i}_s{j} [Pa]"));
            }
        }
    }
    header
}

/// Writes the vortex method's element pressures (`element_pressure.csv`: time, then one column
/// per element `w{wing}_c{chordwise}_s{spanwise} [Pa]`, lower minus upper) and the elements
/// themselves (`elements.csv`: wing, indices, area and the four corners in the wing's frame,
/// left-wing coordinates mirrored for the right wing), so that pressure ports can be matched.
pub fn write_element_csv(
    dir: &Path,
    rows: &[Row],
    lattices: &[crate::aero::vortex::Lattice],
) -> std::io::Result<Vec<String>> {
    let mut w = csv::Writer::from_path(dir.join("elements.csv"))?;
    w.write_record([
        "wing",
        "chordwise",
        "spanwise",
        "area [m^2]",
        "x0 [m]",
        "y0 [m]",
        "x1 [m]",
        "y1 [m]",
        "x2 [m]",
        "y2 [m]",
        "x3 [m]",
        "y3 [m]",
    ])?;
    for (wing, l) in lattices.iter().enumerate() {
        for i in 0..l.nc {
            for j in 0..l.ns {
                let e = i * l.ns + j;
                let mut rec = vec![
                    wing.to_string(),
                    i.to_string(),
                    j.to_string(),
                    format!("{:.9e}", l.areas[e]),
                ];
                for c in &l.element_corners[e] {
                    rec.push(format!("{:.9e}", c.x));
                    rec.push(format!("{:.9e}", c.y));
                }
                w.write_record(rec)?;
            }
        }
    }
    w.flush()?;
    let header = element_pressure_header(lattices);
    let mut p = csv::Writer::from_writer(std::io::BufWriter::new(std::fs::File::create(
        dir.join("element_pressure.csv"),
    )?));
    p.write_record(&header)?;
    for r in rows {
        let mut rec = vec![format!("{:.9e}", r.t)];
        rec.extend(r.element_pressure.iter().map(|x| format!("{x:.6e}")));
        p.write_record(rec)?;
    }
    p.flush()?;
    Ok(vec!["elements.csv".into(), "element_pressure.csv".into()])
}
