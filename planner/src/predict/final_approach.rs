//! Final approach (thesis App. B, C): below ~1000 ft the parafoil spirals at maximum
//! turn over the target, so on average it moves only with the wind while sinking.

use super::{Stage, State, Velocity};
use crate::canopy::density_speed_factor;
use crate::wind::WindField;

pub const NAME: &str = "final_approach";

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinalApproach {
    /// Sink rate in the spiral at sea level, m/s.
    pub sink_mps: f64,
    /// Ground altitude, m.
    pub end_alt_m: f64,
}

impl Stage for FinalApproach {
    fn name(&self) -> &'static str {
        NAME
    }

    fn velocity(&self, s: &State, wind: &dyn WindField) -> Velocity {
        let w = wind.wind_at(s.t_s, s.lat_deg, s.lon_deg, s.alt_m);
        Velocity {
            east_mps: w.east_mps,
            north_mps: w.north_mps,
            up_mps: -self.sink_mps * density_speed_factor(s.alt_m),
        }
    }

    fn end_alt_m(&self) -> Option<f64> {
        Some(self.end_alt_m)
    }

    fn is_done(&self, s: &State) -> bool {
        s.alt_m <= self.end_alt_m
    }

    fn step_s(&self) -> f64 {
        10.0
    }
}
