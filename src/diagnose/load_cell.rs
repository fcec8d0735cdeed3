//! The diagnosis of a measured deforming wing against its load cell (`flapsim wing-loads
//! --load-cell`, seed 001): which part of the model, scaled, or added where the model leaves it
//! out, explains what the model misses, and where in the stroke.
//!
//! It starts from [`LoadCellBaseline`] and never evaluates the model again: the residual
//! `r = measured - model` and, per candidate, its signature `s` (what the part adds to the model
//! through the rig's filter, both channels): the translational, rotational and added-mass
//! forces, the inertia, and a clock offset between the markers and the load cell (`-dF/dt`).
//! The model's force is linear in each of these, so a candidate's amplitude is the least-squares
//! `a = <r, s> / <s, s>` over both channels, each weighted by one over its measured RMS (as the
//! comparison's normalised errors are): for a part the model has, `1 + a` is the factor it is
//! off by; for one it leaves out, `a` is how much of it the data hold (1: all of it); for the
//! clock, `a` is the offset in seconds (the load cell's stamps late against the markers': the
//! force read at stamp `t` is the model's at `t - a`, `F(t) - a dF/dt`).
//!
//! Significance: the amplitude is fitted on each complete cycle alone; their scatter over the
//! square root of the cycles is the amplitude's standard error (the noise as the record shows
//! it, coloured or not, with no model of it). A candidate is significant when its amplitude is
//! more than three standard errors from zero and it explains at least a tenth of the residual's
//! power (so a systematic remainder far below the noise, the map's between the ribs, is not
//! taken for a mechanism). With fewer than three cycles nothing is judged significant.
//!
//! Signatures that nearly coincide (the added mass and the inertia both follow the wing's
//! normal acceleration in hover) cannot be told apart by a load cell: the verdict names any
//! candidate whose signature correlates above 0.9 with the best one's.

use crate::compare::load_cell::LoadCellBaseline;
use serde::Serialize;

/// Amplitudes beyond this many standard errors are significant.
const SIGNIFICANT_SIGMA: f64 = 3.0;
/// A significant candidate explains at least this share of the residual's power.
const SIGNIFICANT_SHARE: f64 = 0.1;
/// Signatures more correlated than this cannot be told apart.
const INDISTINGUISHABLE: f64 = 0.9;

