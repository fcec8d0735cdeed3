//! The best-subset selection of the joint stage (issue 37, item 1): every model of up to
//! [`MAX_TERMS`] terms (effects and `[calibrate]` parameters) is scored on held-out wingbeats,
//! so that no early step can block the right set as a greedy forward step does.
//!
//! A model is a set `S` of terms beside the terms always in (`forced`: the calibration carried
//! from an earlier pass). Its held-out error is the sum over wingbeats of each wingbeat's
//! error when the coefficients are fitted on the other wingbeats (leave-one-wingbeat-out
//! cross-validation, Stone 1974, J. R. Stat. Soc. B 36:111). A model is *admissible* when
//! - together its terms remove more than [`super::MIN_SHARE`] of the given model's held-out
//!   error, consistently over wingbeats (the per-wingbeat gains' t statistic above the one-sided
//!   99.5 % quantile, [`super::T_995`]);
//! - each term earns its place: dropping it raises the held-out error consistently (the same
//!   t test on the per-wingbeat gains of the term) and by more than [`MIN_TERM_SHARE`] of the
//!   error without it;
//! - no term makes any channel's held-out RMS error worse, against the model without it, by
//!   more than that channel's floor (the kinematics' and the force noise's together);
//! - it removes more than [`MIN_EXCESS_SHARE`] of the given model's held-out error above the
//!   floor (`sqrt(sum_c max(0, e_c^2 - floor_c^2))`): terms that leave most of it are standing
//!   in for a mechanism of another form, and the hint, not a finding, speaks of what is left.
//!
//! Of the admissible models (and the given one) the one with the least held-out error is the
//! best; the model chosen is the smallest one whose held-out error exceeds the best's by less
//! than one standard error of their per-wingbeat difference (the one-standard-error rule,
//! Breiman et al. 1984, *Classification and Regression Trees*, section 3.4.3; Hastie,
//! Tibshirani & Friedman 2009, *The Elements of Statistical Learning*, section 7.10), which
//! guards against the optimism of picking the best of many. The optimism that is left is
//! measured, not assumed: nested cross-validation (Varma & Simon 2006, BMC Bioinformatics
//! 7:91) runs the whole selection on all wingbeats but one and scores what it chose on that one.

use super::System;

/// The most terms a model may add to the forced ones when the number of models stays below
/// [`MAX_MODELS`]; else one fewer.
pub const MAX_TERMS: usize = 4;

/// The most models compared (the subsets of up to [`MAX_TERMS`] terms are compared only while
/// they are fewer than this; then up to one term fewer).
pub const MAX_MODELS: usize = 4000;

/// The share of the error without it that a term of an admissible model must remove.
pub const MIN_TERM_SHARE: f64 = 0.10;

/// The share of the given model's error above the floor (held out, all channels together)
/// that an admissible model must remove: a model that leaves most of the excess is not a
/// finding but a partial fit, the library's terms standing in for something else.
pub const MIN_EXCESS_SHARE: f64 = 0.5;

/// The weighted cosine above which two terms that the held-out wingbeats cannot tell apart are
/// reported as a confounded set.
pub const CONFOUNDED_COSINE: f64 = 0.8;

/// A model scored on the active wingbeats.
#[derive(Debug, Clone)]
pub(super) struct Scored {
    /// The free terms (indices into the system), ascending.
    pub set: Vec<usize>,
    /// Held-out error of each wingbeat (zero where inactive).
    pub per_beat: Vec<f64>,
    /// Held-out error of each channel, summed over the active wingbeats.
    pub per_channel: Vec<f64>,
    /// Why it is not admissible (`None`: admissible, or the given model).
    pub rejected: Option<String>,
}

impl Scored {
    pub(super) fn total(&self) -> f64 {
        self.per_beat.iter().sum()
    }
}

/// The outcome of one selection over the active wingbeats.
pub(super) struct Outcome {
    /// Every model compared, the given one first.
    pub models: Vec<Scored>,
    /// The index of the best admissible model.
    pub best: usize,
    /// The index of the model chosen by the one-standard-error rule.
    pub chosen: usize,
}

/// The per-wingbeat gains' mean over their standard error (the one-sample t statistic).
fn t_statistic(gains: &[f64]) -> f64 {
    super::consistency(gains, 1.0).1
}

/// The standard error of the sum of the per-wingbeat differences `d` (over the active ones).
pub(super) fn standard_error_of_sum(d: &[f64]) -> f64 {
    let k = d.len() as f64;
    if k < 2.0 {
        return 0.0;
    }
    let mean = d.iter().sum::<f64>() / k;
    let var = d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (k - 1.0);
    (k * var).sqrt()
}

