//! Deployment altitude (thesis App. B): open the parafoil at the "equal point", the
//! highest altitude below which the wind stays slower than the canopy's airspeed all the
//! way down, so that from there on every layer can be crossed under control.

use thiserror::Error;

use crate::canopy::CanopyPerformance;
use crate::predict::State;
use crate::wind::WindField;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum DeployError {
    #[error("the wind at the ground ({wind_mps:.1} m/s) is already faster than the parafoil's airspeed ({airspeed_mps:.1} m/s): no altitude is controllable")]
    NoControllableLayer { wind_mps: f64, airspeed_mps: f64 },
}

/// Scans the wind column above `at` (its time and place; its altitude is ignored) upward from
/// `ground_alt_m` in `step_m` steps and returns the highest altitude up to `top_alt_m`
/// below which the wind is everywhere slower than the airspeed at that altitude; the
/// crossing between the last slower and first faster sample is located linearly.
pub fn automatic_deployment_alt_m(
    wind: &dyn WindField,
    at: &State,
    canopy: &CanopyPerformance,
    ground_alt_m: f64,
    top_alt_m: f64,
    step_m: f64,
) -> Result<f64, DeployError> {
    let (t_s, lat_deg, lon_deg) = (at.t_s, at.lat_deg, at.lon_deg);
    let margin =
        |z: f64| canopy.airspeed_at(z) - wind.wind_at(t_s, lat_deg, lon_deg, z).speed_mps();
    let m0 = margin(ground_alt_m);
    if m0 <= 0.0 {
        return Err(DeployError::NoControllableLayer {
            wind_mps: wind
                .wind_at(t_s, lat_deg, lon_deg, ground_alt_m)
                .speed_mps(),
            airspeed_mps: canopy.airspeed_at(ground_alt_m),
        });
    }
    let (mut z, mut m) = (ground_alt_m, m0);
    while z < top_alt_m {
        let z1 = (z + step_m).min(top_alt_m);
        let m1 = margin(z1);
        if m1 <= 0.0 {
            return Ok(z + (z1 - z) * m / (m - m1));
        }
        (z, m) = (z1, m1);
    }
    Ok(top_alt_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wind::{Wind, WindProfile};

    const AT: State = State {
        t_s: 0.0,
        lat_deg: 0.0,
        lon_deg: 0.0,
        alt_m: 0.0,
    };

    fn fixed(airspeed_mps: f64) -> CanopyPerformance {
        CanopyPerformance {
            airspeed_mps,
            sink_mps: 2.0,
            density_scaled: false,
        }
    }

    fn profile(levels: &[(f64, f64)]) -> WindProfile {
        WindProfile::new(
            levels
                .iter()
                .map(|&(z, s)| {
                    (
                        z,
                        Wind {
                            east_mps: s,
                            north_mps: 0.0,
                        },
                    )
                })
                .collect(),
        )
    }

    #[test]
    fn deploys_where_the_rising_wind_overtakes_the_airspeed() {
        // Wind 0 m/s at the ground rising linearly to 20 m/s at 10 km; 8 m/s airspeed: 4 km.
        let w = profile(&[(0.0, 0.0), (10_000.0, 20.0)]);
        let z = automatic_deployment_alt_m(&w, &AT, &fixed(8.0), 0.0, 30_000.0, 100.0).unwrap();
        assert!((z - 4_000.0).abs() < 1e-6, "{z}");
    }

    #[test]
    fn a_strong_layer_low_down_caps_the_deployment_below_it() {
        // A 12 m/s layer at 1.5 km under calm air above: only the air below it is controllable.
        let w = profile(&[
            (0.0, 2.0),
            (1_000.0, 2.0),
            (1_500.0, 12.0),
            (2_000.0, 2.0),
            (20_000.0, 2.0),
        ]);
        let z = automatic_deployment_alt_m(&w, &AT, &fixed(8.0), 0.0, 20_000.0, 50.0).unwrap();
        assert!((z - 1_300.0).abs() < 1e-6, "{z}");
    }

    #[test]
    fn calm_all_the_way_up_deploys_at_the_top() {
        let w = profile(&[(0.0, 1.0)]);
        let z = automatic_deployment_alt_m(&w, &AT, &fixed(8.0), 0.0, 9_000.0, 100.0).unwrap();
        assert_eq!(z, 9_000.0);
    }

    #[test]
    fn ground_wind_above_airspeed_is_an_error() {
        let w = profile(&[(0.0, 9.0)]);
        assert!(automatic_deployment_alt_m(&w, &AT, &fixed(8.0), 0.0, 9_000.0, 100.0).is_err());
    }
}
