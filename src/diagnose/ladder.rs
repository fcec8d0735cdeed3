//! The ladders. The selection's ladder ([`selection_ladder`], in every diagnosis): the chosen
//! model run one term at a time, the calibration first, one run a rung, its last rung's floor
//! drawn again at the chosen model. The diagnosing ladder ([`ladder_from`], `compare
//! --ladder`): the diagnosis's best significant effect added to the model (at its fitted
//! parameters), the new model's baseline computed (its one run through the instrument and its
//! kinematics floor) and diagnosed again, until no candidate is significant. Each of its rungs'
//! diagnoses fits the sidecar's `[calibrate]` parameters afresh, and the rung reports its errors
//! both as run and so calibrated (the calibration is not carried into the next rung's scene:
//! offsets and the clock belong to the measurement's reading, not to a scene).

use super::joint::Term;
use super::signature::with_effect;
use super::{
    Candidate, Diagnosis, FloorAssessment, FloorSubject, ResidualProfile, diagnose_baseline,
};
use crate::compare::{Baseline, CompareError, baseline};
use crate::measure::spec::CalibrationParameter;
use crate::measure::spec::Measurement;
use crate::scene::Scene;
use serde::Serialize;

/// One rung of the error ladder.
#[derive(Debug, Clone, Serialize)]
pub struct Rung {
    /// The effect added at this rung (`None` for the model as given).
    pub added: Option<String>,
    /// Its parameters as added (the amplitude folded into a `coefficient` where there is one).
    pub parameters: Vec<(String, f64)>,
    /// Normalised RMS error of each channel after it.
    pub errors: Vec<(String, f64)>,
    /// The floor of each channel's error at this rung: the fitted kinematics' and the force
    /// noise's together ([`crate::compare::Baseline::floor`]).
    pub floor: Vec<f64>,
    /// Each channel's error once the sidecar's `[calibrate]` parameters are fitted to this
    /// rung's model (its diagnosis's [`super::Diagnosis::calibrated_errors`]); `None` where
    /// nothing was calibrated.
    pub calibrated_errors: Option<Vec<(String, f64)>>,
}

impl Rung {
    fn of(b: &Baseline, added: Option<String>, parameters: Vec<(String, f64)>) -> Self {
        Rung {
            added,
            parameters,
            errors: b.normalized_errors(),
            floor: b.floor.clone(),
            calibrated_errors: None,
        }
    }
}

/// `scene` with `candidate`'s effect added at its fitted parameters and at `amplitude` times
/// its signature: the amplitude applied through the parameter the force is proportional to
/// (an effect without one is added at its fitted parameters, the amplitude left out). Also the
/// parameters as added.
fn with_fitted_effect(
    scene: &Scene,
    candidate: &Candidate,
    amplitude: f64,
) -> (Scene, Vec<(String, f64)>) {
    let mut params: Vec<f64> = candidate.parameters.iter().map(|p| p.1).collect();
    let strength = crate::aero::effects::find(&candidate.effect).and_then(|e| e.linear_strength());
    if let Some(i) = (candidate.parameters.iter()).position(|p| Some(p.0.as_str()) == strength) {
        params[i] *= amplitude;
    }
    let added = (candidate.parameters.iter().zip(&params))
        .map(|(p, v)| (p.0.clone(), *v))
        .collect();
    (with_effect(scene, &candidate.effect, &params), added)
}

/// The selection's ladder: the model as given, then the chosen calibration (where one was
/// taken, all its parameters in one rung), then the chosen effects added one at a time in the
/// order the verdict names them, each at its fitted parameters and its amplitude in the joint
/// fit. Each rung is one run of the model through the instrument on the given model's fitted
/// kinematics, not a new diagnosis as [`ladder_from`]'s rungs are: so it shows what the chosen
/// model does when run, where the selection's errors are a linear fit. The rungs keep the given
/// model's floor, except the last (the chosen model), whose floor is drawn again at it
/// ([`Baseline::floor_redrawn`]).
pub fn selection_ladder(
    first: &Baseline,
    m: &Measurement,
    d: &Diagnosis,
) -> Result<Vec<Rung>, CompareError> {
    Ok(selection_ladder_and_model(first, m, d)?.0)
}

