//! Comparison of a model with a measurement: the model driven by the measured kinematics
//! (Fourier fits, tethered inverse dynamics), its balance channels passed through the
//! measurement's instrument (balance resonance, then the rig's zero-phase filter), and the
//! residual reported per channel (RMS, normalised RMS, correlation, mean) and over the stroke's
//! phase, with the worst phase windows named in a biologist's words.
//!
//! Part of issue 5 (`flapsim compare`); the diagnosis is in `crate::diagnose`.

use crate::dynamics::winged::{COORDINATES, coordinate};
use crate::measure::filter::balance;
use crate::measure::process::{
    Cycles, FitMethod, FitUncertainty, ProcessError, fit_kinematics, phase_average,
};
use crate::measure::spec::Measurement;
use crate::scene::{RunMode, Scene};
use crate::sim::{Model, Row, RunOutput, run::run};
use serde::Serialize;

pub mod calibrate;
mod floor;
pub mod load_cell;
pub mod noise;
mod prepare;
mod reading;
mod report;
pub mod synth;

pub use floor::{KINEMATICS_FLOOR_DRAWS, kinematics_floor};
pub use prepare::{FitSummary, Prepared, prepare};
pub use reading::Reading;
pub use report::{channel_unit, table, write_report};

/// Phase bins of the profiles.
pub const BINS: usize = 20;

/// Why a comparison could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    /// The kinematics hold no usable wingbeat.
    #[error("{file}: {source}")]
    Cycles {
        /// The kinematics file.
        file: String,
        /// Why.
        source: ProcessError,
    },
    /// The measurement has no balance channel the model gives.
    #[error("{0}: no lift, drag or moment column to compare")]
    NoChannel(String),
    /// A parameter of `[calibrate]` that this scene or measurement does not have.
    #[error("[calibrate] {parameter}: {why}")]
    Calibration {
        /// The parameter's name.
        parameter: &'static str,
        /// Why it cannot be calibrated here.
        why: String,
    },
}

/// One phase bin of a channel.
#[derive(Debug, Clone, Serialize)]
pub struct PhaseBin {
    /// Bin centre, fraction of the wingbeat from the flapping angle's upward mean crossing (or
    /// from [`Comparison::phase_origin`] where it names another).
    pub phase: f64,
    /// Where in the stroke this is.
    pub window: &'static str,
    /// Measured mean over the wingbeats.
    pub measured: f64,
    /// Measured cycle-to-cycle standard deviation.
    pub spread: f64,
    /// Model mean (through the instrument).
    pub model: f64,
    /// Model minus measurement.
    pub residual: f64,
}

/// The comparison of one channel.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelReport {
    /// `lift`, `drag` or `moment`.
    pub channel: String,
    /// RMS of the residual (SI).
    pub rms_error: f64,
    /// RMS error over the measured RMS.
    pub normalized_rms_error: f64,
    /// The floor the fitted kinematics set on that normalised error ([`kinematics_floor`]): an
    /// error near it is what the kinematics' measurement leaves, not a missing effect.
    pub kinematics_floor: f64,
    /// The floor the force measurement's noise sets on it ([`noise::force_noise_floor`]).
    pub force_noise_floor: f64,
    /// Both floors together ([`noise::combined`]): the error the true model would leave.
    pub floor: f64,
    /// Pearson correlation of model and measurement.
    pub correlation: f64,
    /// Mean of the residual.
    pub mean_error: f64,
    /// RMS of the measurement.
    pub measured_rms: f64,
    /// The three phase bins with the largest residual, worst first, with their window names.
    pub worst: Vec<(f64, &'static str, f64)>,
    /// The residual over the stroke.
    pub profile: Vec<PhaseBin>,
}

/// A whole comparison.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// Wingbeat period found in the kinematics, s.
    pub period: f64,
    /// Complete wingbeats compared (the first, where the model starts from rest, is left out).
    pub cycles: usize,
    /// Per channel.
    pub channels: Vec<ChannelReport>,
    /// How each measured coordinate was fitted.
    pub kinematics_fits: Vec<FitSummary>,
    /// The model run's error, if it stopped early.
    pub run_error: Option<String>,
    /// Where the phase bins start, where not the flapping angle's upward mean crossing (a load
    /// cell's comparison: the flap angle's maximum, seed 001's t/T = 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase_origin: Option<String>,
    /// What the kinematics floor is, where not the re-run within the fits' uncertainty.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor_note: Option<String>,
}

