//! How a run is read against a measurement: its instrument, clock offset and moment reference.

use crate::measure::spec::{Instrument, Measurement};

/// How a run is read against the measurement: the instrument it goes through, the offset of
/// the force file's clock against the kinematics' and the point the moment is taken about (the
/// calibration of `[calibrate]` may change each without running the model again).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// The instrument.
    pub instrument: Instrument,
    /// How far the force file's clock runs ahead of the kinematics', s: the model at force
    /// time `t` is read at `t - time_offset`.
    pub time_offset: f64,
    /// The point the balance's moment is taken about, from the tether point (world x forward,
    /// z up), m: the sidecar's `[rig] moment_reference_m`, or a calibration of it.
    pub moment_reference: Option<[f64; 2]>,
}

impl Reading {
    /// The measurement's own instrument, the clocks taken as one.
    pub fn of(m: &Measurement) -> Self {
        Reading {
            instrument: m.instrument,
            time_offset: 0.0,
            moment_reference: m.rig.moment_reference,
        }
    }
}
