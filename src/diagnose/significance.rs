//! The significance stage: the measurement's own noise floor (overall and per stroke window),
//! the test a candidate must pass, and the harmonics of the residual that a negative result
//! reports.

use super::signature::{Fitted, SignatureFit};
use crate::compare::{BINS, rms};
use crate::measure::process::phase_average;
use crate::measure::spec::Measurement;

/// A floor by repeats below this share of the force noise above the model's band means the
/// samples a period apart are copies, not repeats.
const COPIES_BELOW: f64 = 1e-3;

/// The measurement's cycle-to-cycle variation as a floor on normalised errors.
pub(super) struct NoiseFloor {
    /// Per channel: the difference of each compared sample and the one a period earlier
    /// (`None` in the first wingbeat), over the channel's measured RMS.
    period_diffs: Vec<Vec<Option<f64>>>,
    /// Wingbeats compared.
    cycles: f64,
    /// Each channel's floor where no sample has one a period earlier (one wingbeat): the force
    /// noise the residual shows above the model's band ([`crate::compare::noise`]), or failing
    /// that the floor of the fitted kinematics and the noise together. Never zero while either
    /// is known.
    fallback: Vec<f64>,
}

impl NoiseFloor {
    /// The floor's data: from the difference of each sample and the one a period earlier the
    /// signal cancels, noise and variation remain (`var(d) = 2 var(noise)`).
    pub(super) fn new(fit: &SignatureFit, m: &Measurement) -> Self {
        let b = fit.baseline;
        let p = &b.prepared;
        let ft = &m.forces.t;
        let period_diffs = p
            .channels
            .iter()
            .zip(&b.measured)
            .map(|(ch, d)| {
                let all = &m.forces.channel(ch).expect("prepared").values;
                let earlier = |t: f64| {
                    let i = ft.partition_point(|&x| x <= t).clamp(1, ft.len() - 1);
                    all[i - 1] + (all[i] - all[i - 1]) * (t - ft[i - 1]) / (ft[i] - ft[i - 1])
                };
                let scale = rms(d).max(f64::MIN_POSITIVE);
                b.times
                    .iter()
                    .zip(d)
                    .map(|(t, y)| {
                        (*t - p.cycles.period >= ft[0])
                            .then(|| (y - earlier(t - p.cycles.period)) / scale)
                    })
                    .collect()
            })
            .collect();
        let fallback = b
            .force_noise_floor
            .iter()
            .zip(&b.floor)
            .map(|(noise, both)| if *noise > 0.0 { *noise } else { *both })
            .collect();
        NoiseFloor {
            period_diffs,
            cycles: p.cycles.count().max(1) as f64,
            fallback,
        }
    }

    /// Whether the floor comes from samples a period apart (`false`: no sample has one a period
    /// earlier, or those it has are copies, and the fallback of the residual above the model's
    /// band stands in).
    pub(super) fn measured_by_repeats(&self) -> bool {
        self.period_diffs
            .iter()
            .zip(&self.fallback)
            .any(|(diffs, fallback)| self.by_repeats(diffs, *fallback, &|_| true).is_some())
    }

    /// One channel's floor from its period differences over the samples `keep` picks,
    /// `sqrt(mean(d^2) / 2)` shrunk by the square root of the number of wingbeats averaged;
    /// `None` when no sample has one a period earlier, or when the floor is below
    /// [`COPIES_BELOW`] of the fallback: the samples a period apart are copies (data/yeo2011 is
    /// one phase-averaged wingbeat repeated; its period differences are interpolation's, about
    /// 1e-5 of its force noise) and measure no noise.
    fn by_repeats(
        &self,
        diffs: &[Option<f64>],
        fallback: f64,
        keep: &dyn Fn(usize) -> bool,
    ) -> Option<f64> {
        let (sum, n) = diffs
            .iter()
            .enumerate()
            .filter(|(k, _)| keep(*k))
            .filter_map(|(_, d)| *d)
            .fold((0.0, 0usize), |(s, n), d| (s + d * d, n + 1));
        let floor = (sum / n.max(1) as f64 / 2.0).sqrt() / self.cycles.sqrt();
        (n > 0 && floor > 0.0 && floor >= COPIES_BELOW * fallback).then_some(floor)
    }

