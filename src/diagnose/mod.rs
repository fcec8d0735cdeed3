//! Diagnosis: which effect the model lacks. For every effect in the library that the scene
//! leaves off, the model is re-run on the same measured kinematics with the effect on (at its
//! default parameters), the difference through the instrument is the effect's signature, and
//! its amplitude is fitted to the residual by linear least squares (all channels together, each
//! weighted by its measured RMS). Candidates are ranked by the share of the residual they
//! explain; one is significant when it removes more than a quarter of the residual and more than
//! the measurement's own cycle-to-cycle spread could account for. When none is, the diagnosis
//! says so, with where in the stroke the residual is and its harmonics.
//!
//! Physical parameters (all but an amplitude-like `coefficient`) are fitted by a grid over their
//! declared bounds, evaluated in parallel, then from each of up to three grid points (the best,
//! and the best whose amplitude is within a factor 4 of 1: a tiny signature scaled up fits
//! noise) a pattern search (each parameter stepped up and down, the step halved when nothing
//! improves), and last
//! Levenberg-Marquardt (damped Gauss-Newton) from where it stopped: the amplitude is solved for
//! exactly at every trial (variable projection, Golub & Pereyra 1973), so the iteration is over
//! the physical parameters alone, with a forward-difference Jacobian of the weighted residual
//! (its columns in parallel) and the step held inside the declared bounds. Levenberg-Marquardt
//! straight from the grid point was tried and stalls: on a hidden peel (duration 0.116, 26.6°)
//! it crept along a valley to 19 % explained in ten iterations, where the pattern search reaches
//! the significant fit the tests ask for; so it serves as the local finish, not the search. A
//! single start was not enough either: at a hidden peel of 0.120 s and 25.1° the search from
//! the grid's best point ended at amplitude 46 explaining 15 %; from the plausible starts it
//! finds 39 % at amplitude 1.19 (docs/MEASUREMENTS.md).

use crate::aero::effects::{ModelConfig, registry};
use crate::compare::{
    CompareError, KINEMATICS_FLOOR_DRAWS, instrumented, kinematics_floor, measured, prepare,
};
use crate::measure::process::phase_average;
use crate::measure::spec::Measurement;
use crate::scene::Scene;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use serde::Serialize;

/// One candidate effect.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    /// The effect.
    pub effect: String,
    /// Fitted amplitude (1 = the effect as modelled at its defaults).
    pub amplitude: f64,
    /// Share of the weighted residual power it explains, overall.
    pub explained: f64,
    /// Share per channel.
    pub explained_by_channel: Vec<(String, f64)>,
    /// Share per phase window of the stroke (all channels together).
    pub explained_by_window: Vec<(String, f64)>,
    /// The effect's physical parameters at the best fit (name, value).
    pub parameters: Vec<(String, f64)>,
    /// Whether it passes the significance test.
    pub significant: bool,
    /// The stroke windows where it passes the same test on that window's samples alone: more
    /// than a quarter of the window's residual power explained, and the window's normalised RMS
    /// lowered by more than twice that window's own noise floor
    /// ([`Diagnosis::window_noise_floor`]).
    pub significant_in_windows: Vec<String>,
    /// Why it was not assessed, when it was not (no effect on this model).
    pub note: Option<String>,
}

/// The whole diagnosis.
#[derive(Debug, Clone, Serialize)]
pub struct Diagnosis {
    /// Normalised RMS error of each channel before any candidate.
    pub baseline: Vec<(String, f64)>,
    /// The measurement's cycle-to-cycle variation (from samples a period apart) over its RMS,
    /// per channel, divided by the square root of the number of wingbeats (the noise floor of a
    /// mean residual).
    pub noise_floor: Vec<(String, f64)>,
    /// The same floor from each stroke window's samples alone (the largest over the channels):
    /// the threshold of that window's significance.
    pub window_noise_floor: Vec<(String, f64)>,
    /// How far the model's channels move within the uncertainty of the fitted kinematics
    /// ([`crate::compare::kinematics_floor`]), normalised as the errors: an error at this floor
    /// is what the kinematics' measurement leaves, not a missing effect.
    pub kinematics_floor: Vec<(String, f64)>,
    /// Candidates, best first.
    pub candidates: Vec<Candidate>,
    /// Plain words: the best significant candidate, or the negative result.
    pub verdict: String,
    /// Harmonics 0 (the mean) to 5 of the phase-averaged residual of the channel with the
    /// largest error, as magnitudes over the measured RMS.
    pub residual_harmonics: Vec<f64>,
}

/// One fitted signature.
#[derive(Clone)]
struct Fitted {
    params: Vec<f64>,
    amplitude: f64,
    explained: f64,
    by_channel: Vec<(String, f64)>,
    by_window: Vec<(String, f64)>,
    /// Per window (as `by_window`): the drop in normalised RMS over its samples.
    window_drop: Vec<f64>,
    acts: bool,
    /// The weighted residual left after the amplitude fit, all channels end to end: the
    /// vector whose squared norm the parameter fit minimises.
    left: Vec<f64>,
}

