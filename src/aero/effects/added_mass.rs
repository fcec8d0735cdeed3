//! Added mass of the strips: the air accelerated with the wing, `rho pi c^2 / 4` per unit span
//! against the normal acceleration (the `F_s q'' + tau_sv` term of seed 000 Eq. 1; formula and
//! sources in `crate::aero::added_mass`). Hook: the left-hand side of the dynamics.

use super::{Effect, ModelConfig};

/// The effect.
pub struct AddedMass;

impl Effect for AddedMass {
    fn name(&self) -> &'static str {
        "added_mass"
    }
    fn description(&self) -> &'static str {
        "fluid accelerated with each strip, rho pi c^2 / 4 per unit span (seed 000 Eq. 1)"
    }
    fn default_on(&self) -> bool {
        true
    }
    fn configure(&self, config: &mut ModelConfig, on: bool, _params: &[f64]) {
        config.added_mass = on;
    }
}
