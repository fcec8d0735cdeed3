//! The force-noise floor: how much of a channel's normalised error its measurement noise alone
//! leaves, estimated from the residual itself.
//!
//! The model, through the instrument, holds nothing above the band the animal and the balance
//! excite: the wingbeat's harmonics and the balance's resonance. Above a cut-off `f_c` past both,
//! the residual (model minus measurement) is the measurement's noise. Its power there, over the
//! fraction of a white noise's power a zero-phase low-pass at `f_c` leaves above it (measured on
//! a seeded white sequence of the same length through the same filter, so the filter's own shape
//! and its ends are accounted for), estimates the white noise's variance `sigma^2`; the floor is
//! `sigma` over the measured RMS, as the normalised errors are. The noise and what the fitted
//! kinematics leave are independent, so the two floors add in power:
//! `floor = sqrt(kinematics^2 + noise^2)` ([`combined`]).
//!
//! The cut-off is 2.5 times the balance's resonance or 15 wingbeat harmonics, whichever is higher
//! (the resonance's peak is down to a few per cent of its height at 2.5 times its frequency for
//! the damping ratios of balances, 0.02 to 0.2); where that reaches 0.4 of the sampling rate no
//! band is left and the floor is not estimated (zero). Noise the rig filtered before recording
//! is not white: what of it lies in the signal's band cannot be told from the signal, and the
//! estimate gives only what lies above `f_c`.

use super::rms;
use crate::measure::filter::filtfilt_lowpass;
use crate::measure::spec::Instrument;

/// The cut-off above which the residual is taken as noise, Hz (`None`: no band left).
pub fn noise_band_cutoff(instrument: &Instrument, wingbeat_hz: f64, rate_hz: f64) -> Option<f64> {
    let f_c = (15.0 * wingbeat_hz).max(instrument.balance_hz.map_or(0.0, |f| 2.5 * f));
    (f_c < 0.4 * rate_hz).then_some(f_c)
}

/// The part of `v` above `f_c` (what a second-order zero-phase low-pass at `f_c` removes).
fn above(v: &[f64], rate_hz: f64, f_c: f64) -> Vec<f64> {
    let low = filtfilt_lowpass(v, rate_hz, f_c, 1);
    v.iter().zip(&low).map(|(a, b)| a - b).collect()
}

/// The white-noise standard deviation in `residual` (uniformly sampled at `rate_hz`), from its
/// part above `f_c`.
pub fn noise_sd(residual: &[f64], rate_hz: f64, f_c: f64) -> f64 {
    if residual.len() < 16 {
        return 0.0;
    }
    let mut rng = crate::rng::SplitMix64(0x6e6f_6973_6566_6c72);
    let white: Vec<f64> = (0..residual.len()).map(|_| rng.standard_normal()).collect();
    let passed = rms(&above(&white, rate_hz, f_c)).powi(2) / rms(&white).powi(2);
    (rms(&above(residual, rate_hz, f_c)).powi(2) / passed.max(f64::MIN_POSITIVE)).sqrt()
}

/// Each channel's force-noise floor (pressure ports' alike): the noise's standard deviation in
/// its residual over its measured RMS; zeros where no band is left above the model's
/// ([`noise_band_cutoff`]).
pub fn force_noise_floor(
    residual: &[Vec<f64>],
    measured: &[Vec<f64>],
    instrument: &Instrument,
    wingbeat_hz: f64,
    rate_hz: f64,
) -> Vec<f64> {
    let Some(f_c) = noise_band_cutoff(instrument, wingbeat_hz, rate_hz) else {
        return vec![0.0; residual.len()];
    };
    residual
        .iter()
        .zip(measured)
        .map(|(r, m)| noise_sd(r, rate_hz, f_c) / rms(m).max(f64::MIN_POSITIVE))
        .collect()
}

/// Two independent floors added in power.
pub fn combined(kinematics: f64, noise: f64) -> f64 {
    kinematics.hypot(noise)
}
