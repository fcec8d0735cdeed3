//! The sidecar's `[calibrate]` table: the scene and rig parameters the diagnosis may fit beside
//! the effects, with their bounds in SI.

/// A scene or rig parameter that the diagnosis may fit beside the effects (`[calibrate]`):
/// the model's own numbers that a rig rarely knows to better than a few per cent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum CalibrationParameter {
    /// The simple method's normal-force coefficient `C_n` (`aero.c_n`).
    NormalForceCoefficient,
    /// The simple method's ratio `k` of chordwise to normal force (`aero.k`).
    ChordwiseRatio,
    /// The mass of one wing (`wing.mass_kg`), kg.
    WingMass,
    /// A constant offset of the thorax angle (`thorax_offset_deg`; the tether's mount).
    ThoraxOffset,
    /// A constant offset of the feathering angle (`feathering_offset_deg`; the markers'
    /// reference line against the chord).
    FeatheringOffset,
    /// The balance's resonance (`instrument.balance_hz`), Hz.
    BalanceResonance,
    /// The balance's damping ratio (`instrument.balance_damping`).
    BalanceDamping,
    /// How far the force file's clock runs ahead of the kinematics' (`time_offset_s`), s: the
    /// model at force time `t` is read at `t - offset`.
    TimeOffset,
    /// The balance's moment reference point, forward of the tether point
    /// (`rig.moment_reference_x_m`), m: the sidecar's `[rig] moment_reference_m[0]` where it
    /// gives one, else 0. A convention of the balance, fitted when a rig does not know it.
    MomentReferenceX,
    /// The same, above the tether point (`rig.moment_reference_z_m`), m.
    MomentReferenceZ,
}

impl CalibrationParameter {
    /// Every parameter, in the order they are reported.
    pub const ALL: [CalibrationParameter; 10] = [
        CalibrationParameter::NormalForceCoefficient,
        CalibrationParameter::ChordwiseRatio,
        CalibrationParameter::WingMass,
        CalibrationParameter::ThoraxOffset,
        CalibrationParameter::FeatheringOffset,
        CalibrationParameter::BalanceResonance,
        CalibrationParameter::BalanceDamping,
        CalibrationParameter::TimeOffset,
        CalibrationParameter::MomentReferenceX,
        CalibrationParameter::MomentReferenceZ,
    ];

    /// Name as written in `[calibrate]` and reported.
    pub fn name(self) -> &'static str {
        match self {
            CalibrationParameter::NormalForceCoefficient => "aero.c_n",
            CalibrationParameter::ChordwiseRatio => "aero.k",
            CalibrationParameter::WingMass => "wing.mass_kg",
            CalibrationParameter::ThoraxOffset => "thorax_offset_deg",
            CalibrationParameter::FeatheringOffset => "feathering_offset_deg",
            CalibrationParameter::BalanceResonance => "instrument.balance_hz",
            CalibrationParameter::BalanceDamping => "instrument.balance_damping",
            CalibrationParameter::TimeOffset => "time_offset_s",
            CalibrationParameter::MomentReferenceX => "rig.moment_reference_x_m",
            CalibrationParameter::MomentReferenceZ => "rig.moment_reference_z_m",
        }
    }

    /// The file's unit over SI: degrees for the angle offsets, 1 otherwise (values are held in
    /// SI and written in the file's unit).
    pub fn unit_per_si(self) -> f64 {
        match self {
            CalibrationParameter::ThoraxOffset | CalibrationParameter::FeatheringOffset => {
                1.0_f64.to_degrees()
            }
            _ => 1.0,
        }
    }

    /// The range any bound must lie in, in the file's unit: what the quantity can physically
    /// be. `C_n` up to 5 (a flat plate normal to the flow has about 2: Hoerner, *Fluid-Dynamic
    /// Drag*, 1965, ch. 3, 1.98 for a 2-D plate); `k` within +-1 (the chordwise force no larger
    /// than the normal force); a wing's mass as a scene's masses (up to 1e3 kg); the angle
    /// offsets within +-90 deg; the balance's resonance up to 1e5 Hz and its damping ratio up to
    /// 10 (far past critical: no resonance left); a clock offset within +-1 s.
    pub fn physical_range(self) -> (f64, f64) {
        match self {
            CalibrationParameter::NormalForceCoefficient => (0.0, 5.0),
            CalibrationParameter::ChordwiseRatio => (-1.0, 1.0),
            CalibrationParameter::WingMass => (0.0, 1e3),
            CalibrationParameter::ThoraxOffset | CalibrationParameter::FeatheringOffset => {
                (-90.0, 90.0)
            }
            CalibrationParameter::BalanceResonance => (0.0, 1e5),
            CalibrationParameter::BalanceDamping => (0.0, 10.0),
            CalibrationParameter::TimeOffset => (-1.0, 1.0),
            CalibrationParameter::MomentReferenceX | CalibrationParameter::MomentReferenceZ => {
                (-1.0, 1.0)
            }
        }
    }

    /// Whether a new value needs the model run again (the instrument's and the clock's act on
    /// the run's output alone).
    pub fn needs_run(self) -> bool {
        !matches!(
            self,
            CalibrationParameter::BalanceResonance
                | CalibrationParameter::BalanceDamping
                | CalibrationParameter::TimeOffset
                | CalibrationParameter::MomentReferenceX
                | CalibrationParameter::MomentReferenceZ
        )
    }
}

