//! The subset search's record (issue 37, item 1): the chosen model, the best, the path of the
//! best model of each size, the runners-up and how much worse each is held out, the
//! terms the rig cannot tell apart, and the nested cross-validation's outer folds.

use super::{MIN_HELD_OUT_WINGBEATS, System, Term, subsets};
use crate::compare::Baseline;
use crate::measure::spec::CalibrationParameter;
use serde::Serialize;

/// A model the subset search compared, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelScore {
    /// Its terms beside the calibration carried from earlier passes.
    pub terms: Vec<Term>,
    /// Its held-out error over the given model's (1: no better than the model as given).
    pub held_out_error: f64,
    /// How much its held-out error exceeds the best admissible model's, over the given model's
    /// (0 for the best).
    pub worse_than_best: f64,
    /// One standard error of that excess (its per-wingbeat differences'), in the same unit.
    pub standard_error: f64,
    /// Each channel's held-out normalised RMS error.
    pub channel_errors: Vec<(String, f64)>,
    /// Why it is not admissible (`None`: admissible, or the model as given).
    pub rejected: Option<String>,
}

/// Two terms the rig cannot tell apart: the chosen model with either fits the held-out
/// wingbeats within one standard error, and their signatures are nearly collinear.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Confounded {
    /// The term in the chosen model.
    pub chosen: Term,
    /// The term that could stand in its place.
    pub alternative: Term,
    /// The weighted cosine of their signatures (each channel over its measured RMS).
    pub cosine: f64,
    /// How much worse the model with the alternative is held out, over the given model's
    /// error (negative: better held out, but not admissible).
    pub worse: f64,
    /// What would separate them, in words.
    pub separation: String,
}

/// One outer fold of the nested cross-validation: the selection run on all wingbeats but one,
/// what it chose, and how that model does on the wingbeat it never saw.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OuterFold {
    /// The wingbeat left out (0 = the first compared).
    pub wingbeat: usize,
    /// The terms the selection on the other wingbeats chose.
    pub terms: Vec<Term>,
    /// That model's error on the left-out wingbeat over the given model's there.
    pub error: f64,
}

/// The subset search's record (held-out case).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SubsetSearch {
    /// Models compared (every subset of up to `max_terms` of the terms offered).
    pub models_compared: usize,
    /// The largest model compared.
    pub max_terms: usize,
    /// The model chosen (the smallest admissible within one standard error of the best).
    pub chosen: ModelScore,
    /// The best admissible model by held-out error.
    pub best: ModelScore,
    /// The path: the best model of each size by held-out error (admissible or not: `rejected`
    /// says why not), from the model as given (size 0).
    pub path: Vec<ModelScore>,
    /// The next best models by held-out error (admissible or not), best first.
    pub runners_up: Vec<ModelScore>,
    /// Terms of the chosen model that another term could replace.
    pub confounded: Vec<Confounded>,
    /// Nested cross-validation: each outer fold's choice and error on the wingbeat it left out.
    pub outer_folds: Vec<OuterFold>,
    /// Share of the given model's error on the left-out wingbeats that the selection procedure
    /// removes (nested: the choice never saw the wingbeat it is scored on).
    pub nested_explained: f64,
}

