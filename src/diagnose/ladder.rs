//! The ladder stage: the diagnosis's best significant effect added to the model (at its fitted
//! parameters), the new model's baseline computed (its one run through the instrument and its
//! kinematics floor) and diagnosed again, until no candidate is significant. Each rung's
//! diagnosis fits the sidecar's `[calibrate]` parameters afresh, and the rung reports its errors
//! both as run and so calibrated (the calibration is not carried into the next rung's scene:
//! offsets and the clock belong to the measurement's reading, not to a scene).

use super::diagnose_baseline;
use super::signature::with_effect;
use crate::compare::{Baseline, CompareError, baseline};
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
        // the fitted amplitude scales the effect's signature: applied through the parameter
        // the force is proportional to (an effect without one is added at its fitted
        // parameters, the amplitude left out)
        let mut params: Vec<f64> = best.parameters.iter().map(|p| p.1).collect();
        let strength = crate::aero::effects::find(&best.effect).and_then(|e| e.linear_strength());
        if let Some(i) = best
            .parameters
            .iter()
            .position(|p| Some(p.0.as_str()) == strength)
        {
            params[i] *= best.amplitude;
        }
        current = with_effect(&current, &best.effect, &params);
        let parameters = best
            .parameters
            .iter()
            .zip(&params)
            .map(|(p, v)| (p.0.clone(), *v))
            .collect();
        base = baseline(&current, m)?;
        rungs.push(Rung::of(&base, Some(best.effect.clone()), parameters));
    }
    Ok(rungs)
}
