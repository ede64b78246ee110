//! How a parafoil or parachute flies at altitude: its speeds are quoted at sea level and
//! grow as 1/√ρ aloft, because lift and drag balance weight at a fixed dynamic pressure.

use std::sync::OnceLock;

use crate::atmosphere::{density_clamped_kg_m3, MAX_GEOMETRIC_ALT_M, MIN_GEOMETRIC_ALT_M};

/// Spacing of the tabulated speed factor, m: linear interpolation between 25 m nodes is
/// within 5·10⁻⁵ of the exact value, the worst case being where the lapse rate changes.
const FACTOR_STEP_M: f64 = 25.0;

/// √(ρ0/ρ): how much faster a fixed-dynamic-pressure speed is at `alt_m` than at sea
/// level, with ρ0 the model's own sea-level density (1.225 kg/m³). Tabulated once,
/// because the integrators ask for it thousands of times per prediction.
pub fn density_speed_factor(alt_m: f64) -> f64 {
    static TABLE: OnceLock<Vec<f64>> = OnceLock::new();
    let table = TABLE.get_or_init(|| {
        let n = ((MAX_GEOMETRIC_ALT_M - MIN_GEOMETRIC_ALT_M) / FACTOR_STEP_M).ceil() as usize + 1;
        (0..n)
            .map(|i| exact_density_speed_factor(MIN_GEOMETRIC_ALT_M + i as f64 * FACTOR_STEP_M))
            .collect()
    });
    let x = (alt_m.clamp(MIN_GEOMETRIC_ALT_M, MAX_GEOMETRIC_ALT_M) - MIN_GEOMETRIC_ALT_M)
        / FACTOR_STEP_M;
    let i = (x.floor() as usize).min(table.len() - 2);
    let f = x - i as f64;
    table[i] + (table[i + 1] - table[i]) * f
}

/// √(ρ0/ρ) straight from the atmosphere model.
pub fn exact_density_speed_factor(alt_m: f64) -> f64 {
    (density_clamped_kg_m3(0.0) / density_clamped_kg_m3(alt_m)).sqrt()
}

/// A gliding canopy's performance.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CanopyPerformance {
    /// True airspeed at sea level, m/s.
    pub airspeed_mps: f64,
    /// Sink rate at sea level, m/s (positive down).
    pub sink_mps: f64,
    /// Scale both speeds by √(ρ0/ρ) with altitude; off for the thesis's fixed-speed cases.
    #[serde(default = "yes")]
    pub density_scaled: bool,
}

fn yes() -> bool {
    true
}

impl CanopyPerformance {
    pub fn airspeed_at(&self, alt_m: f64) -> f64 {
        self.airspeed_mps * self.factor(alt_m)
    }

    pub fn sink_at(&self, alt_m: f64) -> f64 {
        self.sink_mps * self.factor(alt_m)
    }

    fn factor(&self, alt_m: f64) -> f64 {
        if self.density_scaled {
            density_speed_factor(alt_m)
        } else {
            1.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tabulated_factor_matches_the_atmosphere_model() {
        for k in 0..=3000 {
            let z = -4_990.0 + k as f64 * 30.3;
            let (t, e) = (density_speed_factor(z), exact_density_speed_factor(z));
            assert!((t - e).abs() < 5e-5 * e, "{z} m: {t} vs {e}");
        }
    }

    #[test]
    fn sea_level_speeds_are_the_quoted_ones() {
        let c = CanopyPerformance {
            airspeed_mps: 8.0,
            sink_mps: 2.0,
            density_scaled: true,
        };
        assert!((c.airspeed_at(0.0) - 8.0).abs() < 1e-9);
    }

    #[test]
    fn speeds_scale_with_inverse_root_density() {
        let c = CanopyPerformance {
            airspeed_mps: 8.0,
            sink_mps: 2.0,
            density_scaled: true,
        };
        let rho = density_clamped_kg_m3(10_000.0);
        assert!(
            (c.sink_at(10_000.0) - 2.0 * (density_clamped_kg_m3(0.0) / rho).sqrt()).abs() < 1e-5
        );
        // At 10 km the air is 0.4135 kg/m³, a third of sea level: speeds ×1.72.
        assert!((c.sink_at(10_000.0) / 2.0 - 1.721).abs() < 0.002);
    }
}
