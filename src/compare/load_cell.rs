//! A measured deforming wing's model against its load cell (seed 001, section 3.5 and Fig. 18):
//! both wings' aerodynamic force ([`crate::deform::aero`]) plus their inertial force
//! ([`crate::deform::inertia`]) at every sample of the load cell, through the rig's low-pass
//! (`[rig]` of the wing description: seed 001's Butterworth at 30 Hz runs in real time, so the
//! model is filtered forward only and lags as the data do), compared channel by channel as a
//! balance is ([`super::channel_report`]: errors, correlation, the profile over the stroke in
//! named windows, the floors).
//!
//! The load cell's clock is the markers' (the seed records both on one trigger). The model is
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
use super::{BINS, ChannelReport, ChannelSeries, Comparison, channel_report, rms, window_names};
use crate::deform::DeformingWing;
use crate::deform::aero::{StripError, aero_at};
use crate::deform::inertia::{inertia_at, mirrored_pair};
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

/// A channel pair per instant, in the order of [`CHANNELS`] (lift, thrust), N.
type Pair = [f64; 2];

/// Both wings' model force (aerodynamic plus inertial, lift and thrust: the rig's `z`, `x`) at
/// the times `t`, and the standard deviation of its inertial part from the markers' scatter.
fn model_at(wing: &DeformingWing, t: &[f64]) -> Result<(Vec<Pair>, Vec<Pair>), StripError> {
    let period = wing.stroke.period_s;
    let phase: Vec<f64> = t
        .iter()
        .map(|&ti| ((ti - wing.stroke.origin_s) / period).rem_euclid(1.0))
        .collect();
    let aero = aero_at(wing, phase.clone())?;
    let inertia = inertia_at(wing, phase);
    let total: Vec<Pair> = mirrored_pair(&aero.total)
        .iter()
        .zip(inertia.both_wings())
        .map(|(a, i)| [a.z + i.z, a.x + i.x])
        .collect();
    let noise = inertia
        .total_noise_sd
        .iter()
        .map(|sd| [2.0 * sd.z, 2.0 * sd.x])
        .collect();
    Ok((total, noise))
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
    let content = |why: String| LoadCellError::Content {
        file: path.display().to_string(),
        why,
    };
    let cell = read_csv(path)?;
    let channels: Vec<&str> = CHANNELS
        .into_iter()
        .filter(|c| cell.channel(c).is_some())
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
    let pad = (PADDING_CYCLES * period * rate).ceil() as usize;
    let n = cell.t.len();
    let step = 1.0 / rate;
    let times: Vec<f64> = (0..pad)
        .map(|j| t0 - (pad - j) as f64 * step)
        .chain(cell.t.iter().copied())
        .chain((1..=pad).map(|j| t1 + j as f64 * step))
        .collect();
    let (model, noise_sd) = model_at(wing, &times)?;
    let instrument = Instrument {
        lowpass_hz: wing.build.rig.lowpass.map(|l| l.cutoff_hz),
        lowpass_order: wing.build.rig.lowpass.map_or(2, |l| l.order),
        lowpass_causal: wing.build.rig.lowpass.is_some_and(|l| l.causal),
        balance_hz: None,
        balance_damping: 0.0,
    };
    let flap_bins: Vec<f64> = (0..BINS)
        .map(|b| {
            let t = wing.stroke.time_at((b as f64 + 0.5) / BINS as f64);
            wing.stroke.flap.sample(t).value
        })
        .collect();
    let windows = window_names(&flap_bins, false);
    let mut reports: Vec<ChannelReport> = Vec::new();
    let mut means = Vec::new();
    let mut series = Vec::new();
    for name in &channels {
        let k = CHANNELS
            .iter()
            .position(|c| c == name)
            .expect("a known channel");
        let filtered = instrument.lowpass(model.iter().map(|m| m[k]).collect(), rate);
        let m_rec: Vec<f64> = filtered[pad..pad + n].to_vec();
        // read_csv refuses a value that is not a finite number, naming its row and column
        let measured = cell.channel(name).expect("filtered above").values.clone();
        let residual: Vec<f64> = m_rec.iter().zip(&measured).map(|(a, b)| a - b).collect();
        let sd: Vec<f64> = noise_sd[pad..pad + n].iter().map(|s| s[k]).collect();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        means.push((name.to_string(), mean(&m_rec), mean(&measured)));
        series.push((m_rec, measured, residual, rms(&sd)));
    }
    let residuals: Vec<Vec<f64>> = series.iter().map(|s| s.2.clone()).collect();
    let measured: Vec<Vec<f64>> = series.iter().map(|s| s.1.clone()).collect();
    let force_floor =
        noise::force_noise_floor(&residuals, &measured, &instrument, 1.0 / period, rate);
    for ((name, (m_rec, measured, residual, sd_rms)), force) in
        channels.iter().zip(&series).zip(force_floor)
    {
        let kinematics = sd_rms / rms(measured).max(f64::MIN_POSITIVE);
        reports.push(channel_report(
            name,
            ChannelSeries {
                model: m_rec,
                measured,
                residual,
                times: &cell.t,
            },
            &cycles,
            &windows,
            (kinematics, force, noise::combined(kinematics, force)),
        ));
    }
    Ok(LoadCellComparison {
        comparison: Comparison {
            period,
            cycles: cycles.count(),
            channels: reports,
            kinematics_fits: Vec::new(),
            run_error: None,
            phase_origin: Some("the flap angle's maximum, seed 001's t/T = 0".into()),
            floor_note: Some("the markers' scatter through the inertial force (its standard deviation from the Fourier fits' covariance, both wings), RMS over the record over the measured RMS; the aerodynamic force's share of the scatter is not included, so this floor is a lower bound".into()),
        },
        means,
        rate_hz: rate,
    })
}