/// One parameter of `[calibrate]` and its bounds, SI.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CalibrationBound {
    /// The parameter.
    pub parameter: CalibrationParameter,
    /// Smallest value, SI.
    pub min: f64,
    /// Largest value, SI.
    pub max: f64,
}

/// `[calibrate]`'s entries, nested tables flattened to dotted names.
pub(super) fn calibration_bounds(
    table: &toml::Table,
    (has_balance, has_moment): (bool, bool),
) -> Result<Vec<CalibrationBound>, String> {
    fn flatten(prefix: &str, t: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
        for (k, v) in t {
            let name = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(inner) => flatten(&name, inner, out),
                other => out.push((name, other.clone())),
            }
        }
    }
    let mut entries = Vec::new();
    flatten("", table, &mut entries);
    let known = || {
        CalibrationParameter::ALL
            .iter()
            .map(|p| p.name())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut out = Vec::new();
    for (name, value) in entries {
        let Some(parameter) = CalibrationParameter::ALL
            .into_iter()
            .find(|p| p.name() == name)
        else {
            return Err(format!(
                "calibrate.{name}: unknown parameter; expected one of {}",
                known()
            ));
        };
        let bounds: Option<Vec<f64>> = value.as_array().and_then(|a| {
            a.iter()
                .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
                .collect()
        });
        let (min, max) = match bounds.as_deref() {
            Some(&[lo, hi]) if lo.is_finite() && hi.is_finite() && lo < hi => (lo, hi),
            _ => {
                return Err(format!(
                    "calibrate.{name} = {value}; expected [min, max] with min < max"
                ));
            }
        };
        if matches!(
            parameter,
            CalibrationParameter::BalanceResonance | CalibrationParameter::BalanceDamping
        ) && !has_balance
        {
            return Err(format!(
                "calibrate.{name}: the sidecar names no balance (`[instrument] balance_hz`) to calibrate"
            ));
        }
        if matches!(
            parameter,
            CalibrationParameter::MomentReferenceX | CalibrationParameter::MomentReferenceZ
        ) && !has_moment
        {
            return Err(format!(
                "calibrate.{name}: the forces file has no `moment` column whose reference point could be fitted"
            ));
        }
        let positive_only = !matches!(
            parameter,
            CalibrationParameter::ThoraxOffset
                | CalibrationParameter::FeatheringOffset
                | CalibrationParameter::TimeOffset
                | CalibrationParameter::ChordwiseRatio
                | CalibrationParameter::MomentReferenceX
                | CalibrationParameter::MomentReferenceZ
        );
        if positive_only && min <= 0.0 {
            return Err(format!(
                "calibrate.{name} = [{min}, {max}]; expected positive bounds"
            ));
        }
        let (lo, hi) = parameter.physical_range();
        if min < lo || max > hi {
            return Err(format!(
                "calibrate.{name} = [{min}, {max}]; outside what the parameter can be: expected bounds within [{lo}, {hi}]"
            ));
        }
        let si = 1.0 / parameter.unit_per_si();
        out.push(CalibrationBound {
            parameter,
            min: min * si,
            max: max * si,
        });
    }
    Ok(out)
}