/// All subsets of `free` with at most `k` elements, smallest first, each ascending.
fn subsets(free: &[usize], k: usize) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new()];
    let mut layer: Vec<Vec<usize>> = vec![Vec::new()];
    for _ in 0..k {
        let mut next = Vec::new();
        for s in &layer {
            let start = s
                .last()
                .map_or(0, |&l| free.iter().position(|&f| f == l).unwrap_or(0) + 1);
            for &f in &free[start..] {
                let mut t = s.clone();
                t.push(f);
                next.push(t);
            }
        }
        out.extend(next.iter().cloned());
        layer = next;
    }
    out
}

/// The number of subsets of `n` things with at most `k` elements.
fn count_subsets(n: usize, k: usize) -> usize {
    let mut total = 0usize;
    let mut c = 1usize;
    for i in 0..=k.min(n) {
        total = total.saturating_add(c);
        c = c.saturating_mul(n - i) / (i + 1);
    }
    total
}

/// The largest model size whose subsets number at most [`MAX_MODELS`].
pub(super) fn max_terms(free: usize) -> usize {
    (1..=MAX_TERMS.min(free))
        .rev()
        .find(|&k| count_subsets(free, k) <= MAX_MODELS)
        .unwrap_or(1.min(free))
}

/// The selection's settings.
pub(super) struct Search<'a> {
    pub system: &'a System,
    /// Terms a model may add (indices into the system).
    pub free: Vec<usize>,
    /// Terms always in.
    pub forced: Vec<usize>,
    /// Each channel's floor (normalised RMS).
    pub floors: &'a [f64],
    /// Largest model size.
    pub max_terms: usize,
    /// Each term's name (for the reasons a model is rejected).
    pub names: &'a [String],
    /// Each channel's name.
    pub channel_names: &'a [String],
}

