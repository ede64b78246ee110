//! Descent under a round parachute: a sea-level descent rate scaled by √(ρ0/ρ), drifting
//! with the wind (what the balloon predictors model).

use super::{Stage, State, Velocity};
use crate::canopy::density_speed_factor;
use crate::wind::WindField;

pub const NAME: &str = "parachute";

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parachute {
    pub sea_level_rate_mps: f64,
    pub end_alt_m: f64,
}

impl Parachute {
    pub fn descent_rate_mps(&self, alt_m: f64) -> f64 {
        self.sea_level_rate_mps * density_speed_factor(alt_m)
    }
}

impl Stage for Parachute {
    fn name(&self) -> &'static str {
        NAME
    }

    fn velocity(&self, s: &State, wind: &dyn WindField) -> Velocity {
        let w = wind.wind_at(s.t_s, s.lat_deg, s.lon_deg, s.alt_m);
        Velocity {
            east_mps: w.east_mps,
            north_mps: w.north_mps,
            up_mps: -self.descent_rate_mps(s.alt_m),
        }
    }

    fn end_alt_m(&self) -> Option<f64> {
        Some(self.end_alt_m)
    }

    fn is_done(&self, s: &State) -> bool {
        s.alt_m <= self.end_alt_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::atmosphere::density_clamped_kg_m3;

    #[test]
    fn descends_at_the_sea_level_rate_times_root_density_ratio() {
        let p = Parachute {
            sea_level_rate_mps: 5.0,
            end_alt_m: 0.0,
        };
        assert!((p.descent_rate_mps(0.0) - 5.0).abs() < 1e-9);
        let r = p.descent_rate_mps(20_000.0);
        assert!(
            (r - 5.0 * (density_clamped_kg_m3(0.0) / density_clamped_kg_m3(20_000.0)).sqrt()).abs()
                < 1e-5
        );
    }
}
