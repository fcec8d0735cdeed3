//! The floor the fitted kinematics set on a comparison's errors: the model run again with its
//! kinematics drawn within their fits' uncertainty.

use super::{Prepared, Reading, instrumented_with, measured, rms};
use crate::measure::spec::Measurement;
use crate::scene::Scene;
use rayon::prelude::*;

/// Draws of the kinematics the model is driven by, for [`kinematics_floor`].
pub const KINEMATICS_FLOOR_DRAWS: usize = 8;

/// How far the model's channels move when its kinematics move within their fits' uncertainty
/// ([`FitUncertainty`](crate::measure::process::FitUncertainty): marker noise and what the Fourier series does not follow), per channel
/// as a normalised RMS like the errors: the floor below which no effect can lower the error,
/// since the model is driven by fitted, not true, kinematics. `draws` runs of the prepared
/// scene with every fitted motion's coefficients moved by one seeded draw of their error
/// (Gaussian, the fit's covariance); the floor is the RMS over the draws of each channel's
/// normalised RMS difference from `nominal` (the prepared scene's channels, as
/// [`instrumented`](super::instrumented) gives them). Draws whose run stopped early are left out; zeros when
/// nothing was fitted or no draw ran to the end.
pub fn kinematics_floor(
    p: &Prepared,
    scene: &Scene,
    m: &Measurement,
    nominal: &[Vec<f64>],
    draws: usize,
) -> Vec<f64> {
    kinematics_floor_read(p, (scene, m, &Reading::of(m)), nominal, draws)
}

/// [`kinematics_floor`] with the runs read through `reading` (a calibrated instrument, clock
/// or moment reference), as `nominal` was.
pub(super) fn kinematics_floor_read(
    p: &Prepared,
    (scene, m, reading): (&Scene, &Measurement, &Reading),
    nominal: &[Vec<f64>],
    draws: usize,
) -> Vec<f64> {
    let meas = measured(p, m);
    let mut rng = crate::rng::SplitMix64(0x6b69_6e65_6d61_7469);
    let mut normal = move || rng.standard_normal();
    let perturbed: Vec<Scene> = (0..draws)
        .filter_map(|_| {
            let mut s = scene.clone();
            for (i, fit) in &p.fits {
                let z: Vec<f64> = (0..fit.normals()).map(|_| normal()).collect();
                match &mut s.motions[*i] {
                    crate::kinematics::Motion::Fourier { mean, cos, sin, .. } => {
                        let delta = fit.draw(&z)?;
                        *mean += delta[0];
                        for k in 0..cos.len() {
                            cos[k] += delta[2 * k + 1];
                            sin[k] += delta[2 * k + 2];
                        }
                    }
                    crate::kinematics::Motion::BSpline(curve) => {
                        let delta = fit.draw(&z)?;
                        for (c, d) in curve.coefficients.iter_mut().zip(delta) {
                            *c += d;
                        }
                    }
                    _ => {}
                }
            }
            Some(s)
        })
        .collect();
    // a draw whose run stopped early (the model diverging there) is left out
    let runs: Vec<Vec<Vec<f64>>> = perturbed
        .par_iter()
        .filter_map(|s| {
            let (channels, out) = instrumented_with(p, s, m, reading);
            out.error.is_none().then_some(channels)
        })
        .collect();
    (0..p.channels.len())
        .map(|c| {
            let scale = rms(&meas[c]).max(f64::MIN_POSITIVE);
            let sum: f64 = runs
                .iter()
                .map(|r| {
                    let d: Vec<f64> = r[c].iter().zip(&nominal[c]).map(|(a, b)| a - b).collect();
                    (rms(&d) / scale).powi(2)
                })
                .sum();
            (sum / runs.len().max(1) as f64).sqrt()
        })
        .collect()
}
