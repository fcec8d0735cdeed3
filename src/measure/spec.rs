//! The measurement's sidecar TOML: which files hold what, and what the rig was.
//!
//! ```toml
//! [files]
//! kinematics = "kinematics.csv"   # t and any of the coordinates (beta required)
//! forces = "forces.csv"           # t and any of lift, drag (or thrust = -drag), moment, p_<port>
//! [instrument]
//! lowpass_hz = 30.0               # the rig's Butterworth low-pass (applied to the model too)
//! lowpass_order = 2               # its order (default 2)
//! lowpass_phase = "zero"          # "zero" (forward and backward, the default) or "causal"
//! balance_hz = 52.3               # balance resonance (applied to the model; absent: none)
//! balance_damping = 0.05
//! [fit]
//! kinematics = "spline"           # (the default: follows each wingbeat) or "fourier" (periodic)
//! fourier_order = 8               # of the periodic fit
//! [screen]                        # bad values (measure::screen)
//! bad_values = "refuse"           # or "drop": leave out the rows that hold one, and say so
//! outlier_z = 20.0                # robust z-score beyond which a value is called bad
//! [ports]                         # pressure ports for columns p_<name> (vortex method)
//! blue_leading = { x_from_leading_edge_m = 0.012, y_m = 0.036 }
//! [calibrate]                     # uncertain parameters the diagnosis fits, with bounds
//! aero.c_n = [1.5, 3.0]           # (names: CalibrationParameter::ALL)
//! time_offset_s = [-0.01, 0.01]
//! ```

use super::calibration::calibration_bounds;
pub use super::calibration::{CalibrationBound, CalibrationParameter};
use super::screen::{BadValue, DEFAULT_OUTLIER_Z, screen};
use super::{MeasureError, Series, read_csv_unscreened};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    files: FilesFile,
    #[serde(default)]
    instrument: InstrumentFile,
    #[serde(default)]
    fit: FitFile,
    #[serde(default)]
    rig: RigFile,
    #[serde(default)]
    screen: ScreenFile,
    /// Pressure ports: `name = { x_from_leading_edge_m = ..., y_m = ... }` for columns `p_<name>`.
    #[serde(default)]
    ports: std::collections::BTreeMap<String, PortFile>,
    /// Parameters to calibrate: `name = [min, max]`, names dotted or quoted.
    #[serde(default)]
    calibrate: toml::Table,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScreenFile {
    bad_values: Option<BadValuePolicy>,
    outlier_z: Option<f64>,
}

/// What loading does with a bad value ([`super::screen`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BadValuePolicy {
    /// The file is refused, naming the first bad value and how many there are (the default).
    #[default]
    Refuse,
    /// The rows holding one are left out, and the measurement lists them ([`Dropped`]).
    Drop,
}

/// The rows a file lost to bad values under [`BadValuePolicy::Drop`].
#[derive(Debug, Clone, PartialEq)]
pub struct Dropped {
    /// The file.
    pub file: PathBuf,
    /// Every bad value found (a row may hold several).
    pub bad: Vec<BadValue>,
    /// The number of rows left out.
    pub rows: usize,
}

