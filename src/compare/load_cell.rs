//! A measured deforming wing's model against its load cell (seed 001, section 3.5 and Fig. 18):
//! both wings' aerodynamic force ([`crate::deform::aero`]) plus their inertial force
//! ([`crate::deform::inertia`]) at every sample of the load cell, through the rig's low-pass
//! (`[rig]` of the wing description: seed 001's Butterworth at 30 Hz runs in real time, so the
//! model is filtered forward only and lags as the data do), compared channel by channel as a
//! balance is ([`super::channel_report`]: errors, correlation, the profile over the stroke in
//! named windows, the floors).
//!
//! The load cell's `t` is read on the markers' clock (an offset between the two is a candidate of
//! the diagnosis, [`crate::diagnose::load_cell`]). The model is
//! periodic, so it is evaluated five cycles beyond both ends of the record as well: the filter's
//! start-up dies away there (a second-order Butterworth at 30 Hz settles within a few
//! hundredths of a second), never inside the record. Phase bins run from the flap angle's
//! maximum (the seed's t/T = 0), over the complete cycles between the record's first and last
//! maxima.
//!
//! The floors: the markers' scatter reaches the model through the inertial force, whose standard
//! deviation [`crate::deform::inertia`] gives per instant (both wings: twice one wing's, the
//! right wing being the left one's mirror image); its RMS over the record, over the measured
//! RMS, is the kinematics floor (the aerodynamic force's share of the scatter is not propagated,
//! so the floor is a lower bound). The force-noise floor is the residual's power above the model's
//! band ([`super::noise`]).

use super::noise;
use super::{BINS, ChannelSeries, Comparison, channel_report, rms, window_names};
use crate::deform::DeformingWing;
use crate::deform::aero::{StripError, aero_with};
use crate::deform::inertia::{inertia_at, mirrored_pair};
use crate::deform::wing::AeroSettings;
use crate::measure::process::Cycles;
use crate::measure::spec::Instrument;
use crate::measure::{MeasureError, read_csv};
use serde::Serialize;
use std::path::Path;

/// Cycles of the periodic model evaluated beyond each end of the record, for the filter.
const PADDING_CYCLES: f64 = 5.0;

/// The channels a load cell may give, in the order they are compared.
const CHANNELS: [&str; 2] = ["lift", "thrust"];