impl Search<'_> {
    fn full(&self, set: &[usize]) -> Vec<usize> {
        self.forced.iter().chain(set).copied().collect()
    }

    fn score(&self, set: Vec<usize>, active: &[bool]) -> Scored {
        let e = self
            .system
            .errors_by_channel(&self.full(&set), true, active);
        let channels = self.system.channels();
        Scored {
            per_beat: e.iter().map(|b| b.iter().sum()).collect(),
            per_channel: (0..channels)
                .map(|c| e.iter().map(|b| b[c]).sum())
                .collect(),
            set,
            rejected: None,
        }
    }

    /// The held-out RMS of channel `c` from its summed error over the active wingbeats.
    pub(super) fn rms(&self, power: f64, c: usize, active: &[bool]) -> f64 {
        let share = active.iter().filter(|&&a| a).count() as f64 / active.len().max(1) as f64;
        let rows = (self.system.rows_of_channel(c) as f64 * share).max(1.0);
        (power / rows).sqrt()
    }

    /// Why the model `s` is not admissible, given every model by its set (`None`: it is).
    fn rejection(
        &self,
        s: &Scored,
        by_set: &std::collections::HashMap<Vec<usize>, usize>,
        models: &[Scored],
        active: &[bool],
        threshold: f64,
    ) -> Option<String> {
        let pick = |v: &[f64]| -> Vec<f64> {
            v.iter()
                .zip(active)
                .filter(|(_, a)| **a)
                .map(|(x, _)| *x)
                .collect()
        };
        let given = &models[0];
        let gains: Vec<f64> = pick(&given.per_beat)
            .iter()
            .zip(pick(&s.per_beat))
            .map(|(a, b)| a - b)
            .collect();
        let share = gains.iter().sum::<f64>() / given.total().max(f64::MIN_POSITIVE);
        if share <= super::MIN_SHARE || t_statistic(&gains) <= threshold {
            return Some(format!(
                "removes {:.0} % of the error together (t = {:.1}; needs more than {:.0} % and t {threshold:.2})",
                100.0 * share,
                t_statistic(&gains),
                100.0 * super::MIN_SHARE
            ));
        }
        let excess = |m: &Scored| -> f64 {
            (0..self.system.channels())
                .map(|c| {
                    let e = self.rms(m.per_channel[c], c, active);
                    let f = self.floors.get(c).copied().unwrap_or(0.0);
                    (e * e - f * f).max(0.0)
                })
                .sum::<f64>()
                .sqrt()
        };
        let removed = 1.0 - excess(s) / excess(given).max(f64::MIN_POSITIVE);
        if removed <= MIN_EXCESS_SHARE {
            return Some(format!(
                "removes {:.0} % of the error above the floor (needs more than {:.0} %)",
                100.0 * removed,
                100.0 * MIN_EXCESS_SHARE
            ));
        }
        for (k, &j) in s.set.iter().enumerate() {
            let mut without = s.set.clone();
            without.remove(k);
            let w = &models[by_set[&without]];
            let gains: Vec<f64> = pick(&w.per_beat)
                .iter()
                .zip(pick(&s.per_beat))
                .map(|(a, b)| a - b)
                .collect();
            let share = gains.iter().sum::<f64>() / w.total().max(f64::MIN_POSITIVE);
            let t = t_statistic(&gains);
            if share <= MIN_TERM_SHARE || t <= threshold {
                return Some(format!(
                    "{} removes {:.0} % of what the others leave (t = {t:.1}; needs more than {:.0} % and t {threshold:.2})",
                    self.names[j],
                    100.0 * share,
                    100.0 * MIN_TERM_SHARE
                ));
            }
            for c in 0..self.system.channels() {
                let worse =
                    self.rms(s.per_channel[c], c, active) - self.rms(w.per_channel[c], c, active);
                let floor = self.floors.get(c).copied().unwrap_or(0.0);
                if worse > floor {
                    return Some(format!(
                        "{} makes {}'s held-out error worse by {worse:.4}, more than its floor {floor:.4}",
                        self.names[j], self.channel_names[c]
                    ));
                }
            }
        }
        None
    }

    /// Every model scored on the `active` wingbeats, its admissibility judged, the best and the
    /// one chosen by the one-standard-error rule.
    pub(super) fn run(&self, active: &[bool]) -> Outcome {
        let sets = subsets(&self.free, self.max_terms);
        use rayon::prelude::*;
        let mut models: Vec<Scored> = sets
            .into_par_iter()
            .map(|s| self.score(s, active))
            .collect();
        let by_set: std::collections::HashMap<Vec<usize>, usize> = models
            .iter()
            .enumerate()
            .map(|(i, m)| (m.set.clone(), i))
            .collect();
        let dof = active.iter().filter(|&&a| a).count().saturating_sub(1);
        let threshold = super::t_quantile(dof);
        let rejected: Vec<Option<String>> = models
            .par_iter()
            .map(|s| {
                if s.set.is_empty() {
                    None
                } else {
                    self.rejection(s, &by_set, &models, active, threshold)
                }
            })
            .collect();
        for (m, r) in models.iter_mut().zip(rejected) {
            m.rejected = r;
        }
        let ok: Vec<usize> = (0..models.len())
            .filter(|&i| models[i].rejected.is_none())
            .collect();
        let best = ok
            .iter()
            .copied()
            .min_by(|&a, &b| models[a].total().total_cmp(&models[b].total()))
            .unwrap_or(0);
        let within = |i: usize| -> bool {
            let d: Vec<f64> = models[i]
                .per_beat
                .iter()
                .zip(&models[best].per_beat)
                .zip(active)
                .filter(|(_, a)| **a)
                .map(|((x, y), _)| x - y)
                .collect();
            d.iter().sum::<f64>() <= standard_error_of_sum(&d)
        };
        let chosen = ok
            .iter()
            .copied()
            .filter(|&i| within(i))
            .min_by(|&a, &b| {
                models[a]
                    .set
                    .len()
                    .cmp(&models[b].set.len())
                    .then(models[a].total().total_cmp(&models[b].total()))
            })
            .unwrap_or(best);
        Outcome {
            models,
            best,
            chosen,
        }
    }
}