/// Levenberg-Marquardt on the free parameters `free` of a fitted candidate: minimises the
/// squared norm of [`Fitted::left`] (the residual after the amplitude fit, so this is variable
/// projection, Golub & Pereyra 1973, SIAM J. Numer. Anal. 10:413). Each iteration solves
/// `(JᵀJ + λ diag(JᵀJ)) δ = -Jᵀr` (Marquardt 1963, SIAM J. Appl. Math. 11:431) with `J` by
/// forward differences (one evaluation per parameter, in parallel; backward at an upper bound),
/// clamps the step to the declared bounds, accepts it when the residual falls (λ divided by 3)
/// and otherwise raises λ fourfold (at most eight tries per iteration, five iterations: each
/// trial is a whole simulation). It never returns worse than `start`.
fn refine(
    start: Fitted,
    free: &[usize],
    specs: &[crate::aero::effects::ParameterSpec],
    fit: impl Fn(&[f64]) -> Fitted + Sync,
) -> Fitted {
    let power = |f: &Fitted| f.left.iter().map(|x| x * x).sum::<f64>();
    let mut best = start;
    let mut lambda = 1e-2;
    for _ in 0..5 {
        if !best.acts || best.left.is_empty() {
            break;
        }
        let r = DVector::from_column_slice(&best.left);
        let columns: Vec<Option<DVector<f64>>> = free
            .par_iter()
            .map(|&i| {
                let span = specs[i].max - specs[i].min;
                let h = if best.params[i] + span / 256.0 > specs[i].max {
                    -span / 256.0
                } else {
                    span / 256.0
                };
                let mut q = best.params.clone();
                q[i] += h;
                let f = fit(&q);
                (f.acts && f.left.len() == r.len())
                    .then(|| (DVector::from_column_slice(&f.left) - &r) / h)
            })
            .collect();
        let Some(columns) = columns.into_iter().collect::<Option<Vec<_>>>() else {
            break;
        };
        let jac = DMatrix::from_columns(&columns);
        let jtj = jac.transpose() * &jac;
        let jtr = jac.transpose() * &r;
        let mut accepted = false;
        for _ in 0..8 {
            let mut a = jtj.clone();
            for k in 0..free.len() {
                a[(k, k)] += lambda * jtj[(k, k)].max(f64::MIN_POSITIVE);
            }
            let Some(delta) = a.lu().solve(&(-&jtr)) else {
                lambda *= 4.0;
                continue;
            };
            let mut q = best.params.clone();
            for (k, &i) in free.iter().enumerate() {
                q[i] = (q[i] + delta[k]).clamp(specs[i].min, specs[i].max);
            }
            let trial = fit(&q);
            if trial.acts && power(&trial) < power(&best) {
                let gain = 1.0 - power(&trial) / power(&best).max(f64::MIN_POSITIVE);
                best = trial;
                lambda = (lambda / 3.0).max(1e-9);
                accepted = gain > 1e-6;
                break;
            }
            lambda *= 4.0;
        }
        if !accepted {
            break;
        }
    }
    best
}

/// `n` points per axis, evenly inside each `[lo, hi]` (cell centres), all combinations.
/// Starting points of the local search per candidate (diagnose).
const MULTI_STARTS: usize = 3;

/// The local search from one start: a pattern search (each parameter up and down by a step,
/// both tried in parallel, the step halved when nothing improves, six rounds), then
/// Levenberg-Marquardt ([`refine`]) from where it stopped.
fn polish(
    mut best: Fitted,
    free: &[usize],
    specs: &[crate::aero::effects::ParameterSpec],
    fit: &(dyn Fn(&[f64]) -> Fitted + Sync),
) -> Fitted {
    let mut step: Vec<f64> = free
        .iter()
        .map(|&i| (specs[i].max - specs[i].min) / 8.0)
        .collect();
    for _ in 0..6 {
        let mut improved = false;
        for (k, &i) in free.iter().enumerate() {
            let trials: Vec<Vec<f64>> = [-1.0, 1.0]
                .iter()
                .map(|sgn| {
                    let mut q = best.params.clone();
                    q[i] = (q[i] + sgn * step[k]).clamp(specs[i].min, specs[i].max);
                    q
                })
                .collect();
            let tried: Vec<Fitted> = trials.par_iter().map(|q| fit(q)).collect();
            if let Some(r) = tried
                .into_iter()
                .filter(|r| r.acts)
                .max_by(|a, b| a.explained.total_cmp(&b.explained))
                && r.explained > best.explained
            {
                best = r;
                improved = true;
            }
        }
        if !improved {
            for s in step.iter_mut() {
                *s *= 0.5;
            }
        }
    }
    refine(best, free, specs, fit)
}