/// The report's words for the kinematics floor of a balance comparison.
const KINEMATICS_FLOOR_NOTE: &str = "how far the normalised error moves when the model's kinematics move within the uncertainty of their fits (the fits listed below; eight seeded draws); an error near it is what the kinematics' measurement leaves, not a missing effect";

/// Names a phase of the stroke from the flapping angle's phase average: near its maximum the
/// dorsal stroke reversal, where wings that meet ([`wings_meet`]) close (clap) and just after
/// which they peel apart; near its minimum the ventral stroke reversal; elsewhere down- or
/// upstroke by the angle's trend.
pub(crate) fn window_names(beta_bins: &[f64], wings_meet: bool) -> Vec<&'static str> {
    let n = beta_bins.len();
    let (imax, imin) = (0..n).fold((0, 0), |(a, b), i| {
        (
            if beta_bins[i] > beta_bins[a] { i } else { a },
            if beta_bins[i] < beta_bins[b] { i } else { b },
        )
    });
    let cyc = |i: usize, j: usize| {
        let d = (i as isize - j as isize).rem_euclid(n as isize) as usize;
        d.min(n - d)
    };
    (0..n)
        .map(|i| {
            let after_top = (i as isize - imax as isize).rem_euclid(n as isize) as usize;
            if cyc(i, imax) == 0 {
                if wings_meet {
                    "stroke reversal at the top (wings closing / clap)"
                } else {
                    "stroke reversal at the top"
                }
            } else if wings_meet && after_top <= n * 15 / 100 && after_top > 0 {
                "start of the downstroke (peel)"
            } else if cyc(i, imin) <= n / 20 {
                "stroke reversal at the bottom"
            } else if beta_bins[(i + 1) % n] < beta_bins[(i + n - 1) % n] {
                "downstroke"
            } else {
                "upstroke"
            }
        })
        .collect()
}

/// Whether the scene's wings meet at the top of the stroke, so that a clap and a peel can
/// happen there: a mirrored pair of wings whose tips, at time `t_top` on the scene's
/// kinematics, are closer to each other than one wing's span (the wings' planes less than
/// about 60 deg apart; the butterfly at 75 deg of flapping: tips 0.7 spans apart). A single wing
/// (an ornithopter's wing on a balance, a robotic wing) never meets another.
pub fn wings_meet(scene: &Scene, t_top: f64) -> bool {
    if !scene.wing.mirror {
        return false;
    }
    let model = Model::from_scene(scene);
    let (q, qd, _) = model.prescribed(t_top);
    let states = model.multibody.body_states(&q, &qd);
    let strips = model.strip_kinematics(&states);
    let left: Vec<_> = strips.iter().filter(|s| s.wing == 0).collect();
    let right: Vec<_> = strips.iter().filter(|s| s.wing == 1).collect();
    let (Some(tip_left), Some(tip_right)) = (left.last(), right.last()) else {
        return false;
    };
    let span: f64 = left.iter().map(|s| s.width).sum();
    (tip_left.point_world - tip_right.point_world).length() < span
}

/// The model's value of a balance channel at time `t` (linear between rows).
fn model_at(rows: &[Row], t: f64, channel: &str, element: Option<usize>) -> f64 {
    let get = |r: &Row| match (channel, element) {
        (_, Some(e)) => r.element_pressure.get(e).copied().unwrap_or(f64::NAN),
        ("lift", _) => r.lift,
        ("drag", _) => r.drag,
        // thrust: the force along the flight direction, against the air's motion
        ("thrust", _) => -r.drag,
        _ => r.moment,
    };
    if rows.is_empty() {
        // a run that failed before its first row has no value anywhere
        return f64::NAN;
    }
    let i = rows.partition_point(|r| r.t <= t);
    if i == 0 {
        return get(&rows[0]);
    }
    if i >= rows.len() {
        return get(&rows[rows.len() - 1]);
    }
    let (a, b) = (&rows[i - 1], &rows[i]);
    get(a) + (get(b) - get(a)) * (t - a.t) / (b.t - a.t)
}

/// Root mean square of `v` (0 for an empty slice).
pub(crate) fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

/// Runs a (prepared) scene and returns each compared channel at the compared samples, through
/// the measurement's instrument, and the run.
pub fn instrumented(p: &Prepared, scene: &Scene, m: &Measurement) -> (Vec<Vec<f64>>, RunOutput) {
    instrumented_with(p, scene, m, &Reading::of(m))
}

