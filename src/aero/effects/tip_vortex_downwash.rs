//! Downwash of the tip-vortex wakes (seed 000, section 4): the trailing vortices that leave the
//! strip edges and tips continuously (a superposition of horseshoe vortices as in Prandtl's
//! lifting line, time-varying because the wing flaps) induce downwash on the wing. Off, only
//! spanwise vorticity acts: 2-D strips. Hook: the vortex method's induced velocities.

use super::{Effect, ModelConfig};

/// The effect.
pub struct TipVortexDownwash;

impl Effect for TipVortexDownwash {
    fn name(&self) -> &'static str {
        "tip_vortex_downwash"
    }
    fn description(&self) -> &'static str {
        "trailing (tip) vortices of rings and wakes induce downwash: 3-D strips (Senda et al., seed 000 section 4)"
    }
    fn default_on(&self) -> bool {
        true
    }
    fn configure(&self, config: &mut ModelConfig, on: bool, _params: &[f64]) {
        if let Some(v) = config.vortex.as_mut() {
            v.trailing_legs = on;
        }
    }
}
