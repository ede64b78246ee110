//! US Standard Atmosphere 1976, 0–86 km geometric (the lower seven layers).
//!
//! Temperatures are molecular-scale temperatures; below 80 km they equal the kinetic
//! temperature, and above it the two differ by less than 0.05 %, well inside what
//! balloon work needs, so the molecular-weight correction is not applied.

use thiserror::Error;

/// Standard gravity, m/s² (the 1976 standard's g0).
pub const G0_MPS2: f64 = 9.80665;
/// Effective Earth radius used to convert geometric to geopotential altitude, m.
pub const EARTH_RADIUS_M: f64 = 6_356_766.0;
/// Universal gas constant as defined by the 1976 standard, J/(kmol·K).
const R_STAR: f64 = 8_314.32;
/// Mean molecular weight of sea-level air, kg/kmol.
const M0: f64 = 28.9644;
/// Specific gas constant of air, J/(kg·K).
pub const R_AIR: f64 = R_STAR / M0;
/// Ratio of specific heats of air.
const GAMMA: f64 = 1.40;
/// g0·M0/R*, K/m: the exponent scale of the hydrostatic equation.
const GMR: f64 = G0_MPS2 * M0 / R_STAR;

/// Top of the model, geometric metres (86 km ≈ 84.852 km geopotential).
pub const MAX_GEOMETRIC_ALT_M: f64 = 86_000.0;
/// Lowest altitude accepted: the 1976 tables start at −5 km.
pub const MIN_GEOMETRIC_ALT_M: f64 = -5_000.0;

/// One layer: base geopotential altitude (m), lapse rate (K/m), base temperature (K),
/// base pressure (Pa). Base temperatures and pressures are the standard's tabulated ones.
struct Layer {
    base_h_m: f64,
    lapse_k_per_m: f64,
    base_t_k: f64,
    base_p_pa: f64,
}

const LAYERS: [Layer; 7] = [
    Layer {
        base_h_m: 0.0,
        lapse_k_per_m: -0.0065,
        base_t_k: 288.15,
        base_p_pa: 101_325.0,
    },
    Layer {
        base_h_m: 11_000.0,
        lapse_k_per_m: 0.0,
        base_t_k: 216.65,
        base_p_pa: 22_632.06,
    },
    Layer {
        base_h_m: 20_000.0,
        lapse_k_per_m: 0.0010,
        base_t_k: 216.65,
        base_p_pa: 5_474.889,
    },
    Layer {
        base_h_m: 32_000.0,
        lapse_k_per_m: 0.0028,
        base_t_k: 228.65,
        base_p_pa: 868.0187,
    },
    Layer {
        base_h_m: 47_000.0,
        lapse_k_per_m: 0.0,
        base_t_k: 270.65,
        base_p_pa: 110.9063,
    },
    Layer {
        base_h_m: 51_000.0,
        lapse_k_per_m: -0.0028,
        base_t_k: 270.65,
        base_p_pa: 66.93887,
    },
    Layer {
        base_h_m: 71_000.0,
        lapse_k_per_m: -0.0020,
        base_t_k: 214.65,
        base_p_pa: 3.956420,
    },
];

/// The state of the air at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Air {
    pub temperature_k: f64,
    pub pressure_pa: f64,
    pub density_kg_m3: f64,
    pub speed_of_sound_mps: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum AtmosphereError {
    #[error("altitude {alt_m} m is outside the US Standard Atmosphere 1976 model (−5 km to 86 km geometric)")]
    OutOfRange { alt_m: f64 },
}

/// Geopotential altitude (m) of a geometric altitude (m).
pub fn geopotential_m(geometric_m: f64) -> f64 {
    EARTH_RADIUS_M * geometric_m / (EARTH_RADIUS_M + geometric_m)
}

/// Geometric altitude (m) of a geopotential altitude (m).
pub fn geometric_m(geopotential_m: f64) -> f64 {
    EARTH_RADIUS_M * geopotential_m / (EARTH_RADIUS_M - geopotential_m)
}