/// [`instrumented`] read through `reading` (a calibrated instrument or clock offset).
pub fn instrumented_with(
    p: &Prepared,
    scene: &Scene,
    m: &Measurement,
    reading: &Reading,
) -> (Vec<Vec<f64>>, RunOutput) {
    let model = Model::from_scene(scene);
    let out = run(&model, scene, &mut |_| {});
    let channels = read_through(p, scene, m, &out.rows, reading);
    (channels, out)
}

/// A run's rows (of `scene`) as each compared channel at the compared samples, through the
/// reading's instrument and clock offset.
pub fn read_through(
    p: &Prepared,
    scene: &Scene,
    m: &Measurement,
    rows: &[Row],
    reading: &Reading,
) -> Vec<Vec<f64>> {
    let f = &m.forces;
    let times = p.grid.as_deref().unwrap_or(&f.t);
    let instrument = &reading.instrument;
    let shift = reading.time_offset;
    // the channel on the instrument's times, read at the compared samples
    let at_samples = |v: Vec<f64>| -> Vec<f64> {
        match &p.grid {
            None => p.samples.iter().map(|&i| v[i]).collect(),
            Some(grid) => p
                .samples
                .iter()
                .map(|&i| {
                    let t = f.t[i];
                    let k = grid.partition_point(|&g| g <= t).clamp(1, grid.len() - 1);
                    let w = (t - grid[k - 1]) / (grid[k] - grid[k - 1]);
                    v[k - 1] + w * (v[k] - v[k - 1])
                })
                .collect(),
        }
    };
    p.channels
        .iter()
        .zip(&p.elements)
        .map(|(ch, element)| {
            let mut v: Vec<f64> = times
                .iter()
                .map(|&t| model_at(rows, t - shift, ch, *element))
                .collect();
            if let (Some([dx, dz]), "moment") = (reading.moment_reference, ch.as_str()) {
                // the moment about the rig's reference d (from the tether point o):
                // M_q = M_o + (o - q) x F, nose-up = -y: M_nu + d_z F_x - d_x F_z
                let (lift_dir, drag_dir) = crate::sim::run::lift_drag_axes(scene.air_velocity);
                for (vk, &t) in v.iter_mut().zip(times) {
                    let force = model_at(rows, t - shift, "lift", None) * lift_dir
                        + model_at(rows, t - shift, "drag", None) * drag_dir;
                    *vk += dz * force.x - dx * force.z;
                }
            }
            if element.is_some() {
                // pressure ports: no balance in their path
                return at_samples(v);
            }
            if let Some(fn_hz) = instrument.balance_hz {
                v = balance(&v, p.rate, fn_hz, instrument.balance_damping);
            }
            at_samples(instrument.lowpass(v, p.rate))
        })
        .collect()
}

/// The measured channels at the compared samples.
pub fn measured(p: &Prepared, m: &Measurement) -> Vec<Vec<f64>> {
    p.channels
        .iter()
        .map(|ch| {
            let v = &m.forces.channel(ch).expect("prepared").values;
            p.samples.iter().map(|&i| v[i]).collect()
        })
        .collect()
}

/// The model on a measurement, computed once: the prepared scene, the instrumented base run,
/// the measured channels, the residual, the floors' inputs and the stroke windows. A
/// comparison ([`Baseline::comparison`]), a diagnosis (`crate::diagnose`) and the error ladder
/// all start from it, so none of them re-runs the base model.
#[derive(Debug, Clone)]
pub struct Baseline {
    /// The scene on the measured kinematics, and which samples and channels are compared.
    pub prepared: Prepared,
    /// The base run on the prepared scene.
    pub run: RunOutput,
    /// The model's channels at the compared samples, through the instrument.
    pub model: Vec<Vec<f64>>,
    /// The measured channels at the compared samples.
    pub measured: Vec<Vec<f64>>,
    /// Model minus measurement, per channel.
    pub residual: Vec<Vec<f64>>,
    /// One over each channel's measured RMS (the weight of a normalised error).
    pub weights: Vec<f64>,
    /// The floor the fitted kinematics set on each channel's normalised error
    /// ([`kinematics_floor`]).
    pub kinematics_floor: Vec<f64>,
    /// The floor the force measurement's noise sets on it ([`noise::force_noise_floor`]).
    pub force_noise_floor: Vec<f64>,
    /// Both together ([`noise::combined`]): the error the true model would leave.
    pub floor: Vec<f64>,
    /// Times of the compared samples, s.
    pub times: Vec<f64>,
    /// The stroke window of each phase bin ([`BINS`] of them).
    pub bin_windows: Vec<&'static str>,
    /// The stroke window of each compared sample (`outside` beyond the wingbeats found).
    pub sample_windows: Vec<&'static str>,
    /// How the runs are read against the measurement (its instrument, or a calibrated one).
    pub reading: Reading,
}