/// One candidate's fit.
#[derive(Debug, Clone, Serialize)]
pub struct WingCandidate {
    /// `translational`, `rotational`, `added_mass`, `inertia` or `time_offset`.
    pub name: String,
    /// Whether the model includes the part (its scale is then `1 + amplitude`).
    pub in_model: bool,
    /// The least-squares amplitude over the whole record (s for `time_offset`).
    pub amplitude: f64,
    /// Its standard error from the cycles' scatter (`NaN`, `null` in JSON, with fewer than three
    /// cycles).
    pub amplitude_sd: f64,
    /// The share of the residual's (weighted) power it explains.
    pub explained: f64,
    /// Judged significant.
    pub significant: bool,
    /// What the amplitude says, in words.
    pub meaning: String,
    /// Per channel: the normalised RMS error with the candidate added.
    pub errors_after: Vec<(String, f64)>,
    /// Per channel: the phase bin (t/T) where the fitted contribution is largest, and its window.
    pub peak: Vec<(String, f64, &'static str)>,
}

/// The diagnosis.
#[derive(Debug, Clone, Serialize)]
pub struct WingDiagnosis {
    /// Per channel: the normalised RMS error of the model as it stands.
    pub errors: Vec<(String, f64)>,
    /// Complete cycles the significance rests on.
    pub cycles: usize,
    /// Every candidate, the one explaining most first.
    pub candidates: Vec<WingCandidate>,
    /// Candidates whose signature correlates with the best one's above 0.9.
    pub indistinguishable_from_best: Vec<(String, f64)>,
    /// The verdict in words.
    pub verdict: String,
}

/// Weighted inner product over both channels, on the samples `keep` marks (all without one).
fn dot(a: &[Vec<f64>], b: &[Vec<f64>], w: &[f64], keep: Option<&[bool]>) -> f64 {
    a.iter()
        .zip(b)
        .zip(w)
        .map(|((x, y), w)| {
            w * w
                * x.iter()
                    .zip(y)
                    .enumerate()
                    .filter(|(k, _)| keep.is_none_or(|m| m[*k]))
                    .map(|(_, (p, q))| p * q)
                    .sum::<f64>()
        })
        .sum()
}

fn meaning(name: &str, in_model: bool, a: f64) -> String {
    match (name, in_model) {
        ("time_offset", _) => format!(
            "the load cell's samples stamped {:.2} ms late against the markers' clock",
            a * 1e3
        ),
        (part, true) => format!("the {part} force {:.3} times the model's", 1.0 + a),
        (part, false) => format!("{:.2} of the {part} force the model leaves out", a),
    }
}

/// The diagnosis of the baseline's residual.
pub fn diagnose_load_cell(b: &LoadCellBaseline) -> WingDiagnosis {
    let w: Vec<f64> = b
        .measured
        .iter()
        .map(|m| 1.0 / crate::compare::rms(m).max(f64::MIN_POSITIVE))
        .collect();
    // what the model misses: measured - model
    let missing: Vec<Vec<f64>> = b
        .residual
        .iter()
        .map(|r| r.iter().map(|v| -v).collect())
        .collect();
    let power = dot(&missing, &missing, &w, None).max(f64::MIN_POSITIVE);
    let cycle_masks: Vec<Vec<bool>> = (0..b.cycles.count())
        .map(|c| {
            let (lo, hi) = (b.cycles.starts[c], b.cycles.starts[c + 1]);
            b.times.iter().map(|&t| t >= lo && t < hi).collect()
        })
        .collect();
    let errors = |r: &[Vec<f64>]| -> Vec<(String, f64)> {
        b.channels
            .iter()
            .zip(r)
            .zip(&w)
            .map(|((c, r), w)| (c.clone(), crate::compare::rms(r) * w))
            .collect()
    };
    let mut candidates: Vec<WingCandidate> = b
        .signatures
        .iter()
        .zip(&b.included)
        .map(|((name, s), &in_model)| {
            let ss = dot(s, s, &w, None).max(f64::MIN_POSITIVE);
            let a = dot(&missing, s, &w, None) / ss;
            let per_cycle: Vec<f64> = cycle_masks
                .iter()
                .map(|k| {
                    dot(&missing, s, &w, Some(k)) / dot(s, s, &w, Some(k)).max(f64::MIN_POSITIVE)
                })
                .collect();
            let c = per_cycle.len() as f64;
            let amplitude_sd = if per_cycle.len() >= 3 {
                let mean = per_cycle.iter().sum::<f64>() / c;
                (per_cycle.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (c - 1.0) / c).sqrt()
            } else {
                f64::NAN
            };
            let explained = a * a * ss / power;
            let after: Vec<Vec<f64>> = b
                .residual
                .iter()
                .zip(s)
                .map(|(r, s)| r.iter().zip(s).map(|(r, s)| r + a * s).collect())
                .collect();
            let peak = b
                .channels
                .iter()
                .zip(s)
                .map(|(ch, s)| {
                    let bins = crate::measure::process::phase_average(
                        &b.cycles,
                        &b.times,
                        &s.iter().map(|v| a * v).collect::<Vec<_>>(),
                        crate::compare::BINS,
                    );
                    let k = (0..bins.len())
                        .filter(|&k| bins[k].0.is_finite())
                        .max_by(|&i, &j| bins[i].0.abs().total_cmp(&bins[j].0.abs()))
                        .unwrap_or(0);
                    (
                        ch.clone(),
                        (k as f64 + 0.5) / bins.len() as f64,
                        b.windows[k],
                    )
                })
                .collect();
            WingCandidate {
                name: name.clone(),
                in_model,
                amplitude: a,
                amplitude_sd,
                explained,
                significant: amplitude_sd.is_finite()
                    && a.abs() > SIGNIFICANT_SIGMA * amplitude_sd
                    && explained >= SIGNIFICANT_SHARE,
                meaning: meaning(name, in_model, a),
                errors_after: errors(&after),
                peak,
            }
        })
        .collect();
    candidates.sort_by(|x, y| y.explained.total_cmp(&x.explained));
    let best = &candidates[0];
    let best_signature = &b
        .signatures
        .iter()
        .find(|(n, _)| *n == best.name)
        .expect("a candidate's signature")
        .1;
    let indistinguishable: Vec<(String, f64)> = b
        .signatures
        .iter()
        .filter(|(n, _)| *n != best.name)
        .filter_map(|(n, s)| {
            let r = dot(s, best_signature, &w, None)
                / (dot(s, s, &w, None) * dot(best_signature, best_signature, &w, None))
                    .sqrt()
                    .max(f64::MIN_POSITIVE);
            (r.abs() > INDISTINGUISHABLE).then(|| (n.clone(), r))
        })
        .collect();
    let verdict = verdict(best, &indistinguishable, b.cycles.count());
    WingDiagnosis {
        errors: errors(&b.residual),
        cycles: b.cycles.count(),
        candidates,
        indistinguishable_from_best: indistinguishable,
        verdict,
    }
}

fn verdict(best: &WingCandidate, alike: &[(String, f64)], cycles: usize) -> String {
    if cycles < 3 {
        return format!(
            "{cycles} complete cycles: too few to judge any candidate (at least 3); the best is {} ({}, explaining {:.0} % of the residual)",
            best.name,
            best.meaning,
            100.0 * best.explained
        );
    }
    if !best.significant {
        return format!(
            "nothing in the model's parts explains the residual above its noise: the best, {}, explains {:.0} % ({}, {:.1} standard errors)",
            best.name,
            100.0 * best.explained,
            best.meaning,
            best.amplitude.abs() / best.amplitude_sd
        );
    }
    let alike = if alike.is_empty() {
        String::new()
    } else {
        format!(
            "; a load cell cannot tell it from {} here (signatures correlated {})",
            alike
                .iter()
                .map(|a| a.0.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            alike
                .iter()
                .map(|a| format!("{:.2}", a.1))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    format!(
        "{}: {} ({:.1} standard errors), explaining {:.0} % of the residual, largest at t/T = {:.2} ({}){alike}",
        best.name,
        best.meaning,
        best.amplitude.abs() / best.amplitude_sd,
        100.0 * best.explained,
        best.peak.first().map_or(f64::NAN, |p| p.1),
        best.peak.first().map_or("", |p| p.2),
    )
}