/// The subset search on `system` (every wingbeat held out in turn), its record, and the terms
/// chosen (the forced ones first).
pub(super) fn subset_selection(
    system: &System,
    terms: &[Term],
    forced: &[usize],
    b: &Baseline,
    directions: &[&[f64]],
) -> (Vec<usize>, SubsetSearch) {
    let names: Vec<String> = terms.iter().map(|t| t.to_string()).collect();
    let free: Vec<usize> = (0..terms.len()).filter(|j| !forced.contains(j)).collect();
    let search = subsets::Search {
        system,
        max_terms: subsets::max_terms(free.len()),
        free,
        forced: forced.to_vec(),
        floors: &b.floor,
        names: &names,
        channel_names: &b.prepared.channels,
    };
    let beats = system.beats();
    let all = vec![true; beats];
    let out = search.run(&all);
    let given = out.models[0].total().max(f64::MIN_POSITIVE);
    let best_total = out.models[out.best].total();
    let score = |m: &subsets::Scored| -> ModelScore {
        let d: Vec<f64> = m
            .per_beat
            .iter()
            .zip(&out.models[out.best].per_beat)
            .map(|(x, y)| x - y)
            .collect();
        ModelScore {
            terms: m.set.iter().map(|&j| terms[j].clone()).collect(),
            held_out_error: m.total() / given,
            worse_than_best: (m.total() - best_total) / given,
            standard_error: subsets::standard_error_of_sum(&d) / given,
            channel_errors: b
                .prepared
                .channels
                .iter()
                .enumerate()
                .map(|(c, ch)| (ch.clone(), search.rms(m.per_channel[c], c, &all)))
                .collect(),
            rejected: m.rejected.clone(),
        }
    };
    let path: Vec<ModelScore> = (0..=search.max_terms)
        .filter_map(|k| {
            out.models
                .iter()
                .filter(|m| m.set.len() == k)
                .min_by(|a, b| a.total().total_cmp(&b.total()))
                .map(&score)
        })
        .collect();
    let mut order: Vec<usize> = (0..out.models.len()).filter(|&i| i != out.chosen).collect();
    order.sort_by(|&a, &b| out.models[a].total().total_cmp(&out.models[b].total()));
    let runners_up = order
        .iter()
        .take(5)
        .map(|&i| score(&out.models[i]))
        .collect();
    let chosen = &out.models[out.chosen];
    let confounded = confounded_terms(system, &out, terms, b, directions, forced);
    let (outer_folds, nested_explained) = nested_cross_validation(&search, system, forced, terms);
    let set = forced
        .iter()
        .copied()
        .chain(by_contribution(&out))
        .collect();
    let record = SubsetSearch {
        models_compared: out.models.len(),
        max_terms: search.max_terms,
        chosen: score(chosen),
        best: score(&out.models[out.best]),
        path,
        runners_up,
        confounded,
        outer_folds,
        nested_explained,
    };
    (set, record)
}

/// Nested cross-validation: the whole selection run on all wingbeats but one, its choice
/// scored on that one; each outer fold, and the share of the given model's error on the
/// left-out wingbeats the procedure removes (NaN with too few wingbeats for an inner test).
fn nested_cross_validation(
    search: &subsets::Search,
    system: &System,
    forced: &[usize],
    terms: &[Term],
) -> (Vec<OuterFold>, f64) {
    let beats = system.beats();
    if beats <= MIN_HELD_OUT_WINGBEATS {
        return (Vec::new(), f64::NAN);
    }
    // per fold: its choice, that model's error on the left-out wingbeat, the given model's there
    let folds: Vec<(OuterFold, f64)> = (0..beats)
        .map(|o| {
            let mut active = vec![true; beats];
            active[o] = false;
            let inner = search.run(&active);
            let chosen = &inner.models[inner.chosen].set;
            let set: Vec<usize> = forced.iter().chain(chosen).copied().collect();
            let mask: Vec<f64> = active.iter().map(|&a| f64::from(u8::from(a))).collect();
            let err = system.error(&set, &system.solve(&set, &mask), o);
            let base = system.error(forced, &system.solve(forced, &mask), o);
            let fold = OuterFold {
                wingbeat: o,
                terms: chosen.iter().map(|&j| terms[j].clone()).collect(),
                error: err / base.max(f64::MIN_POSITIVE),
            };
            (fold, base)
        })
        .collect();
    let left: f64 = folds.iter().map(|(f, base)| f.error * base).sum();
    let given: f64 = folds.iter().map(|(_, base)| base).sum();
    let nested_explained = 1.0 - left / given.max(f64::MIN_POSITIVE);
    let outer_folds = folds.into_iter().map(|(f, _)| f).collect();
    (outer_folds, nested_explained)
}

