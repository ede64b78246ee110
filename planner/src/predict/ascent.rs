//! Ascent at a constant rate up to a burst altitude, drifting with the wind.

use super::{Stage, State, Velocity};
use crate::wind::WindField;

pub const NAME: &str = "ascent";

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantAscent {
    pub rate_mps: f64,
    pub burst_alt_m: f64,
}

impl Stage for ConstantAscent {
    fn name(&self) -> &'static str {
        NAME
    }

    fn velocity(&self, s: &State, wind: &dyn WindField) -> Velocity {
        let w = wind.wind_at(s.t_s, s.lat_deg, s.lon_deg, s.alt_m);
        Velocity {
            east_mps: w.east_mps,
            north_mps: w.north_mps,
            up_mps: self.rate_mps,
        }
    }

    fn end_alt_m(&self) -> Option<f64> {
        Some(self.burst_alt_m)
    }

    fn is_done(&self, s: &State) -> bool {
        s.alt_m >= self.burst_alt_m
    }

    /// Tawhiri's step: the velocity is the wind's, piecewise smooth over hundreds of metres.
    fn step_s(&self) -> f64 {
        60.0
    }
}