/// Runs the scene on the measured kinematics through the instrument: the [`Baseline`].
pub fn baseline(scene: &Scene, m: &Measurement) -> Result<Baseline, CompareError> {
    let prepared = prepare(scene, m)?;
    let (model, run) = instrumented(&prepared, &prepared.scene, m);
    let measured = measured(&prepared, m);
    let kinematics_floor = kinematics_floor(
        &prepared,
        &prepared.scene,
        m,
        &model,
        KINEMATICS_FLOOR_DRAWS,
    );
    let residual: Vec<Vec<f64>> = model
        .iter()
        .zip(&measured)
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x - y).collect())
        .collect();
    let weights = measured
        .iter()
        .map(|d| 1.0 / rms(d).max(f64::MIN_POSITIVE))
        .collect();
    let force_noise_floor = noise::force_noise_floor(
        &residual,
        &measured,
        &m.instrument,
        1.0 / prepared.cycles.period,
        prepared.rate,
    );
    let floor = kinematics_floor
        .iter()
        .zip(&force_noise_floor)
        .map(|(&k, &n)| noise::combined(k, n))
        .collect();
    let beta = m.kinematics.channel("beta").expect("checked when loading");
    let beta_profile: Vec<f64> =
        phase_average(&prepared.cycles, &m.kinematics.t, &beta.values, BINS)
            .into_iter()
            .map(|b| b.0)
            .collect();
    // the top of the stroke: the flapping angle's largest phase bin, in the first compared wingbeat
    let top_bin = (0..BINS)
        .filter(|&b| beta_profile[b].is_finite())
        .max_by(|&a, &b| beta_profile[a].total_cmp(&beta_profile[b]))
        .unwrap_or(0);
    let t_top =
        prepared.cycles.starts[0] + (top_bin as f64 + 0.5) / BINS as f64 * prepared.cycles.period;
    let bin_windows = window_names(&beta_profile, wings_meet(&prepared.scene, t_top));
    let times: Vec<f64> = prepared.samples.iter().map(|&i| m.forces.t[i]).collect();
    let sample_windows = times
        .iter()
        .map(|&t| {
            prepared.cycles.phase(t).map_or("outside", |ph| {
                bin_windows[((ph * BINS as f64) as usize).min(BINS - 1)]
            })
        })
        .collect();
    Ok(Baseline {
        prepared,
        run,
        model,
        measured,
        residual,
        weights,
        kinematics_floor,
        force_noise_floor,
        floor,
        times,
        bin_windows,
        sample_windows,
        reading: Reading::of(m),
    })
}

impl Baseline {
    /// The baseline with the parameters `values` of `[calibrate]` set (SI, absolute; offsets
    /// added) in `scene` (the prepared scene they are set from) and in the reading: the base
    /// model run once more; the floors, weights and windows kept.
    pub fn recalibrated(
        &self,
        scene: &Scene,
        m: &Measurement,
        values: &[(crate::measure::spec::CalibrationParameter, f64)],
    ) -> Result<Baseline, CompareError> {
        let (s, reading) = calibrate::calibrated(scene, m, values)?;
        let (model, run) = instrumented_with(&self.prepared, &s, m, &reading);
        let residual = model
            .iter()
            .zip(&self.measured)
            .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x - y).collect())
            .collect();
        let mut b = self.clone();
        b.prepared.scene = s;
        b.reading = reading;
        b.model = model;
        b.run = run;
        b.residual = residual;
        Ok(b)
    }

    /// The floor drawn again at this baseline's own model (its scene and reading: a model with
    /// effects added or calibrated, where [`Self::recalibrated`] kept the first model's floor):
    /// the kinematics floor from [`KINEMATICS_FLOOR_DRAWS`] more runs, combined with the force
    /// noise's, which the measurement sets.
    pub fn floor_redrawn(&self, m: &Measurement) -> Vec<f64> {
        let kinematics = floor::kinematics_floor_read(
            &self.prepared,
            (&self.prepared.scene, m, &self.reading),
            &self.model,
            KINEMATICS_FLOOR_DRAWS,
        );
        (kinematics.iter().zip(&self.force_noise_floor))
            .map(|(&k, &n)| noise::combined(k, n))
            .collect()
    }

    /// Each channel's normalised RMS error (RMS of the residual over the measured RMS).
    pub fn normalized_errors(&self) -> Vec<(String, f64)> {
        self.prepared
            .channels
            .iter()
            .zip(&self.residual)
            .zip(&self.weights)
            .map(|((ch, r), w)| (ch.clone(), rms(r) * w))
            .collect()
    }

    /// The comparison of the model with the measurement: per channel its errors, correlation
    /// and phase profile.
    pub fn comparison(&self) -> Comparison {
        let p = &self.prepared;
        let reports = p
            .channels
            .iter()
            .enumerate()
            .map(|(k, ch)| self.channel_report(k, ch))
            .collect();
        Comparison {
            period: p.cycles.period,
            cycles: p.cycles.count(),
            channels: reports,
            kinematics_fits: p.fit_summary.clone(),
            run_error: self.run.error.as_ref().map(|e| e.to_string()),
            phase_origin: None,
            floor_note: None,
        }
    }

    /// The report of channel `k`.
    fn channel_report(&self, k: usize, channel: &str) -> ChannelReport {
        channel_report(
            channel,
            ChannelSeries {
                model: &self.model[k],
                measured: &self.measured[k],
                residual: &self.residual[k],
                times: &self.times,
            },
            &self.prepared.cycles,
            &self.bin_windows,
            (
                self.kinematics_floor[k],
                self.force_noise_floor[k],
                self.floor[k],
            ),
        )
    }
}