fn grid_points(lo: &[f64], hi: &[f64], n: usize) -> Vec<Vec<f64>> {
    let mut out = vec![Vec::new()];
    for (a, b) in lo.iter().zip(hi) {
        out = out
            .into_iter()
            .flat_map(|p| {
                (0..n).map(move |k| {
                    let mut q = p.clone();
                    q.push(a + (b - a) * (k as f64 + 0.5) / n as f64);
                    q
                })
            })
            .collect();
    }
    out
}

/// The scene with one effect switched on at `params`, its switches applied.
fn with_effect(scene: &Scene, name: &str, params: &[f64]) -> Scene {
    let mut s = scene.clone();
    let mut config = ModelConfig {
        added_mass: s.added_mass,
        vortex: s.vortex,
    };
    for e in s.effects.iter_mut() {
        if e.effect.name() == name {
            e.on = true;
            e.params[..params.len()].copy_from_slice(params);
            e.effect.configure(&mut config, true, e.values());
        }
    }
    s.added_mass = config.added_mass;
    s.vortex = config.vortex;
    s
}

/// Diagnoses the residual of `scene` against `m`.
pub fn diagnose(scene: &Scene, m: &Measurement) -> Result<Diagnosis, CompareError> {
    diagnose_with_floor(scene, m, None)
}

