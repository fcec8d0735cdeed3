//! Screening a measurement for values no instrument records: cells that are not finite
//! (`nan`, `inf`, or a number that overflows once converted to SI), values beyond any physical
//! range of their quantity, and values far outside their channel's own range (a robust z-score).
//! A wrongly typed exponent (`1e308` for `1e-3`) or a logger's error code is caught here, by file,
//! row and column, before it reaches a fit or a filter and turns a table into `inf` and `NaN`.
//!
//! The robust z-score of a value `v` of a channel is `|v - median| / s`, with the channel's spread
//! `s = (q95 - q05) / 3.29` from its 5th and 95th percentiles (for normally distributed values `s`
//! is the standard deviation, since the 90 % interval of a normal distribution is `+-1.645 s`;
//! percentiles rather than the standard deviation, so that the bad values themselves do not widen
//! it: up to 5 % of the rows may be bad on each side; e.g. Hampel, J. Am. Stat. Assoc. 69:383,
//! 1974, on the breakdown point of such estimates). A sine wave reaches `z = 1.67`; the default
//! limit [`DEFAULT_OUTLIER_Z`] is twelve times that, so only a value no waveform of the channel
//! could hold is caught (a sidecar can set another).

use super::Series;
use super::units::{Quantity, expected_quantity};

/// The robust z-score above which a value is called far outside its channel's range.
pub const DEFAULT_OUTLIER_Z: f64 = 20.0;

/// What is wrong with a value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Defect {
    /// Not a finite number (as written, or once converted to SI units).
    NonFinite,
    /// Beyond any physical value of its quantity ([`physical_limit`]).
    Unphysical {
        /// The limit, SI.
        limit: f64,
    },
    /// Far outside the channel's own range.
    Outlier {
        /// Its robust z-score.
        z: f64,
        /// The channel's median, SI.
        median: f64,
        /// The channel's robust spread, SI.
        spread: f64,
    },
}

/// One bad value of a measurement file.
#[derive(Debug, Clone, PartialEq)]
pub struct BadValue {
    /// 1-based line of the file (the header is line 1).
    pub row: usize,
    /// Column name.
    pub column: String,
    /// The value, SI.
    pub value: f64,
    /// What is wrong.
    pub defect: Defect,
}

impl BadValue {
    /// What is wrong, in words (with the unit of the SI value).
    pub fn describe(&self) -> String {
        let unit = expected_quantity(&self.column).map_or("", si_unit);
        match self.defect {
            Defect::NonFinite => "not a finite number (after conversion to SI units)".into(),
            Defect::Unphysical { limit } => format!(
                "{:e} {unit} is beyond any physical value of the channel (|value| <= {limit:e} {unit})",
                self.value
            ),
            Defect::Outlier { z, median, spread } => format!(
                "{:e} {unit} is far outside the channel's range: robust z-score {z:.3e} (median {median:.4e} {unit}, spread {spread:.3e} {unit}); expected at most the sidecar's outlier_z",
                self.value
            ),
        }
    }
}

/// The SI unit of a quantity, for messages.
fn si_unit(q: Quantity) -> &'static str {
    match q {
        Quantity::Time => "s",
        Quantity::Angle => "rad",
        Quantity::Length => "m",
        Quantity::Force => "N",
        Quantity::Moment => "N m",
        Quantity::Pressure => "Pa",
    }
}

/// The largest magnitude of a quantity any flapping-flight rig records, SI: angles of ten turns,
/// lengths of 100 km, forces of 1 MN, moments of 1 MN m, pressures of 100 MPa (each orders of
/// magnitude beyond an insect, a bird or a vehicle; the scene's own limits are of the same kind).
pub fn physical_limit(q: Quantity) -> f64 {
    match q {
        Quantity::Time => f64::INFINITY,
        Quantity::Angle => 20.0 * std::f64::consts::PI,
        Quantity::Length => 1e5,
        Quantity::Force => 1e6,
        Quantity::Moment => 1e6,
        Quantity::Pressure => 1e8,
    }
}

/// The `p`-quantile of sorted values (linear between order statistics).
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let x = p * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x.fract());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + f * (sorted[j] - sorted[i])
}

/// Every bad value of the series' channels (not its time column, which the reader checks), in
/// file order; `outlier_z` is the robust z-score limit.
pub fn screen(series: &Series, outlier_z: f64) -> Vec<BadValue> {
    let mut bad = Vec::new();
    for c in &series.channels {
        let limit = expected_quantity(&c.name).map_or(f64::INFINITY, physical_limit);
        let mut sorted: Vec<f64> = c
            .values
            .iter()
            .copied()
            .filter(|v| v.is_finite() && v.abs() <= limit)
            .collect();
        sorted.sort_by(f64::total_cmp);
        let centre = (!sorted.is_empty()).then(|| {
            let median = quantile(&sorted, 0.5);
            let spread = (quantile(&sorted, 0.95) - quantile(&sorted, 0.05)) / 3.29;
            (median, spread)
        });
        for (k, &v) in c.values.iter().enumerate() {
            let defect = if !v.is_finite() {
                Some(Defect::NonFinite)
            } else if v.abs() > limit {
                Some(Defect::Unphysical { limit })
            } else {
                centre.and_then(|(median, spread)| {
                    let z = (v - median).abs() / spread;
                    // a channel constant over 90 % of its rows has no spread to judge by
                    (spread > 0.0 && z > outlier_z).then_some(Defect::Outlier { z, median, spread })
                })
            };
            if let Some(defect) = defect {
                bad.push(BadValue {
                    row: series.rows[k],
                    column: c.name.clone(),
                    value: v,
                    defect,
                });
            }
        }
    }
    bad.sort_by_key(|b| b.row);
    bad
}