impl std::fmt::Display for Dropped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: left out {} row{} with a bad value",
            self.file.display(),
            self.rows,
            if self.rows == 1 { "" } else { "s" }
        )?;
        if let Some(b) = self.bad.first() {
            write!(
                f,
                " (first: row {}, column `{}`: {})",
                b.row,
                b.column,
                b.describe()
            )?;
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PortFile {
    x_from_leading_edge_m: f64,
    y_m: f64,
}

/// A pressure port on the (left) wing.
#[derive(Debug, Clone, PartialEq)]
pub struct Port {
    /// Column `p_<name>`.
    pub name: String,
    /// Distance behind the local leading edge, m.
    pub x_from_leading_edge: f64,
    /// Span position from the root, m.
    pub y: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FilesFile {
    kinematics: String,
    forces: String,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct InstrumentFile {
    lowpass_hz: Option<f64>,
    lowpass_order: Option<i64>,
    lowpass_phase: Option<String>,
    balance_hz: Option<f64>,
    balance_damping: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RigFile {
    flow_speed_m_s: Option<f64>,
    thorax_angle_deg: Option<f64>,
    moment_reference_m: Option<[f64; 2]>,
    kinematics_hz: Option<f64>,
    forces_hz: Option<f64>,
    rigid_wings: Option<bool>,
    flat_wings: Option<bool>,
    weight_removed: Option<String>,
}

/// How the balance's reading had the animal's weight removed (`[rig] weight_removed`, or a
/// scene's `[run] tare`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WeightRemoval {
    /// Not removed (`"none"`): the reading holds the animal's weight.
    None,
    /// Tared once (`"tared"`): the reading at rest in the posture of the record's first instant
    /// subtracted, so the wings' weight still moves the reading as they move.
    Tared,
    /// Removed pose by pose (`"pose_by_pose"`): a still sweep of the wing through its poses
    /// subtracted, so no weight is left in the reading at any pose.
    PoseByPose,
}

impl WeightRemoval {
    /// The names the sidecar takes.
    pub const NAMES: [&'static str; 3] = ["none", "tared", "pose_by_pose"];

    fn parse(name: &str) -> Option<Self> {
        match name {
            "none" => Some(WeightRemoval::None),
            "tared" => Some(WeightRemoval::Tared),
            "pose_by_pose" => Some(WeightRemoval::PoseByPose),
            _ => None,
        }
    }
}

/// What the rig was, beyond its instrument: the conditions the model is run at, and where the
/// balance's moment is taken. Absent entries leave the scene's own.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RigConditions {
    /// Flow speed of the tunnel, m/s (the scene's flow direction is kept).
    pub flow_speed: Option<f64>,
    /// Thorax pitch held by the tether, rad (used when the kinematics have no `theta_t`).
    pub thorax_angle: Option<f64>,
    /// The balance's moment reference relative to the model's tether point (the thorax frame's
    /// origin), world x (forward) and z (up), m.
    pub moment_reference: Option<[f64; 2]>,
    /// The wings were rigid (`rigid_wings = true`): the diagnosis does not offer effects that
    /// deform a wing (twist, peel), which on a rigid wing could only stand in for something
    /// else.
    pub rigid_wings: bool,
    /// The wings were flat at rest (`flat_wings = true`): the diagnosis does not offer a camber.
    pub flat_wings: bool,
    /// How the weight was removed from the balance's reading (`weight_removed`); it governs
    /// `flapsim compare` and the diagnosis over the scene's `[run] tare`.
    pub weight_removed: Option<WeightRemoval>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct FitFile {
    kinematics: Option<super::process::FitMethod>,
    fourier_order: Option<i64>,
}

/// The instrument the forces went through.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instrument {
    /// Low-pass cut-off, Hz (`None`: unfiltered).
    pub lowpass_hz: Option<f64>,
    /// The low-pass's Butterworth order (default 2).
    pub lowpass_order: usize,
    /// The low-pass runs once forward, a real-time filter that lags (seed 001's rig), instead
    /// of forward and backward (zero phase, the default).
    pub lowpass_causal: bool,
    /// Balance resonance, Hz (`None`: an ideal balance).
    pub balance_hz: Option<f64>,
    /// Balance damping ratio.
    pub balance_damping: f64,
}

impl Instrument {
    /// `v` sampled at `rate_hz` through the low-pass (unchanged without one).
    pub fn lowpass(&self, v: Vec<f64>, rate_hz: f64) -> Vec<f64> {
        match self.lowpass_hz {
            Some(cutoff_hz) => super::filter::LowPass {
                cutoff_hz,
                order: self.lowpass_order,
                causal: self.lowpass_causal,
            }
            .apply(&v, rate_hz),
            None => v,
        }
    }
}

/// A loaded measurement.
#[derive(Debug, Clone)]
pub struct Measurement {
    /// The sidecar.
    pub path: PathBuf,
    /// Kinematics.
    pub kinematics: Series,
    /// Forces (and pressures).
    pub forces: Series,
    /// The instrument.
    pub instrument: Instrument,
    /// Fourier order of the kinematics' periodic fit.
    pub fourier_order: usize,
    /// How the kinematics are fitted (`[fit] kinematics`).
    pub kinematics_fit: super::process::FitMethod,
    /// Pressure ports (compared with the vortex method's element pressures).
    pub ports: Vec<Port>,
    /// The rig's conditions (`[rig]`).
    pub rig: RigConditions,
    /// The rows left out for bad values (`[screen] bad_values = "drop"`), per file that lost any.
    pub dropped: Vec<Dropped>,
    /// The parameters the diagnosis calibrates beside the effects (`[calibrate]`).
    pub calibrate: Vec<CalibrationBound>,
}

/// Reads the sidecar and the files it names (relative to the sidecar's folder).
pub fn load(path: &Path) -> Result<Measurement, MeasureError> {
    let text = std::fs::read_to_string(path).map_err(|e| MeasureError {
        file: path.to_path_buf(),
        row: None,
        column: None,
        message: format!("cannot read the file: {e}"),
    })?;
    parse(path, &text)
}

/// The sidecar's text `text` as if read from `path` (which names it in messages and anchors the
/// files it names), with those files read.
pub fn parse(path: &Path, text: &str) -> Result<Measurement, MeasureError> {
    let err = |message: String| sidecar_error(path, message);
    let spec: SpecFile = toml::from_str(text).map_err(|e| {
        let row = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        MeasureError {
            file: path.to_path_buf(),
            row,
            column: None,
            message: e.message().trim().to_string(),
        }
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let outlier_z = match spec.screen.outlier_z {
        None => DEFAULT_OUTLIER_Z,
        Some(z) if z.is_finite() && z > 0.0 => z,
        Some(z) => {
            return Err(err(format!(
                "screen.outlier_z = {z}; expected a positive number (default {DEFAULT_OUTLIER_Z})"
            )));
        }
    };
    let policy = spec.screen.bad_values.unwrap_or_default();
    let mut dropped = Vec::new();
    let mut screened = |name: &str| screened_file(dir, name, outlier_z, policy, &mut dropped);
    let kinematics = screened(&spec.files.kinematics)?;
    let forces = screened(&spec.files.forces)?;
    if kinematics.channel("beta").is_none() {
        return Err(MeasureError {
            file: kinematics.path.clone(),
            row: Some(1),
            column: None,
            message: "no `beta` column: the flapping angle is needed to find the wingbeats".into(),
        });
    }
    let (k0, k1) = (kinematics.t[0], kinematics.t[kinematics.t.len() - 1]);
    let (f0, f1) = (forces.t[0], forces.t[forces.t.len() - 1]);
    if f1 <= k0 || k1 <= f0 {
        return Err(err(format!(
            "the kinematics ({k0} to {k1} s) and the forces ({f0} to {f1} s) do not overlap in time"
        )));
    }
    let instrument = instrument(path, &spec.instrument)?;
    let fourier_order = match spec.fit.fourier_order {
        None => 8,
        Some(n) if (1..=50).contains(&n) => n as usize,
        Some(n) => {
            return Err(err(format!(
                "fit.fourier_order = {n}; expected an integer in [1, 50]"
            )));
        }
    };
    check_rates(path, &spec.rig, &kinematics, &forces)?;
    let rig = rig_conditions(path, &spec.rig)?;
    let has = (
        instrument.balance_hz.is_some(),
        forces.channel("moment").is_some(),
    );
    let calibrate = calibration_bounds(&spec.calibrate, has).map_err(err)?;
    let ports = spec
        .ports
        .into_iter()
        .map(|(name, p)| Port {
            name,
            x_from_leading_edge: p.x_from_leading_edge_m,
            y: p.y_m,
        })
        .collect();
    Ok(Measurement {
        path: path.to_path_buf(),
        kinematics,
        forces,
        instrument,
        fourier_order,
        kinematics_fit: spec.fit.kinematics.unwrap_or_default(),
        ports,
        rig,
        dropped,
        calibrate,
    })
}

/// An error about the sidecar `path` as a whole.
fn sidecar_error(path: &Path, message: String) -> MeasureError {
    MeasureError {
        file: path.to_path_buf(),
        row: None,
        column: None,
        message,
    }
}

/// `v` if absent or a positive number, else an error naming the field.
fn positive_field(path: &Path, v: Option<f64>, name: &str) -> Result<Option<f64>, MeasureError> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(sidecar_error(
            path,
            format!("{name} = {x}; expected a positive number"),
        )),
        other => Ok(other),
    }
}

/// Reads the measurement file `name` (relative to `dir`) and screens its values: the first bad
/// one is the error under `Refuse`; under `Drop` their rows are left out and recorded.
fn screened_file(
    dir: &Path,
    name: &str,
    outlier_z: f64,
    policy: BadValuePolicy,
    dropped: &mut Vec<Dropped>,
) -> Result<Series, MeasureError> {
    let series = read_csv_unscreened(&dir.join(name))?;
    let bad = screen(&series, outlier_z);
    let Some(first) = bad.first() else {
        return Ok(series);
    };
    if policy == BadValuePolicy::Refuse {
        let others = bad.len() - 1;
        return Err(MeasureError {
            file: series.path.clone(),
            row: Some(first.row),
            column: Some(first.column.clone()),
            message: format!(
                "{}{}; the sidecar's `[screen] bad_values = \"drop\"` leaves such rows out",
                first.describe(),
                match others {
                    0 => String::new(),
                    n => format!(
                        " ({n} more bad value{} in this file)",
                        if n == 1 { "" } else { "s" }
                    ),
                }
            ),
        });
    }
    let lines: std::collections::BTreeSet<usize> = bad.iter().map(|b| b.row).collect();
    let kept = series.without_rows(&lines);
    if kept.t.len() < 3 {
        return Err(MeasureError {
            file: series.path.clone(),
            row: None,
            column: None,
            message: format!(
                "{} of {} rows hold a bad value; fewer than 3 rows are left",
                lines.len(),
                series.t.len()
            ),
        });
    }
    dropped.push(Dropped {
        file: series.path.clone(),
        rows: lines.len(),
        bad,
    });
    Ok(kept)
}

/// The `[instrument]` table checked.
fn instrument(path: &Path, spec: &InstrumentFile) -> Result<Instrument, MeasureError> {
    let err = |message: String| sidecar_error(path, message);
    let positive = |v: Option<f64>, name: &str| positive_field(path, v, name);
    Ok(Instrument {
        lowpass_hz: positive(spec.lowpass_hz, "instrument.lowpass_hz")?,
        lowpass_order: match spec.lowpass_order {
            None => 2,
            Some(n) if (1..=12).contains(&n) => n as usize,
            Some(n) => {
                return Err(err(format!(
                    "instrument.lowpass_order = {n}; expected an integer in [1, 12]"
                )));
            }
        },
        lowpass_causal: match spec.lowpass_phase.as_deref() {
            None | Some("zero") => false,
            Some("causal") => true,
            Some(other) => {
                return Err(err(format!(
                    "instrument.lowpass_phase = \"{other}\"; expected \"zero\" or \"causal\""
                )));
            }
        },
        balance_hz: positive(spec.balance_hz, "instrument.balance_hz")?,
        balance_damping: positive(spec.balance_damping, "instrument.balance_damping")?
            .unwrap_or(0.05),
    })
}

/// Declared sampling rates (`[rig] kinematics_hz`, `forces_hz`) must be the files' own (their
/// mean rate, within 1 %).
fn check_rates(
    path: &Path,
    rig: &RigFile,
    kinematics: &Series,
    forces: &Series,
) -> Result<(), MeasureError> {
    let positive = |v: Option<f64>, name: &str| positive_field(path, v, name);
    for (declared, series, name) in [
        (rig.kinematics_hz, kinematics, "rig.kinematics_hz"),
        (rig.forces_hz, forces, "rig.forces_hz"),
    ] {
        let Some(hz) = positive(declared, name)? else {
            continue;
        };
        let n = series.t.len();
        let actual = (n - 1) as f64 / (series.t[n - 1] - series.t[0]);
        if (actual - hz).abs() > 0.01 * hz {
            return Err(MeasureError {
                file: series.path.clone(),
                row: None,
                column: Some("t".into()),
                message: format!(
                    "sampled at {actual:.4} Hz, but the sidecar's {name} says {hz} Hz"
                ),
            });
        }
    }
    Ok(())
}

/// The `[rig]` table's conditions checked.
fn rig_conditions(path: &Path, rig: &RigFile) -> Result<RigConditions, MeasureError> {
    let err = |message: String| sidecar_error(path, message);
    Ok(RigConditions {
        flow_speed: match rig.flow_speed_m_s {
            Some(v) if !(v.is_finite() && v >= 0.0) => {
                return Err(err(format!(
                    "rig.flow_speed_m_s = {v}; expected a speed >= 0"
                )));
            }
            other => other,
        },
        thorax_angle: match rig.thorax_angle_deg {
            Some(a) if !a.is_finite() => {
                return Err(err(format!(
                    "rig.thorax_angle_deg = {a}; expected an angle"
                )));
            }
            other => other.map(f64::to_radians),
        },
        moment_reference: match rig.moment_reference_m {
            Some(d) if !d.iter().all(|x| x.is_finite()) => {
                return Err(err(format!(
                    "rig.moment_reference_m = {d:?}; expected [x, z] in metres"
                )));
            }
            other => other,
        },
        rigid_wings: rig.rigid_wings.unwrap_or(false),
        flat_wings: rig.flat_wings.unwrap_or(false),
        weight_removed: match &rig.weight_removed {
            None => None,
            Some(name) => Some(WeightRemoval::parse(name).ok_or_else(|| {
                err(format!(
                    "rig.weight_removed = {name:?}; expected one of {}",
                    WeightRemoval::NAMES
                        .iter()
                        .map(|n| format!("\"{n}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?),
        },
    })
}