/// [`selection_ladder`] and the chosen model's baseline (`None` when nothing was chosen).
fn selection_ladder_and_model(
    first: &Baseline,
    m: &Measurement,
    d: &Diagnosis,
) -> Result<(Vec<Rung>, Option<Baseline>), CompareError> {
    let mut rungs = vec![Rung::of(first, None, Vec::new())];
    let calibration: Vec<(CalibrationParameter, f64)> = (d.verdict.calibration.iter())
        .map(|c| (c.parameter, c.value / c.parameter.unit_per_si()))
        .collect();
    let mut current = first.prepared.scene.clone();
    let mut last: Option<Baseline> = None;
    if !calibration.is_empty() {
        let b = first.recalibrated(&current, m, &calibration)?;
        let names: Vec<&str> = calibration.iter().map(|c| c.0.name()).collect();
        let values = calibration
            .iter()
            .map(|c| (c.0.name().to_string(), c.1))
            .collect();
        rungs.push(Rung::of(
            &b,
            Some(format!("calibration of {}", names.join(", "))),
            values,
        ));
    }
    for selected in d.selection.effects() {
        let Term::Effect { effect } = &selected.term else {
            continue;
        };
        let Some(candidate) = d.candidates.iter().find(|c| &c.effect == effect) else {
            continue;
        };
        let (next, parameters) = with_fitted_effect(&current, candidate, selected.value);
        current = next;
        last = Some(first.recalibrated(&current, m, &calibration)?);
        if let Some(b) = &last {
            rungs.push(Rung::of(b, Some(effect.clone()), parameters));
        }
    }
    // the chosen model's own floor: its kinematics floor drawn again (the effects change how
    // the model answers the kinematics' uncertainty)
    if let (Some(b), Some(rung)) = (&last, rungs.last_mut()) {
        rung.floor = b.floor_redrawn(m);
    }
    Ok((rungs, last))
}

/// Diagnoses the baseline `b` against `m` ([`diagnose_baseline`]) and runs the chosen model's
/// ladder ([`selection_ladder`]) into the diagnosis's `ladder`.
pub fn diagnose_with_ladder(b: &Baseline, m: &Measurement) -> Result<Diagnosis, CompareError> {
    let mut d = diagnose_baseline(b, m)?;
    let (ladder, chosen) = selection_ladder_and_model(b, m, &d)?;
    d.ladder = ladder;
    if let Some(chosen) = chosen {
        // each channel's residual over the wingbeat, as given and with the chosen terms run
        let (before, after) = (b.comparison(), chosen.comparison());
        d.residual_profiles = (before.channels.iter().zip(&after.channels))
            .map(|(x, y)| ResidualProfile {
                channel: x.channel.clone(),
                phase: x.profile.iter().map(|p| p.phase).collect(),
                before: x.profile.iter().map(|p| p.residual).collect(),
                after: y.profile.iter().map(|p| p.residual).collect(),
            })
            .collect();
    }
    if let (true, Some(top)) = (d.ladder.len() > 1, d.ladder.last()) {
        // the error the chosen terms leave judged against the chosen model's own floor
        let floor: Vec<(String, f64)> = (d.floor.iter().zip(&top.floor))
            .map(|((ch, _), f)| (ch.clone(), *f))
            .collect();
        d.verdict.floor =
            FloorAssessment::new(&d.selection.errors_after, FloorSubject::ErrorLeft, &floor);
        d.chosen_floor = Some(floor);
    }
    Ok(d)
}

/// The error ladder of `scene` against `m`, at most `max_rungs` effects added
/// ([`ladder_from`] on the scene's [`baseline`]).
pub fn ladder(scene: &Scene, m: &Measurement, max_rungs: usize) -> Result<Vec<Rung>, CompareError> {
    ladder_from(baseline(scene, m)?, scene, m, max_rungs)
}

/// The error ladder from the baseline `first` of `scene` (the comparison's, so the model as
/// given is not run again): each rung's baseline is computed once and serves both its errors
/// and its diagnosis.
pub fn ladder_from(
    first: Baseline,
    scene: &Scene,
    m: &Measurement,
    max_rungs: usize,
) -> Result<Vec<Rung>, CompareError> {
    let mut current = scene.clone();
    let mut base = first;
    let mut rungs = vec![Rung::of(&base, None, Vec::new())];
    for _ in 0..max_rungs {
        let d = diagnose_baseline(&base, m)?;
        if let Some(last) = rungs.last_mut() {
            last.calibrated_errors = d.calibrated_errors.clone();
        }
        let Some(best) = d.best() else {
            break;
        };
        let (next, parameters) = with_fitted_effect(&current, best, best.amplitude);
        current = next;
        base = baseline(&current, m)?;
        rungs.push(Rung::of(&base, Some(best.effect.clone()), parameters));
    }
    Ok(rungs)
}