/// One channel's compared samples: the model through the instrument, the measurement, their
/// difference and the samples' times.
#[derive(Debug, Clone, Copy)]
pub struct ChannelSeries<'a> {
    /// The model, SI.
    pub model: &'a [f64],
    /// The measurement, SI.
    pub measured: &'a [f64],
    /// Model minus measurement.
    pub residual: &'a [f64],
    /// Times, s.
    pub times: &'a [f64],
}

/// The report of one channel from its series, the wingbeats the phase bins are taken over, the
/// bins' window names and the floors `(kinematics, force noise, combined)`.
pub fn channel_report(
    channel: &str,
    series: ChannelSeries<'_>,
    cycles: &Cycles,
    bin_windows: &[&'static str],
    (kinematics_floor, force_noise_floor, floor): (f64, f64, f64),
) -> ChannelReport {
    let (mm, dd, res) = (series.model, series.measured, series.residual);
    let n = mm.len().max(1) as f64;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n;
    let (m_mean, d_mean) = (mean(mm), mean(dd));
    let cov: f64 = mm
        .iter()
        .zip(dd)
        .map(|(a, b)| (a - m_mean) * (b - d_mean))
        .sum();
    let var = |v: &[f64], c: f64| v.iter().map(|x| (x - c).powi(2)).sum::<f64>();
    let meas_bins = phase_average(cycles, series.times, dd, BINS);
    let model_bins = phase_average(cycles, series.times, mm, BINS);
    let profile: Vec<PhaseBin> = (0..BINS)
        .map(|b| PhaseBin {
            phase: (b as f64 + 0.5) / BINS as f64,
            window: bin_windows[b],
            measured: meas_bins[b].0,
            spread: meas_bins[b].1,
            model: model_bins[b].0,
            residual: model_bins[b].0 - meas_bins[b].0,
        })
        .collect();
    let mut order: Vec<usize> = (0..BINS)
        .filter(|&b| profile[b].residual.is_finite())
        .collect();
    order.sort_by(|&a, &b| {
        profile[b]
            .residual
            .abs()
            .total_cmp(&profile[a].residual.abs())
    });
    let measured_rms = rms(dd);
    ChannelReport {
        channel: channel.to_string(),
        rms_error: rms(res),
        normalized_rms_error: rms(res) / measured_rms.max(f64::MIN_POSITIVE),
        kinematics_floor,
        force_noise_floor,
        floor,
        correlation: cov
            / (var(mm, m_mean) * var(dd, d_mean))
                .sqrt()
                .max(f64::MIN_POSITIVE),
        mean_error: mean(res),
        measured_rms,
        worst: order
            .iter()
            .take(3)
            .map(|&b| (profile[b].phase, profile[b].window, profile[b].residual))
            .collect(),
        profile,
    }
}

/// Runs the scene on the measured kinematics and compares its balance channels
/// ([`baseline`], then [`Baseline::comparison`]).
pub fn compare(scene: &Scene, m: &Measurement) -> Result<(Comparison, RunOutput), CompareError> {
    let b = baseline(scene, m)?;
    Ok((b.comparison(), b.run))
}