    /// The floor over the samples `keep` picks, per channel: by repeats where they measure it,
    /// else the fallback.
    fn of(&self, keep: &dyn Fn(usize) -> bool) -> Vec<f64> {
        self.period_diffs
            .iter()
            .zip(&self.fallback)
            .map(|(diffs, fallback)| self.by_repeats(diffs, *fallback, keep).unwrap_or(*fallback))
            .collect()
    }

    /// Each channel's floor over all compared samples.
    pub(super) fn by_channel(&self) -> Vec<f64> {
        self.of(&|_| true)
    }

    /// Each stroke window's floor from its own samples (the noise of a rig need not be the
    /// same over the stroke: a resonance rings after the reversals), the largest over the
    /// channels.
    pub(super) fn by_window(&self, fit: &SignatureFit) -> Vec<f64> {
        let windows = &fit.baseline.sample_windows;
        fit.windows
            .iter()
            .map(|w| {
                self.of(&|k| windows[k] == *w)
                    .into_iter()
                    .fold(0.0, f64::max)
            })
            .collect()
    }
}

/// The significance test: a candidate is significant when it explains more than a quarter of
/// the weighted residual power and lowers the normalised RMS by more than twice the noise
/// floor (`floor`, the largest channel's).
pub(super) fn significant(fit: &SignatureFit, best: &Fitted, floor: f64) -> bool {
    let b = fit.baseline;
    let drop = fit.residual_power.sqrt() * (1.0 - (1.0 - best.explained).max(0.0).sqrt())
        / (b.prepared.channels.len() as f64 * b.prepared.samples.len() as f64).sqrt();
    best.explained > 0.25 && drop > 2.0 * floor
}

/// The stroke windows where the candidate passes the same test on that window's samples alone
/// (against the window's own floor, `window_floor`, parallel to `fit.windows`).
pub(super) fn significant_windows(best: &Fitted, window_floor: &[f64]) -> Vec<String> {
    best.by_window
        .iter()
        .zip(&best.window_drop)
        .zip(window_floor)
        .filter(|(((_, share), drop), f)| *share > 0.25 && **drop > 2.0 * **f)
        .map(|(((w, _), _), _)| w.clone())
        .collect()
}

/// The channel with the largest normalised error.
pub(super) fn worst_channel(fit: &SignatureFit) -> usize {
    let b = fit.baseline;
    (0..b.residual.len())
        .max_by(|&i, &j| {
            (rms(&b.residual[i]) * b.weights[i]).total_cmp(&(rms(&b.residual[j]) * b.weights[j]))
        })
        .unwrap_or(0)
}

/// Harmonics 0 (the mean) to 5 of channel `worst`'s phase-averaged residual, as magnitudes over
/// its measured RMS ([`harmonics_of`]).
pub(super) fn residual_harmonics(fit: &SignatureFit, worst: usize) -> Vec<f64> {
    let b = fit.baseline;
    harmonics_of(b, &b.residual[worst], b.weights[worst])
}

/// Harmonics 0 (the mean) to 5 of `values` (at the baseline's compared samples) phase-averaged,
/// times `weight`: `2 |sum_i v_i exp(-2 pi i k (i + 1/2) / n)| / n` (the discrete Fourier
/// coefficients of the bins; harmonic 0 without the factor 2).
pub(super) fn harmonics_of(b: &crate::compare::Baseline, values: &[f64], weight: f64) -> Vec<f64> {
    let bins = phase_average(&b.prepared.cycles, &b.times, values, BINS);
    let values: Vec<f64> = bins
        .iter()
        .map(|b| if b.0.is_finite() { b.0 } else { 0.0 })
        .collect();
    let nb = values.len() as f64;
    (0..=5)
        .map(|k| {
            let (c, sn) = values
                .iter()
                .enumerate()
                .fold((0.0, 0.0), |(c, sn), (i, v)| {
                    let ph = 2.0 * std::f64::consts::PI * k as f64 * (i as f64 + 0.5) / nb;
                    (c + v * ph.cos(), sn + v * ph.sin())
                });
            (if k == 0 { 1.0 } else { 2.0 }) * (c * c + sn * sn).sqrt() / nb * weight
        })
        .collect()
}