/// Why a load cell cannot be compared with the wing's model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoadCellError {
    /// The file cannot be read, or a cell is not a number.
    #[error(transparent)]
    File(#[from] MeasureError),
    /// Something of the file's content.
    #[error("{file}: {why}")]
    Content {
        /// The load-cell file.
        file: String,
        /// What is wrong and what was expected.
        why: String,
    },
    /// The film cannot be cut into strips for the aerodynamic model.
    #[error(transparent)]
    Strips(#[from] StripError),
}

/// The comparison, and each channel's means (the seed's mean thrust).
#[derive(Debug, Clone, Serialize)]
pub struct LoadCellComparison {
    /// Per channel, as for a balance.
    pub comparison: Comparison,
    /// Per channel: its name, the model's mean and the measured mean over the record, N.
    pub means: Vec<(String, f64, f64)>,
    /// The load cell's sampling rate, Hz.
    pub rate_hz: f64,
}

/// What a load cell's comparison and diagnosis start from: the model and the measurement at the
/// record's samples, through the rig's filter, and what each of the model's parts adds there
/// (the diagnosis's signatures, so it never evaluates the model again).
#[derive(Debug, Clone)]
pub struct LoadCellBaseline {
    /// The compared channels (`lift`, `thrust`).
    pub channels: Vec<String>,
    /// The record's times, s (the markers' clock).
    pub times: Vec<f64>,
    /// The model per channel through the filter, N.
    pub model: Vec<Vec<f64>>,
    /// The load cell per channel, N.
    pub measured: Vec<Vec<f64>>,
    /// Model minus measurement.
    pub residual: Vec<Vec<f64>>,
    /// Per part of the model (`translational`, `rotational`, `added_mass`, `inertia`), the
    /// part's own force per channel through the filter (every aerodynamic part, whether the
    /// description's `[aero]` includes it or not; [`Self::included`] says which the model has),
    /// and `time_offset`: minus the filtered model's time derivative, N/s (what a load cell that
    /// stamps its samples `d` seconds late against the markers' clock adds to the model, per
    /// second of `d`: it reads `F(t - d)` at stamp `t`).
    pub signatures: Vec<(String, Vec<Vec<f64>>)>,
    /// Whether each signature's part is in the model (`time_offset`: false).
    pub included: Vec<bool>,
    /// The markers' scatter through the inertial force, per channel, over the measured RMS.
    pub kinematics_floor: Vec<f64>,
    /// The load cell's noise above the model's band, per channel, over the measured RMS.
    pub force_noise_floor: Vec<f64>,
    /// The complete cycles from one flap maximum to the next.
    pub cycles: Cycles,
    /// The stroke window of each phase bin.
    pub windows: Vec<&'static str>,
    /// The sampling rate, Hz.
    pub rate_hz: f64,
}

/// Both wings' force per part ([`mirrored_pair`]) at the times `t`: the aerodynamic parts with
/// every one computed, the inertia, and the inertia's standard deviation from the markers'
/// scatter.
struct PartForces {
    aero_parts: Vec<&'static str>,
    aero: Vec<Vec<glam::DVec3>>,
    inertia: Vec<glam::DVec3>,
    inertia_sd: Vec<glam::DVec3>,
}

fn part_forces(wing: &DeformingWing, t: &[f64]) -> Result<PartForces, StripError> {
    let period = wing.stroke.period_s;
    let phase: Vec<f64> = t
        .iter()
        .map(|&ti| ((ti - wing.stroke.origin_s) / period).rem_euclid(1.0))
        .collect();
    let every = AeroSettings {
        rotational: true,
        added_mass: true,
        ..wing.build.aero
    };
    let aero = aero_with(wing, &every, phase.clone())?;
    let inertia = inertia_at(wing, phase);
    Ok(PartForces {
        aero_parts: aero.parts.clone(),
        aero: aero.force.iter().map(|f| mirrored_pair(f)).collect(),
        inertia: inertia.both_wings(),
        inertia_sd: inertia.total_noise_sd.iter().map(|sd| 2.0 * *sd).collect(),
    })
}

/// The force's component a channel reads: lift is `z`, thrust `x`.
fn component(channel: &str, f: glam::DVec3) -> f64 {
    if channel == "lift" { f.z } else { f.x }
}

/// The load cell's uniform sampling rate, Hz, or why it has none.
fn uniform_rate(t: &[f64]) -> Result<f64, String> {
    if t.len() < 16 {
        return Err(format!("{} samples; expected at least 16", t.len()));
    }
    let step = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    if let Some(k) = (1..t.len()).find(|&k| ((t[k] - t[k - 1]) - step).abs() > 0.01 * step) {
        return Err(format!(
            "data row {k}: the time step {:.6} s differs from the mean step {step:.6} s by more than 1 %; the load cell must be sampled uniformly (the filter runs on its samples)",
            t[k] - t[k - 1]
        ));
    }
    Ok(1.0 / step)
}

/// Compares the wing's model with the load cell in `path` (a CSV with `t` and `lift` and/or
/// `thrust`, units in the header as every measurement file; docs/MEASUREMENTS.md).
pub fn against_load_cell(
    wing: &DeformingWing,
    path: &Path,
) -> Result<LoadCellComparison, LoadCellError> {
    Ok(load_cell_baseline(wing, path)?.comparison())
}

/// The rig's low-pass as an instrument (no balance resonance: a load cell).
fn rig_instrument(wing: &DeformingWing) -> Instrument {
    let lowpass = wing.build.rig.lowpass;
    Instrument {
        lowpass_hz: lowpass.map(|l| l.cutoff_hz),
        lowpass_order: lowpass.map_or(2, |l| l.order),
        lowpass_causal: lowpass.is_some_and(|l| l.causal),
        balance_hz: None,
        balance_damping: 0.0,
    }
}

/// The load cell's record: its channels, its uniform rate and the complete cycles in it.
fn read_record(
    wing: &DeformingWing,
    path: &Path,
) -> Result<(crate::measure::Series, Vec<String>, f64, Cycles), LoadCellError> {
    let content = |why: String| LoadCellError::Content {
        file: path.display().to_string(),
        why,
    };
    let cell = read_csv(path)?;
    let channels: Vec<String> = CHANNELS
        .into_iter()
        .filter(|c| cell.channel(c).is_some())
        .map(String::from)
        .collect();
    if channels.is_empty() {
        return Err(content(
            "no `lift` or `thrust` column; expected the load cell's forces".into(),
        ));
    }
    let rate = uniform_rate(&cell.t).map_err(content)?;
    let period = wing.stroke.period_s;
    let origin = wing.stroke.origin_s;
    let (t0, t1) = (cell.t[0], cell.t[cell.t.len() - 1]);
    let first = ((t0 - origin) / period).ceil() as i64;
    let last = ((t1 - origin) / period).floor() as i64;
    if last - first < 1 {
        return Err(content(format!(
            "the record ({:.4} s) holds no complete cycle from one flap maximum to the next (the period is {period:.4} s)",
            t1 - t0
        )));
    }
    let cycles = Cycles {
        starts: (first..=last).map(|k| origin + k as f64 * period).collect(),
        period,
    };
    Ok((cell, channels, rate, cycles))
}

/// The [`LoadCellBaseline`] of the wing's model against the load cell in `path`.
pub fn load_cell_baseline(
    wing: &DeformingWing,
    path: &Path,
) -> Result<LoadCellBaseline, LoadCellError> {
    let (cell, channels, rate, cycles) = read_record(wing, path)?;
    let pad = (PADDING_CYCLES * cycles.period * rate).ceil() as usize;
    let n = cell.t.len();
    let (t0, t1) = (cell.t[0], cell.t[n - 1]);
    let step = 1.0 / rate;
    let times: Vec<f64> = (0..pad)
        .map(|j| t0 - (pad - j) as f64 * step)
        .chain(cell.t.iter().copied())
        .chain((1..=pad).map(|j| t1 + j as f64 * step))
        .collect();
    let forces = part_forces(wing, &times)?;
    let instrument = rig_instrument(wing);
    // the model's sum: every part it includes, and the inertia
    let included: Vec<bool> = forces
        .aero_parts
        .iter()
        .map(|p| wing.build.aero.includes(p))
        .chain([true])
        .collect();
    let mut signatures: Vec<(String, Vec<Vec<f64>>)> = forces
        .aero_parts
        .iter()
        .map(|p| p.to_string())
        .chain(["inertia".to_string(), "time_offset".to_string()])
        .map(|name| (name, Vec::new()))
        .collect();
    let (mut model, mut measured, mut kinematics_floor) = (Vec::new(), Vec::new(), Vec::new());
    let crop = |v: &[f64]| v[pad..pad + n].to_vec();
    for name in &channels {
        let series = |f: &[glam::DVec3]| f.iter().map(|v| component(name, *v)).collect();
        // each part through the filter (the filter is linear, so the model is their sum)
        let parts: Vec<Vec<f64>> = forces
            .aero
            .iter()
            .chain([&forces.inertia])
            .map(|f| instrument.lowpass(series(f), rate))
            .collect();
        let total: Vec<f64> = (0..times.len())
            .map(|j| {
                parts
                    .iter()
                    .zip(&included)
                    .filter(|(_, on)| **on)
                    .map(|(p, _)| p[j])
                    .sum()
            })
            .collect();
        let slope: Vec<f64> = (0..times.len())
            .map(|j| {
                let (a, b) = (j.saturating_sub(1), (j + 1).min(times.len() - 1));
                -(total[b] - total[a]) / (times[b] - times[a])
            })
            .collect();
        for (k, p) in parts.iter().chain([&slope]).enumerate() {
            signatures[k].1.push(crop(p));
        }
        // read_csv refuses a value that is not a finite number, naming its row and column
        let data = cell.channel(name).expect("filtered above").values.clone();
        let sd: Vec<f64> = series(&forces.inertia_sd);
        kinematics_floor.push(rms(&crop(&sd)) / rms(&data).max(f64::MIN_POSITIVE));
        model.push(crop(&total));
        measured.push(data);
    }
    let residual: Vec<Vec<f64>> = model
        .iter()
        .zip(&measured)
        .map(|(m, d)| m.iter().zip(d).map(|(a, b)| a - b).collect())
        .collect();
    let force_noise_floor =
        noise::force_noise_floor(&residual, &measured, &instrument, 1.0 / cycles.period, rate);
    let flap_bins: Vec<f64> = (0..BINS)
        .map(|b| {
            let t = wing.stroke.time_at((b as f64 + 0.5) / BINS as f64);
            wing.stroke.flap.sample(t).value
        })
        .collect();
    Ok(LoadCellBaseline {
        channels,
        times: cell.t,
        model,
        measured,
        residual,
        signatures,
        included: included.into_iter().chain([false]).collect(),
        kinematics_floor,
        force_noise_floor,
        cycles,
        windows: window_names(&flap_bins, false),
        rate_hz: rate,
    })
}

impl LoadCellBaseline {
    /// The comparison: per channel as for a balance, and the means.
    pub fn comparison(&self) -> LoadCellComparison {
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let reports = self
            .channels
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let (kin, force) = (self.kinematics_floor[k], self.force_noise_floor[k]);
                channel_report(
                    name,
                    ChannelSeries {
                        model: &self.model[k],
                        measured: &self.measured[k],
                        residual: &self.residual[k],
                        times: &self.times,
                    },
                    &self.cycles,
                    &self.windows,
                    (kin, force, noise::combined(kin, force)),
                )
            })
            .collect();
        LoadCellComparison {
            comparison: Comparison {
                period: self.cycles.period,
                cycles: self.cycles.count(),
                channels: reports,
                kinematics_fits: Vec::new(),
                run_error: None,
                phase_origin: Some("the flap angle's maximum, seed 001's t/T = 0".into()),
                floor_note: Some("the markers' scatter through the inertial force (its standard deviation from the Fourier fits' covariance, both wings), RMS over the record over the measured RMS; the aerodynamic force's share of the scatter is not included, so this floor is a lower bound".into()),
            },
            means: self
                .channels
                .iter()
                .enumerate()
                .map(|(k, c)| (c.clone(), mean(&self.model[k]), mean(&self.measured[k])))
                .collect(),
            rate_hz: self.rate_hz,
        }
    }
}