/// [`diagnose`], with the kinematics floor of each channel given when the caller has it (the
/// ladder's comparison of the same scene computed it) instead of computed again.
fn diagnose_with_floor(
    scene: &Scene,
    m: &Measurement,
    kinematics_floor_given: Option<Vec<f64>>,
) -> Result<Diagnosis, CompareError> {
    let p = prepare(scene, m)?;
    let (base, _) = instrumented(&p, &p.scene, m);
    let meas = measured(&p, m);
    let kin_floor = kinematics_floor_given
        .unwrap_or_else(|| kinematics_floor(&p, &p.scene, m, &base, KINEMATICS_FLOOR_DRAWS));
    let norm = crate::compare::rms;
    let weights: Vec<f64> = meas
        .iter()
        .map(|d| 1.0 / norm(d).max(f64::MIN_POSITIVE))
        .collect();
    let residual: Vec<Vec<f64>> = base
        .iter()
        .zip(&meas)
        .map(|(b, d)| b.iter().zip(d).map(|(x, y)| x - y).collect())
        .collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let r_power: f64 = residual
        .iter()
        .zip(&weights)
        .map(|(r, w)| w * w * dot(r, r))
        .sum();
    // noise floor: the measurement's cycle-to-cycle variation, from the difference of each
    // sample and the one a period earlier (the signal cancels, noise and variation remain:
    // var(d) = 2 var(noise)), over its RMS, shrunk by the number of wingbeats averaged
    let t_sel: Vec<f64> = p.samples.iter().map(|&i| m.forces.t[i]).collect();
    let cycles = p.cycles.count().max(1) as f64;
    let ft = &m.forces.t;
    // per channel, the difference of each compared sample and the one a period earlier (`None`
    // in the first wingbeat), over the channel's RMS
    let period_diffs: Vec<Vec<Option<f64>>> = p
        .channels
        .iter()
        .zip(&meas)
        .map(|(ch, d)| {
            let all = &m.forces.channel(ch).expect("prepared").values;
            let earlier = |t: f64| {
                let i = ft.partition_point(|&x| x <= t).clamp(1, ft.len() - 1);
                all[i - 1] + (all[i] - all[i - 1]) * (t - ft[i - 1]) / (ft[i] - ft[i - 1])
            };
            let scale = norm(d).max(f64::MIN_POSITIVE);
            t_sel
                .iter()
                .zip(d)
                .map(|(t, y)| {
                    (*t - p.cycles.period >= ft[0])
                        .then(|| (y - earlier(t - p.cycles.period)) / scale)
                })
                .collect()
        })
        .collect();
    // the floor of the samples `keep` picks: per channel sqrt(mean(d^2) / 2) / sqrt(wingbeats)
    let floor_of = |keep: &dyn Fn(usize) -> bool| -> Vec<f64> {
        period_diffs
            .iter()
            .map(|diffs| {
                let (sum, n) = diffs
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| keep(*k))
                    .filter_map(|(_, d)| *d)
                    .fold((0.0, 0usize), |(s, n), d| (s + d * d, n + 1));
                (sum / n.max(1) as f64 / 2.0).sqrt() / cycles.sqrt()
            })
            .collect()
    };
    let noise_floor: Vec<(String, f64)> = p
        .channels
        .iter()
        .map(|c| c.to_string())
        .zip(floor_of(&|_| true))
        .collect();
    let baseline: Vec<(String, f64)> = p
        .channels
        .iter()
        .zip(&residual)
        .zip(&weights)
        .map(|((ch, r), w)| (ch.to_string(), norm(r) * w))
        .collect();
    let floor = noise_floor.iter().map(|n| n.1).fold(0.0, f64::max);
    // the stroke window of every compared sample
    let kin_beta = m.kinematics.channel("beta").expect("checked when loading");
    let beta_bins: Vec<f64> = phase_average(
        &p.cycles,
        &m.kinematics.t,
        &kin_beta.values,
        crate::compare::BINS,
    )
    .into_iter()
    .map(|b| b.0)
    .collect();
    let names = crate::compare::window_names(&beta_bins);
    let sample_windows: Vec<&str> = t_sel
        .iter()
        .map(|&t| {
            p.cycles.phase(t).map_or("outside", |ph| {
                names[((ph * crate::compare::BINS as f64) as usize).min(crate::compare::BINS - 1)]
            })
        })
        .collect();
    let mut window_set: Vec<&str> = Vec::new();
    for w in &sample_windows {
        if !window_set.contains(w) {
            window_set.push(w);
        }
    }
    // each window's own floor, from its own samples (the noise of a rig need not be the same
    // over the stroke: a resonance rings after the reversals), the largest over the channels
    let window_floor: Vec<f64> = window_set
        .iter()
        .map(|w| {
            floor_of(&|k| sample_windows[k] == *w)
                .into_iter()
                .fold(0.0, f64::max)
        })
        .collect();
    // one signature: the model with the effect on at `params`, its amplitude fitted
    let fit = |name: &str, params: &[f64]| -> Fitted {
        let on = with_effect(&p.scene, name, params);
        let (with, run) = instrumented(&p, &on, m);
        let signature: Vec<Vec<f64>> = with
            .iter()
            .zip(&base)
            .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x - y).collect())
            .collect();
        let s_power: f64 = signature
            .iter()
            .zip(&weights)
            .map(|(s, w)| w * w * dot(s, s))
            .sum();
        // a run that failed (at these parameters the model diverges) or a signature that is
        // nothing explains nothing
        if run.error.is_some()
            || !s_power.is_finite()
            || s_power <= 1e-20 * r_power.max(f64::MIN_POSITIVE)
        {
            return Fitted {
                params: params.to_vec(),
                amplitude: 0.0,
                explained: 0.0,
                by_channel: Vec::new(),
                by_window: Vec::new(),
                window_drop: Vec::new(),
                acts: false,
                left: Vec::new(),
            };
        }
        let sr: f64 = signature
            .iter()
            .zip(&residual)
            .zip(&weights)
            .map(|((s, r), w)| w * w * dot(s, r))
            .sum();
        // a negative amplitude is the opposite of the mechanism, not the mechanism: held at zero
        let a = (-sr / s_power).max(0.0);
        let left: Vec<Vec<f64>> = residual
            .iter()
            .zip(&signature)
            .map(|(r, s)| r.iter().zip(s).map(|(x, y)| x + a * y).collect())
            .collect();
        let l_power: f64 = left
            .iter()
            .zip(&weights)
            .map(|(l, w)| w * w * dot(l, l))
            .sum();
        let by_channel = p
            .channels
            .iter()
            .zip(residual.iter().zip(&left))
            .map(|(ch, (r, l))| {
                (
                    ch.to_string(),
                    1.0 - dot(l, l) / dot(r, r).max(f64::MIN_POSITIVE),
                )
            })
            .collect();
        // per phase window: the weighted residual power before and after, over its samples
        let mut by_window: Vec<(String, f64)> = Vec::new();
        let mut window_drop: Vec<f64> = Vec::new();
        for name in &window_set {
            let (mut before, mut after, mut count) = (0.0, 0.0, 0usize);
            for (k, wname) in sample_windows.iter().enumerate() {
                if wname == name {
                    count += residual.len();
                    for c in 0..residual.len() {
                        before += weights[c] * weights[c] * residual[c][k] * residual[c][k];
                        after += weights[c] * weights[c] * left[c][k] * left[c][k];
                    }
                }
            }
            by_window.push((
                name.to_string(),
                1.0 - after / before.max(f64::MIN_POSITIVE),
            ));
            let n = count.max(1) as f64;
            window_drop.push((before / n).sqrt() - (after / n).sqrt());
        }
        Fitted {
            params: params.to_vec(),
            amplitude: a,
            explained: 1.0 - l_power / r_power.max(f64::MIN_POSITIVE),
            by_channel,
            by_window,
            window_drop,
            acts: true,
            left: left
                .iter()
                .zip(&weights)
                .flat_map(|(l, w)| l.iter().map(move |x| w * x))
                .collect(),
        }
    };
    let mut candidates = Vec::new();
    for effect in registry() {
        let Some(setting) = scene
            .effects
            .iter()
            .find(|e| e.effect.name() == effect.name() && !e.on)
        else {
            continue;
        };
        let defaults = setting.values().to_vec();
        let mut best = fit(effect.name(), &defaults);
        if !best.acts {
            candidates.push(Candidate {
                effect: effect.name().into(),
                amplitude: 0.0,
                explained: 0.0,
                explained_by_channel: Vec::new(),
                explained_by_window: Vec::new(),
                parameters: Vec::new(),
                significant: false,
                significant_in_windows: Vec::new(),
                note: Some("no effect on this model (its hook does not act here)".into()),
            });
            continue;
        }
        // the physical parameters (an amplitude-like `coefficient` is the fitted amplitude):
        // a grid over their bounds evaluated in parallel, then a finer grid around the best
        let specs = effect.parameters();
        let free: Vec<usize> = (0..specs.len())
            .filter(|&i| specs[i].name != "coefficient")
            .collect();
        if !free.is_empty() {
            let lo: Vec<f64> = free.iter().map(|&i| specs[i].min).collect();
            let hi: Vec<f64> = free.iter().map(|&i| specs[i].max).collect();
            // a coarse grid over the bounds (in parallel) ...
            let grid = grid_points(&lo, &hi, 4);
            let results: Vec<Fitted> = grid
                .par_iter()
                .map(|g| {
                    let mut params = defaults.clone();
                    for (k, &i) in free.iter().enumerate() {
                        params[i] = g[k];
                    }
                    fit(effect.name(), &params)
                })
                .collect();
            // ... then, from several of the best grid points (the best, and the best whose
            // amplitude is within a factor 4 of the effect's own strength: a tiny signature
            // scaled up fits noise), a pattern search and Levenberg-Marquardt; the best result
            // wins
            let mut acting: Vec<Fitted> = results.into_iter().filter(|r| r.acts).collect();
            acting.sort_by(|a, b| b.explained.total_cmp(&a.explained));
            let plausible = |r: &Fitted| (0.25..=4.0).contains(&r.amplitude.abs());
            let mut starts: Vec<Fitted> = acting.iter().take(1).cloned().collect();
            for r in acting.iter().filter(|r| plausible(r)) {
                if starts.len() >= MULTI_STARTS {
                    break;
                }
                if !starts.iter().any(|s| s.params == r.params) {
                    starts.push(r.clone());
                }
            }
            if best.acts && !starts.iter().any(|s| s.params == best.params) {
                starts.push(best.clone());
            }
            for start in starts {
                let polished = polish(start, &free, specs, &|q| fit(effect.name(), q));
                if polished.explained > best.explained || !best.acts {
                    best = polished;
                }
            }
        }
        // significant: a quarter of the residual, and a drop in normalised RMS above twice the noise floor
        let drop = r_power.sqrt() * (1.0 - (1.0 - best.explained).max(0.0).sqrt())
            / (p.channels.len() as f64 * p.samples.len() as f64).sqrt();
        let significant = best.explained > 0.25 && drop > 2.0 * floor;
        let significant_in_windows = best
            .by_window
            .iter()
            .zip(&best.window_drop)
            .zip(&window_floor)
            .filter(|(((_, share), drop), f)| *share > 0.25 && **drop > 2.0 * **f)
            .map(|(((w, _), _), _)| w.clone())
            .collect();
        candidates.push(Candidate {
            effect: effect.name().into(),
            amplitude: best.amplitude,
            explained: best.explained,
            explained_by_channel: best.by_channel,
            explained_by_window: best.by_window,
            parameters: specs
                .iter()
                .zip(&best.params)
                .map(|(s, v)| (s.name.to_string(), *v))
                .collect(),
            significant,
            significant_in_windows,
            note: None,
        });
    }
    candidates.sort_by(|a, b| b.explained.total_cmp(&a.explained));
    // harmonics of the worst channel's phase-averaged residual
    let worst = (0..residual.len())
        .max_by(|&i, &j| {
            (norm(&residual[i]) * weights[i]).total_cmp(&(norm(&residual[j]) * weights[j]))
        })
        .unwrap_or(0);
    let bins = phase_average(&p.cycles, &t_sel, &residual[worst], crate::compare::BINS);
    let values: Vec<f64> = bins
        .iter()
        .map(|b| if b.0.is_finite() { b.0 } else { 0.0 })
        .collect();
    let nb = values.len() as f64;
    let residual_harmonics = (0..=5)
        .map(|k| {
            let (c, sn) = values
                .iter()
                .enumerate()
                .fold((0.0, 0.0), |(c, sn), (i, v)| {
                    let ph = 2.0 * std::f64::consts::PI * k as f64 * (i as f64 + 0.5) / nb;
                    (c + v * ph.cos(), sn + v * ph.sin())
                });
            // harmonic 0 is the mean (no factor 2)
            (if k == 0 { 1.0 } else { 2.0 }) * (c * c + sn * sn).sqrt() / nb * weights[worst]
        })
        .collect::<Vec<_>>();
    let verdict = match candidates.iter().find(|c| c.significant) {
        Some(c) => format!(
            "{} explains {:.0} % of the residual (amplitude {:.2} of the effect as modelled)",
            c.effect,
            100.0 * c.explained,
            c.amplitude
        ),
        None => {
            let k = residual_harmonics
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map_or(1, |(i, _)| i);
            format!(
                "no candidate explains the residual: the largest is in `{}` (normalised RMS {:.3}), mostly {}; the candidates tried: {}",
                p.channels[worst],
                baseline[worst].1,
                if k == 0 {
                    "a constant offset over the wingbeat".to_string()
                } else {
                    format!("at harmonic {k} of the wingbeat")
                },
                candidates
                    .iter()
                    .map(|c| format!("{} ({:.0} %)", c.effect, 100.0 * c.explained))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    };
    let mut d = Diagnosis {
        kinematics_floor: p.channels.iter().cloned().zip(kin_floor).collect(),
        baseline,
        noise_floor,
        window_noise_floor: window_set
            .iter()
            .map(|w| w.to_string())
            .zip(window_floor.iter().copied())
            .collect(),
        candidates,
        verdict,
        residual_harmonics,
    };
    d.verdict.push_str(&d.floor_clause());
    Ok(d)
}

/// `name value, name value, ...` with `digits` decimals.
fn named_values<'a>(items: impl IntoIterator<Item = (&'a String, f64)>, digits: usize) -> String {
    items
        .into_iter()
        .map(|(name, v)| format!("{name} {v:.digits$}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The diagnosis as a table.
pub fn table(d: &Diagnosis) -> String {
    let mut s = String::from("baseline normalised RMS error: ");
    s.push_str(&named_values(d.baseline.iter().map(|(c, v)| (c, *v)), 3));
    s.push_str(&format!(
        "\n{:<22} {:>10} {:>10} {:>12}  by channel\n",
        "effect", "amplitude", "explained", "significant"
    ));
    for c in &d.candidates {
        match &c.note {
            Some(n) => s.push_str(&format!("{:<22} {n}\n", c.effect)),
            None => s.push_str(&format!(
                "{:<22} {:>10.3} {:>9.1}% {:>12}  {}\n",
                c.effect,
                c.amplitude,
                100.0 * c.explained,
                if c.significant { "yes" } else { "no" },
                c.explained_by_channel
                    .iter()
                    .map(|(ch, v)| format!("{ch} {:.0}%", 100.0 * v))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
        }
    }
    if let Some(c) = d.best() {
        s.push_str(&format!(
            "{} by stroke window: {}\n",
            c.effect,
            c.explained_by_window
                .iter()
                .map(|(w, v)| format!(
                    "{w} {:.0}%{}",
                    100.0 * v,
                    if c.significant_in_windows.contains(w) {
                        " (significant)"
                    } else {
                        ""
                    }
                ))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    s.push_str(&format!(
        "noise floor by stroke window: {}\n",
        named_values(d.window_noise_floor.iter().map(|(w, f)| (w, *f)), 4)
    ));
    s.push_str(&format!(
        "floor of the fitted kinematics (how far the model moves within their uncertainty): {}\n",
        named_values(d.kinematics_floor.iter().map(|(c, f)| (c, *f)), 3)
    ));
    if let Some(c) = d.best() {
        s.push_str(&format!(
            "error left with {}: {}\n",
            c.effect,
            d.error_left(c)
                .iter()
                .zip(&d.kinematics_floor)
                .map(|((ch, e), (_, f))| format!(
                    "{ch} {e:.3} ({:.0} % above the floor)",
                    100.0 * excess_over_floor(*e, *f) / e.max(f64::MIN_POSITIVE)
                ))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    s.push_str(&format!("verdict: {}\n", d.verdict));
    s
}

/// The part of a normalised error above a floor, `sqrt(max(0, e^2 - floor^2))`: independent
/// errors add in power, so this is what is left for physics to explain.
pub fn excess_over_floor(error: f64, floor: f64) -> f64 {
    (error * error - floor * floor).max(0.0).sqrt()
}

impl Diagnosis {
    /// The best significant candidate, if any.
    pub fn best(&self) -> Option<&Candidate> {
        self.candidates.iter().find(|c| c.significant)
    }

    /// The verdict's last words on the kinematics floor: where the best significant candidate
    /// leaves each channel against it, or, without one, whether the residual is already there.
    fn floor_clause(&self) -> String {
        let describe = |errors: &[(String, f64)]| -> Vec<String> {
            errors
                .iter()
                .zip(&self.kinematics_floor)
                .filter(|((_, e), (_, f))| excess_over_floor(*e, *f) > 0.5 * e)
                .map(|((ch, e), (_, f))| format!("{ch} ({e:.3} against {f:.3})"))
                .collect()
        };
        let (errors, subject) = match self.best() {
            Some(c) => (self.error_left(c), "the error it leaves"),
            None => (self.baseline.clone(), "the residual"),
        };
        let above = describe(&errors);
        if above.is_empty() {
            format!(
                "; {subject} is within the floor the fitted kinematics set in every channel \
                 (the model moves that much within their uncertainty)"
            )
        } else {
            format!(
                "; {subject} is above the floor the fitted kinematics set in {}",
                above.join(", ")
            )
        }
    }

    /// Each channel's normalised RMS error once the candidate is added at its fitted amplitude,
    /// `baseline sqrt(1 - explained)` (from the share of the channel's residual power it
    /// explains).
    pub fn error_left(&self, c: &Candidate) -> Vec<(String, f64)> {
        self.baseline
            .iter()
            .zip(&c.explained_by_channel)
            .map(|((ch, e), (_, x))| (ch.clone(), e * (1.0 - x).max(0.0).sqrt()))
            .collect()
    }
}

/// The scene with the named effects switched on at their defaults (`--with`); an unknown or
/// already-on name is an error naming the known ones.
pub fn with_effects(scene: &Scene, names: &[&str]) -> Result<Scene, String> {
    let mut s = scene.clone();
    for name in names {
        let Some(setting) = s.effects.iter().find(|e| e.effect.name() == *name) else {
            return Err(format!(
                "unknown effect `{name}`; known effects: {}",
                registry()
                    .iter()
                    .map(|e| e.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        };
        let params = setting.values().to_vec();
        s = with_effect(&s, name, &params);
    }
    Ok(s)
}

/// One rung of the error ladder.
#[derive(Debug, Clone, Serialize)]
pub struct Rung {
    /// The effect added at this rung (`None` for the model as given).
    pub added: Option<String>,
    /// Its parameters as added (the amplitude folded into a `coefficient` where there is one).
    pub parameters: Vec<(String, f64)>,
    /// Normalised RMS error of each channel after it.
    pub errors: Vec<(String, f64)>,
    /// The kinematics floor of each channel's error at this rung
    /// ([`crate::compare::kinematics_floor`]).
    pub kinematics_floor: Vec<f64>,
}

/// The error ladder: the diagnosis's best significant effect added to the model (at its fitted
/// parameters), the model compared again and diagnosed again, until no candidate is significant
/// or `max_rungs` effects are in.
pub fn ladder(scene: &Scene, m: &Measurement, max_rungs: usize) -> Result<Vec<Rung>, CompareError> {
    type Errors = (Vec<(String, f64)>, Vec<f64>);
    let errors = |s: &Scene| -> Result<Errors, CompareError> {
        let (c, _) = crate::compare::compare(s, m)?;
        Ok((
            c.channels
                .iter()
                .map(|ch| (ch.channel.clone(), ch.normalized_rms_error))
                .collect(),
            c.channels.iter().map(|ch| ch.kinematics_floor).collect(),
        ))
    };
    let mut current = scene.clone();
    let (first, first_floor) = errors(&current)?;
    let mut rungs = vec![Rung {
        added: None,
        parameters: Vec::new(),
        errors: first,
        kinematics_floor: first_floor,
    }];
    for _ in 0..max_rungs {
        // the rung's comparison of this scene has its floor already
        let floor = rungs.last().map(|r| r.kinematics_floor.clone());
        let d = diagnose_with_floor(&current, m, floor)?;
        let Some(best) = d.candidates.iter().find(|c| c.significant) else {
            break;
        };
        let mut params: Vec<f64> = best.parameters.iter().map(|p| p.1).collect();
        if let Some(i) = best.parameters.iter().position(|p| p.0 == "coefficient") {
            params[i] *= best.amplitude;
        }
        current = with_effect(&current, &best.effect, &params);
        let parameters = best
            .parameters
            .iter()
            .zip(&params)
            .map(|(p, v)| (p.0.clone(), *v))
            .collect();
        let (errors, kinematics_floor) = errors(&current)?;
        rungs.push(Rung {
            added: Some(best.effect.clone()),
            parameters,
            errors,
            kinematics_floor,
        });
    }
    Ok(rungs)
}

/// The ladder as a table.
pub fn ladder_table(rungs: &[Rung]) -> String {
    let mut s = String::from("error ladder (normalised RMS error after each effect added):\n");
    for (k, r) in rungs.iter().enumerate() {
        let name = r.added.as_deref().unwrap_or("the model as given");
        s.push_str(&format!(
            "  {k}. {name:<22} {}\n",
            named_values(r.errors.iter().map(|(c, v)| (c, *v)), 3)
        ));
    }
    if let Some(last) = rungs.last() {
        s.push_str(&format!(
            "  the floor the fitted kinematics set: {}\n",
            named_values(
                last.errors
                    .iter()
                    .zip(&last.kinematics_floor)
                    .map(|((c, _), f)| (c, *f)),
                3
            )
        ));
    }
    s
}

/// The ladder as an SVG plot: each channel's normalised error against the rung, and its
/// kinematics floor dashed in the same colour.
pub fn ladder_plot(rungs: &[Rung]) -> String {
    let colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"];
    let channels: Vec<String> = rungs.first().map_or(Vec::new(), |r| {
        r.errors.iter().map(|e| e.0.clone()).collect()
    });
    let floor_labels: Vec<String> = channels
        .iter()
        .map(|ch| format!("{ch}: kinematics floor"))
        .collect();
    // each channel's error (solid) and its kinematics floor (dashed, same colour) over the rungs
    let series = |ch: &str, floor: bool| -> Vec<(f64, f64)> {
        rungs
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let k = r.errors.iter().position(|e| e.0 == ch);
                let v = match (k, floor) {
                    (Some(k), false) => r.errors[k].1,
                    (Some(k), true) => r.kinematics_floor.get(k).copied().unwrap_or(f64::NAN),
                    (None, _) => f64::NAN,
                };
                (i as f64, v)
            })
            .collect()
    };
    let lines = channels
        .iter()
        .enumerate()
        .flat_map(|(k, ch)| {
            [
                crate::render::plot::Line {
                    label: ch.as_str(),
                    colour: colours[k % colours.len()],
                    points: series(ch, false),
                    dashed: false,
                },
                crate::render::plot::Line {
                    label: floor_labels[k].as_str(),
                    colour: colours[k % colours.len()],
                    points: series(ch, true),
                    dashed: true,
                },
            ]
        })
        .collect();
    let names: Vec<String> = rungs
        .iter()
        .enumerate()
        .map(|(i, r)| format!("{i}: {}", r.added.as_deref().unwrap_or("as given")))
        .collect();
    crate::render::plot::Plot {
        title: format!("error ladder ({})", names.join(", ")),
        x_label: "rung (effects added one at a time)".into(),
        y_label: "normalised RMS error".into(),
        lines,
        band: Vec::new(),
        shaded: Vec::new(),
    }
    .svg(720.0, 360.0)
}

#[cfg(test)]
mod tests {
    use super::{Fitted, refine};
    use crate::aero::effects::ParameterSpec;

    fn spec(name: &'static str, min: f64, max: f64) -> ParameterSpec {
        ParameterSpec {
            name,
            unit: "1",
            default: 0.0,
            min,
            max,
            doc: "",
        }
    }

    fn fitted(params: &[f64], left: Vec<f64>) -> Fitted {
        Fitted {
            params: params.to_vec(),
            amplitude: 1.0,
            explained: 0.0,
            by_channel: Vec::new(),
            by_window: Vec::new(),
            window_drop: Vec::new(),
            acts: true,
            left,
        }
    }

    #[test]
    fn levenberg_marquardt_finds_the_minimum_of_a_nonlinear_residual() {
        // r = (exp(p0) - exp(0.3), (p1 - 2)(1 + p0), 0.1 p0 p1 - 0.06): zero at (0.3, 2)
        let specs = [spec("a", -1.0, 1.0), spec("b", 0.0, 5.0)];
        let residual = |q: &[f64]| {
            fitted(
                q,
                vec![
                    q[0].exp() - 0.3f64.exp(),
                    (q[1] - 2.0) * (1.0 + q[0]),
                    0.1 * q[0] * q[1] - 0.06,
                ],
            )
        };
        let out = refine(residual(&[0.0, 1.0]), &[0, 1], &specs, residual);
        assert!((out.params[0] - 0.3).abs() < 1e-3, "{:?}", out.params);
        assert!((out.params[1] - 2.0).abs() < 1e-3, "{:?}", out.params);
    }

    #[test]
    fn levenberg_marquardt_stays_inside_the_bounds_and_never_worsens() {
        // the unconstrained minimum (p0 = 3) is outside [0, 1]: it must stop at the bound;
        // the third parameter is not free and must not move
        let specs = [
            spec("a", 0.0, 1.0),
            spec("b", -1.0, 1.0),
            spec("c", 0.0, 9.0),
        ];
        let residual = |q: &[f64]| fitted(q, vec![q[0] - 3.0, q[1] + 0.5, q[2]]);
        let start = residual(&[0.2, 0.9, 7.0]);
        let power = |f: &Fitted| f.left.iter().map(|x| x * x).sum::<f64>();
        let before = power(&start);
        let out = refine(start, &[0, 1], &specs, residual);
        assert!(
            out.params[0] <= 1.0 && out.params[0] > 0.999,
            "{:?}",
            out.params
        );
        assert!((out.params[1] + 0.5).abs() < 1e-3, "{:?}", out.params);
        assert_eq!(out.params[2], 7.0);
        assert!(power(&out) < before);
    }
}