/// The chosen model's terms that another term could replace: the model with the other in its
/// place fits the held-out wingbeats within one standard error of the chosen one, and the two
/// signatures' weighted cosine is at least [`CONFOUNDED_COSINE`] in size. Each chosen term gets
/// its closest such partner: (chosen term, partner, the partner's model, cosine).
pub(super) fn confounded_pairs(system: &System, out: &Outcome) -> Vec<(usize, usize, usize, f64)> {
    let chosen = &out.models[out.chosen];
    let mut found = Vec::new();
    for (pos, &j) in chosen.set.iter().enumerate() {
        let mut rest = chosen.set.clone();
        rest.remove(pos);
        let partner = out
            .models
            .iter()
            .enumerate()
            .filter(|(_, m)| m.set.len() == chosen.set.len())
            .filter_map(|(i, m)| {
                let extra: Vec<usize> = m
                    .set
                    .iter()
                    .filter(|x| !rest.contains(x))
                    .copied()
                    .collect();
                let k = *extra.first()?;
                (extra.len() == 1 && k != j && rest.iter().all(|x| m.set.contains(x)))
                    .then_some((k, i))
            })
            .filter(|&(_, i)| {
                let d: Vec<f64> = out.models[i]
                    .per_beat
                    .iter()
                    .zip(&chosen.per_beat)
                    .map(|(x, y)| x - y)
                    .collect();
                d.iter().sum::<f64>() <= standard_error_of_sum(&d)
            })
            .map(|(k, i)| (k, i, system.cosine(j, k)))
            .filter(|(_, _, cos)| cos.abs() >= CONFOUNDED_COSINE)
            .max_by(|a, b| a.2.abs().total_cmp(&b.2.abs()));
        if let Some((k, i, cosine)) = partner {
            found.push((j, k, i, cosine));
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subsets_are_all_there_once() {
        let s = subsets(&[2, 5, 7, 9], 2);
        assert_eq!(s.len(), count_subsets(4, 2));
        assert_eq!(s.len(), 1 + 4 + 6);
        let mut seen = std::collections::HashSet::new();
        for x in &s {
            assert!(x.windows(2).all(|w| w[0] < w[1]), "{x:?}");
            assert!(seen.insert(x.clone()));
        }
        assert_eq!(max_terms(3), 3);
        assert!(count_subsets(30, max_terms(30)) <= MAX_MODELS);
    }

    /// The subset search on `r` with the directions `dirs` (8 wingbeats of 50 rows, one
    /// channel, amplitudes held at 0 or above).
    fn searched(r: &[f64], dirs: &[&[f64]], max_terms: usize) -> (System, Outcome) {
        let beats: Vec<Option<usize>> = (0..r.len()).map(|i| Some(i / 50)).collect();
        let n = dirs.len();
        let system = System::new(
            r,
            dirs,
            (&beats, 8),
            1,
            vec![0.0; n],
            vec![f64::INFINITY; n],
        );
        let names: Vec<String> = (0..n).map(|j| format!("d{j}")).collect();
        let out = Search {
            system: &system,
            free: (0..n).collect(),
            forced: vec![],
            floors: &[0.01],
            max_terms,
            names: &names,
            channel_names: &["lift".into()],
        }
        .run(&[true; 8]);
        (system, out)
    }

    /// Two nearly collinear directions that the held-out wingbeats cannot tell apart: the
    /// chosen one is reported with the other as its confounded partner; an unrelated direction
    /// is not.
    #[test]
    fn nearly_collinear_terms_are_reported_as_confounded() {
        let mut rng = crate::rng::SplitMix64(11);
        let rows = 400;
        let a: Vec<f64> = (0..rows).map(|i| (i as f64 * 0.11).sin()).collect();
        let twin: Vec<f64> = a.iter().map(|x| x + 0.05 * rng.standard_normal()).collect();
        let other: Vec<f64> = (0..rows).map(|i| (i as f64 * 0.023).cos()).collect();
        let r: Vec<f64> = a.iter().map(|x| -x + 0.3 * rng.standard_normal()).collect();
        let (system, out) = searched(&r, &[&a, &twin, &other], 2);
        let chosen = out.models[out.chosen].set.clone();
        assert_eq!(chosen.len(), 1, "{chosen:?}");
        assert!(chosen[0] < 2, "{chosen:?}");
        let pairs = confounded_pairs(&system, &out);
        assert_eq!(pairs.len(), 1, "{pairs:?}");
        let (j, k, _, cos) = pairs[0];
        assert_eq!((j.min(k), j.max(k)), (0, 1));
        assert!(cos > 0.99, "{cos}");
    }

    /// A greedy forward step takes the direction that fits most of the residual alone, `c`
    /// (nearly the sum of `a` and `b`), and then cannot reach `a` and `b`; the subset search
    /// finds them.
    #[test]
    fn the_subset_search_finds_what_a_greedy_first_step_blocks() {
        let mut rng = crate::rng::SplitMix64(7);
        let rows = 400;
        let a: Vec<f64> = (0..rows).map(|i| (i as f64 * 0.11).sin()).collect();
        let b: Vec<f64> = (0..rows).map(|i| (i as f64 * 0.023).cos()).collect();
        let c: Vec<f64> = a
            .iter()
            .zip(&b)
            .map(|(x, y)| x + 0.8 * y + 0.3 * rng.standard_normal())
            .collect();
        let r: Vec<f64> = a
            .iter()
            .zip(&b)
            .map(|(x, y)| -(x + y) + 0.05 * rng.standard_normal())
            .collect();
        let (_, out) = searched(&r, &[&a, &b, &c], 3);
        assert_eq!(out.models[out.chosen].set, vec![0, 1]);
        // alone, c fits best
        let alone = |j: usize| {
            out.models
                .iter()
                .find(|m| m.set == vec![j])
                .unwrap()
                .total()
        };
        assert!(alone(2) < alone(0) && alone(2) < alone(1));
    }
}