/// The air at a geometric altitude above mean sea level (what GPS reports).
pub fn at_geometric(alt_m: f64) -> Result<Air, AtmosphereError> {
    if !(MIN_GEOMETRIC_ALT_M..=MAX_GEOMETRIC_ALT_M).contains(&alt_m) {
        return Err(AtmosphereError::OutOfRange { alt_m });
    }
    Ok(air_at_geopotential(geopotential_m(alt_m)))
}

/// The air at a geopotential altitude (the altitude the 1976 tables are indexed by).
pub fn at_geopotential(h_m: f64) -> Result<Air, AtmosphereError> {
    if !(geopotential_m(MIN_GEOMETRIC_ALT_M)..=geopotential_m(MAX_GEOMETRIC_ALT_M)).contains(&h_m) {
        return Err(AtmosphereError::OutOfRange {
            alt_m: geometric_m(h_m),
        });
    }
    Ok(air_at_geopotential(h_m))
}

/// Density at a geometric altitude, clamped to the model's range: for integrators that
/// may step a little past the top or below sea level and must not fail there.
pub fn density_clamped_kg_m3(alt_m: f64) -> f64 {
    let z = alt_m.clamp(MIN_GEOMETRIC_ALT_M, MAX_GEOMETRIC_ALT_M);
    air_at_geopotential(geopotential_m(z)).density_kg_m3
}

fn air_at_geopotential(h_m: f64) -> Air {
    // The layer whose base is the highest one at or below h (the first layer extends down to −5 km).
    let layer = LAYERS
        .iter()
        .rev()
        .find(|l| h_m >= l.base_h_m)
        .unwrap_or(&LAYERS[0]);
    let dh = h_m - layer.base_h_m;
    let temperature_k = layer.base_t_k + layer.lapse_k_per_m * dh;
    let pressure_pa = if layer.lapse_k_per_m == 0.0 {
        layer.base_p_pa * (-GMR * dh / layer.base_t_k).exp()
    } else {
        layer.base_p_pa * (layer.base_t_k / temperature_k).powf(GMR / layer.lapse_k_per_m)
    };
    Air {
        temperature_k,
        pressure_pa,
        density_kg_m3: pressure_pa / (R_AIR * temperature_k),
        speed_of_sound_mps: (GAMMA * R_AIR * temperature_k).sqrt(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn sea_level_is_the_standard_day() {
        let air = at_geometric(0.0).unwrap();
        assert_eq!(air.temperature_k, 288.15);
        assert_eq!(air.pressure_pa, 101_325.0);
        assert!(rel(air.density_kg_m3, 1.2250) < 1e-4);
        assert!(rel(air.speed_of_sound_mps, 340.294) < 1e-4);
    }

    #[test]
    fn tabulated_base_pressures_follow_from_the_hydrostatic_equation() {
        // Each layer's base pressure must equal the previous layer evaluated at its top.
        for pair in LAYERS.windows(2) {
            let computed = air_at_geopotential(pair[1].base_h_m - 1e-9).pressure_pa;
            assert!(
                rel(computed, pair[1].base_p_pa) < 2e-6,
                "{} vs {}",
                computed,
                pair[1].base_p_pa
            );
        }
    }

    #[test]
    fn geometric_and_geopotential_conversions_invert() {
        for z in [-5_000.0, 0.0, 11_019.0, 30_000.0, 86_000.0] {
            assert!((geometric_m(geopotential_m(z)) - z).abs() < 1e-6);
        }
        assert!((geopotential_m(86_000.0) - 84_852.0).abs() < 1.0);
    }

    #[test]
    fn outside_the_model_is_an_error_not_a_number() {
        assert!(at_geometric(86_001.0).is_err());
        assert!(at_geometric(-5_001.0).is_err());
        assert!(at_geometric(f64::NAN).is_err());
        assert!(density_clamped_kg_m3(120_000.0) > 0.0);
    }
}
