//! Free fall (HALO) with the canopy packed: the payload falls at its drag-limited
//! terminal velocity `Vt = √(2mg / (ρ·A·Cd))` for the local density, drifting with the
//! wind. Terminal velocity is reached within seconds, so the quasi-steady fall is used.

use super::{Stage, State, Velocity};
use crate::atmosphere::{density_clamped_kg_m3, G0_MPS2};
use crate::wind::WindField;

pub const NAME: &str = "free_fall";

/// Terminal velocity, in whatever consistent units are given.
pub fn terminal_velocity(
    mass: f64,
    gravity: f64,
    density: f64,
    area: f64,
    drag_coefficient: f64,
) -> f64 {
    (2.0 * mass * gravity / (density * area * drag_coefficient)).sqrt()
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeFall {
    pub mass_kg: f64,
    pub drag_coefficient: f64,
    pub area_m2: f64,
    /// Altitude where the stage ends: the deployment altitude.
    pub end_alt_m: f64,
}

impl FreeFall {
    pub fn fall_rate_mps(&self, alt_m: f64) -> f64 {
        terminal_velocity(
            self.mass_kg,
            G0_MPS2,
            density_clamped_kg_m3(alt_m),
            self.area_m2,
            self.drag_coefficient,
        )
    }
}

impl Stage for FreeFall {
    fn name(&self) -> &'static str {
        NAME
    }

    fn velocity(&self, s: &State, wind: &dyn WindField) -> Velocity {
        let w = wind.wind_at(s.t_s, s.lat_deg, s.lon_deg, s.alt_m);
        Velocity {
            east_mps: w.east_mps,
            north_mps: w.north_mps,
            up_mps: -self.fall_rate_mps(s.alt_m),
        }
    }

    fn end_alt_m(&self) -> Option<f64> {
        Some(self.end_alt_m)
    }

    fn is_done(&self, s: &State) -> bool {
        s.alt_m <= self.end_alt_m
    }

    fn step_s(&self) -> f64 {
        5.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wind::units::M_PER_FT;

    const KG_PER_LB: f64 = 0.453_592_37;

    #[test]
    fn thesis_payload_falls_160_57_ft_per_s_at_its_sea_level_density() {
        // App. B: 12 lb, g = 32.18 ft/s², Cd 0.8, A = 0.5 ft², ρ = 0.074887 lb/ft³.
        let mass_kg = 12.0 * KG_PER_LB;
        let g = 32.18 * M_PER_FT;
        let rho = 0.074887 * KG_PER_LB / M_PER_FT.powi(3);
        let area = 0.5 * M_PER_FT * M_PER_FT;
        let vt_ft_s = terminal_velocity(mass_kg, g, rho, area, 0.8) / M_PER_FT;
        assert!((vt_ft_s - 160.57).abs() < 0.005, "{vt_ft_s}");
    }

    #[test]
    fn falls_faster_where_the_air_is_thinner() {
        let f = FreeFall {
            mass_kg: 5.0,
            drag_coefficient: 0.8,
            area_m2: 0.05,
            end_alt_m: 3000.0,
        };
        let (low, high) = (f.fall_rate_mps(1000.0), f.fall_rate_mps(25_000.0));
        let expected_ratio =
            (density_clamped_kg_m3(1000.0) / density_clamped_kg_m3(25_000.0)).sqrt();
        assert!((high / low - expected_ratio).abs() < 1e-12);
        assert!(high > 4.0 * low);
    }
}