/// The chosen model's free terms in order of what each removes from the others (the held-out
/// error the chosen model gains without it): the verdict names the largest first.
fn by_contribution(out: &subsets::Outcome) -> Vec<usize> {
    let chosen = &out.models[out.chosen];
    let mut ranked: Vec<(usize, f64)> = chosen
        .set
        .iter()
        .enumerate()
        .map(|(k, &j)| {
            let mut without = chosen.set.clone();
            without.remove(k);
            let loss = out
                .models
                .iter()
                .find(|m| m.set == without)
                .map_or(0.0, |m| m.total() - chosen.total());
            (j, loss)
        })
        .collect();
    ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
    ranked.into_iter().map(|(j, _)| j).collect()
}

/// The confounded pairs of [`subsets::confounded_pairs`] as reported: each with how much worse
/// the partner's model is held out and where the two fitted forces differ most.
fn confounded_terms(
    system: &System,
    out: &subsets::Outcome,
    terms: &[Term],
    b: &Baseline,
    directions: &[&[f64]],
    forced: &[usize],
) -> Vec<Confounded> {
    let chosen = &out.models[out.chosen];
    let given = out.models[0].total().max(f64::MIN_POSITIVE);
    let all = vec![1.0; system.beats()];
    let mut found = Vec::new();
    for (j, k, model, cosine) in subsets::confounded_pairs(system, out) {
        let m = &out.models[model];
        let fitted = |set: &[usize], term: usize| -> Vec<f64> {
            let full: Vec<usize> = forced.iter().chain(set).copied().collect();
            let coef = system.solve(&full, &all);
            let a = full
                .iter()
                .position(|&x| x == term)
                .map_or(0.0, |p| coef[p]);
            directions[term].iter().map(|d| a * d).collect()
        };
        let (u, v) = (fitted(&chosen.set, j), fitted(&m.set, k));
        found.push(Confounded {
            chosen: terms[j].clone(),
            alternative: terms[k].clone(),
            cosine,
            worse: (m.total() - chosen.total()) / given,
            separation: separation(b, &u, &v, &terms[j], &terms[k]),
        });
    }
    found
}

/// Where two fitted forces `u` and `v` (weighted, channels end to end) differ most: the channel
/// and stroke window holding the largest share of their difference's power, in words.
fn separation(b: &Baseline, u: &[f64], v: &[f64], a: &Term, c: &Term) -> String {
    let n = b.times.len().max(1);
    let mut power: Vec<((usize, &str), f64)> = Vec::new();
    let mut total = 0.0;
    for (row, (x, y)) in u.iter().zip(v).enumerate() {
        let key = (
            row / n,
            b.sample_windows.get(row % n).copied().unwrap_or("outside"),
        );
        let p = (x - y) * (x - y);
        total += p;
        match power.iter_mut().find(|(k, _)| *k == key) {
            Some((_, q)) => *q += p,
            None => power.push((key, p)),
        }
    }
    let ((channel, window), p) = power
        .into_iter()
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap_or(((0, "outside"), 0.0));
    let channel = b
        .prepared
        .channels
        .get(channel)
        .cloned()
        .unwrap_or_default();
    let mass = |t: &Term| matches!(t, Term::Calibration { parameter } if *parameter == CalibrationParameter::WingMass);
    let weigh = if mass(a) || mass(c) {
        "weighing the wing, or "
    } else {
        ""
    };
    format!(
        "their fitted forces differ most in {channel} during the {window} ({:.0} % of the \
         difference): {weigh}a record where that part is larger, or a second record of the rig at \
         another flow speed or stroke diagnosed with this one, would tell them apart",
        100.0 * p / total.max(f64::MIN_POSITIVE)
    )
}
