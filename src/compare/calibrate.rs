//! The parameters of `[calibrate]` (`crate::measure::spec::CalibrationParameter`) set in the
//! prepared scene and in the reading of its run: what the diagnosis varies when it asks
//! whether a residual is a calibration rather than a missing mechanism.

use super::{CompareError, Reading};
use crate::aero::{AeroModel, StripModel};
use crate::dynamics::winged::coordinate;
use crate::measure::spec::{CalibrationParameter, Measurement};
use crate::scene::Scene;

fn not_here(parameter: CalibrationParameter, why: String) -> CompareError {
    CompareError::Calibration {
        parameter: parameter.name(),
        why,
    }
}

/// The simple method's coefficients of `scene`, or why it has none.
fn simple_method(
    scene: &mut Scene,
    parameter: CalibrationParameter,
) -> Result<&mut crate::aero::simple::SimpleMethod, CompareError> {
    let name = scene.aero.name();
    match &mut scene.aero {
        AeroModel::Strips(StripModel::Simple(s)) => Ok(s),
        _ => Err(not_here(
            parameter,
            format!(
                "the scene's aerodynamic model is `{name}`, which has no such coefficient (only `simple` has)"
            ),
        )),
    }
}

/// The value `parameter` has in the prepared scene and the measurement (SI): the nominal
/// value a calibration starts from (0 for the offsets).
pub fn nominal(
    parameter: CalibrationParameter,
    scene: &Scene,
    m: &Measurement,
) -> Result<f64, CompareError> {
    let mut s = scene.clone();
    Ok(match parameter {
        CalibrationParameter::NormalForceCoefficient => simple_method(&mut s, parameter)?.c_n,
        CalibrationParameter::ChordwiseRatio => simple_method(&mut s, parameter)?.k,
        CalibrationParameter::WingMass => scene.wing.mass_kg,
        CalibrationParameter::ThoraxOffset
        | CalibrationParameter::FeatheringOffset
        | CalibrationParameter::TimeOffset => 0.0,
        CalibrationParameter::MomentReferenceX => m.rig.moment_reference.map_or(0.0, |r| r[0]),
        CalibrationParameter::MomentReferenceZ => m.rig.moment_reference.map_or(0.0, |r| r[1]),
        CalibrationParameter::BalanceResonance => m
            .instrument
            .balance_hz
            .ok_or_else(|| not_here(parameter, "the measurement names no balance".into()))?,
        CalibrationParameter::BalanceDamping => m.instrument.balance_damping,
    })
}

/// The prepared scene and the measurement's reading with `values` set (SI; offsets added to
/// the fitted angles, the others replacing the nominal values).
pub fn calibrated(
    scene: &Scene,
    m: &Measurement,
    values: &[(CalibrationParameter, f64)],
) -> Result<(Scene, Reading), CompareError> {
    let mut s = scene.clone();
    let mut reading = Reading::of(m);
    for &(parameter, v) in values {
        match parameter {
            CalibrationParameter::NormalForceCoefficient => {
                simple_method(&mut s, parameter)?.c_n = v
            }
            CalibrationParameter::ChordwiseRatio => simple_method(&mut s, parameter)?.k = v,
            CalibrationParameter::WingMass => s.wing.mass_kg = v,
            CalibrationParameter::ThoraxOffset => s.motions[coordinate::THETA_T].add_offset(v),
            CalibrationParameter::FeatheringOffset => s.motions[coordinate::THETA].add_offset(v),
            CalibrationParameter::BalanceResonance => {
                if reading.instrument.balance_hz.is_none() {
                    return Err(not_here(
                        parameter,
                        "the measurement names no balance".into(),
                    ));
                }
                reading.instrument.balance_hz = Some(v)
            }
            CalibrationParameter::BalanceDamping => reading.instrument.balance_damping = v,
            CalibrationParameter::TimeOffset => reading.time_offset = v,
            CalibrationParameter::MomentReferenceX => {
                let [_, z] = reading.moment_reference.unwrap_or([0.0; 2]);
                reading.moment_reference = Some([v, z]);
            }
            CalibrationParameter::MomentReferenceZ => {
                let [x, _] = reading.moment_reference.unwrap_or([0.0; 2]);
                reading.moment_reference = Some([x, v]);
            }
        }
    }
    Ok((s, reading))
}
