//! Interaction of the right and left wings (seed 000, section 4): each wing's boundary condition
//! and loads count the other wing's bound vortices and wake. Off, each wing is solved as if alone
//! (the seed's starting point, where the drag disagreed most near the wings' closing).
//! Hook: the vortex method's induced velocities; no effect on strip models.

use super::{Effect, ModelConfig};

/// The effect.
pub struct WingInteraction;

impl Effect for WingInteraction {
    fn name(&self) -> &'static str {
        "wing_interaction"
    }
    fn description(&self) -> &'static str {
        "each wing's boundary condition sees the other wing and its wake (Senda et al., seed 000 section 4)"
    }
    fn default_on(&self) -> bool {
        true
    }
    fn configure(&self, config: &mut ModelConfig, on: bool, _params: &[f64]) {
        if let Some(v) = config.vortex.as_mut() {
            v.interaction = on;
        }
    }
}
