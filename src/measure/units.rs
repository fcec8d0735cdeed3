//! Units in measurement column headers (`lift [N]`, `beta [deg]`) and their conversion to SI.

/// The physical kind of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Time.
    Time,
    /// Angle.
    Angle,
    /// Length.
    Length,
    /// Force.
    Force,
    /// Moment.
    Moment,
    /// Pressure.
    Pressure,
}

/// One gram-force in newtons: a gram under standard gravity, 9.80665 m/s^2 (3rd CGPM, 1901).
pub const GRAM_FORCE_N: f64 = 9.80665e-3;

/// Scale factor to SI of a unit, and its quantity; `None` for an unknown unit.
/// Inches of water: 1 inAq = 248.84 Pa (at 4 deg C; NIST SP 811, B.8, 249.089 at 60 F is also in
/// use: flapsim takes the 4 deg C value, as the yeo2011 data's README does).
pub fn unit(unit: &str) -> Option<(Quantity, f64)> {
    use Quantity::*;
    Some(match unit.trim() {
        "s" => (Time, 1.0),
        "ms" => (Time, 1e-3),
        "deg" => (Angle, std::f64::consts::PI / 180.0),
        "rad" => (Angle, 1.0),
        "m" => (Length, 1.0),
        "mm" => (Length, 1e-3),
        "N" => (Force, 1.0),
        "mN" => (Force, 1e-3),
        "g" | "gf" => (Force, GRAM_FORCE_N),
        "N m" | "N*m" | "Nm" => (Moment, 1.0),
        "mN m" | "mN*m" | "mNm" => (Moment, 1e-3),
        "Pa" => (Pressure, 1.0),
        "kPa" => (Pressure, 1e3),
        "inAq" | "inH2O" => (Pressure, 248.84),
        _ => return None,
    })
}

/// The units flapsim reads, for messages.
pub const KNOWN: &str = "s, ms, deg, rad, m, mm, N, mN, g (gram-force), N m, mN m, Pa, kPa, inAq";

/// The quantity a channel name must carry: the generalized coordinates, the balance channels
/// and pressure ports `p_<name>`.
pub fn expected_quantity(name: &str) -> Option<Quantity> {
    use Quantity::*;
    Some(match name {
        "t" => Time,
        "x" | "z" => Length,
        "theta_t" | "theta_a" | "beta" | "eta" | "theta" => Angle,
        // thrust is -drag: the force along the flight direction, against the air's motion
        "lift" | "drag" | "thrust" => Force,
        "moment" => Moment,
        n if n.starts_with("p_") && n.len() > 2 => Pressure,
        _ => return None,
    })
}
