//! A wind profile in altitude layers, the form of the thesis's worked cases
//! (Ch. 3: one speed and direction per 1000 ft), with the Monte Carlo's bias applied.

use crate::wind::{Wind, WindField};

/// Metres per mph.
pub const MPH: f64 = 0.44704;
/// Metres per foot.
pub const FT: f64 = 0.3048;

/// Piecewise-constant wind: layer `i` spans `[i·thickness, (i+1)·thickness)` above
/// `base_alt_m`; below the first and above the last layer those layers hold.
#[derive(Debug, Clone, PartialEq)]
pub struct LayeredWind {
    pub base_alt_m: f64,
    pub thickness_m: f64,
    /// Per layer: the air's velocity (blowing TO), m/s.
    pub layers: Vec<Wind>,
}

impl LayeredWind {
    /// From speeds (m/s) and meteorological directions (degrees the wind blows FROM).
    pub fn from_speed_dir(
        base_alt_m: f64,
        thickness_m: f64,
        speeds_mps: &[f64],
        from_deg: &[f64],
    ) -> Self {
        let layers = speeds_mps
            .iter()
            .zip(from_deg)
            .map(|(&s, &d)| {
                let to = (d + 180.0).to_radians();
                Wind {
                    east_mps: s * to.sin(),
                    north_mps: s * to.cos(),
                }
            })
            .collect();
        Self {
            base_alt_m,
            thickness_m,
            layers,
        }
    }

    /// The thesis's worked 2D profile (Ch. 3.3; DOMAIN.md): 1000 ft layers from the
    /// ground up, speeds [8,15,20,25,40,60,55,45,30,18] mph, from
    /// [280,290,270,300,300,330,270,280,270,300]°.
    pub fn thesis_profile(ground_alt_m: f64) -> Self {
        let speeds = [8.0, 15.0, 20.0, 25.0, 40.0, 60.0, 55.0, 45.0, 30.0, 18.0].map(|s| s * MPH);
        let dirs = [
            280.0, 290.0, 270.0, 300.0, 300.0, 330.0, 270.0, 280.0, 270.0, 300.0,
        ];
        Self::from_speed_dir(ground_alt_m, 1000.0 * FT, &speeds, &dirs)
    }

    fn layer_at(&self, alt_m: f64) -> Wind {
        let i = ((alt_m - self.base_alt_m) / self.thickness_m).floor();
        let i = if i < 0.0 {
            0
        } else {
            (i as usize).min(self.layers.len().saturating_sub(1))
        };
        self.layers.get(i).copied().unwrap_or_default()
    }
}

impl WindField for LayeredWind {
    fn wind_at(&self, _t_s: f64, _lat_deg: f64, _lon_deg: f64, alt_m: f64) -> Wind {
        self.layer_at(alt_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_west_wind_blows_toward_the_east() {
        let w = LayeredWind::from_speed_dir(0.0, 100.0, &[10.0], &[270.0]);
        let v = w.wind_at(0.0, 0.0, 0.0, 50.0);
        assert!((v.east_mps - 10.0).abs() < 1e-12 && v.north_mps.abs() < 1e-12);
    }

    #[test]
    fn layers_are_chosen_by_altitude_and_the_ends_hold() {
        let w = LayeredWind::thesis_profile(0.0);
        let speed = |alt: f64| {
            let v = w.wind_at(0.0, 0.0, 0.0, alt);
            v.east_mps.hypot(v.north_mps) / MPH
        };
        assert!((speed(100.0) - 8.0).abs() < 1e-9);
        assert!((speed(5.5 * 1000.0 * FT) - 60.0).abs() < 1e-9);
        assert!((speed(20_000.0) - 18.0).abs() < 1e-9);
        assert!((speed(-10.0) - 8.0).abs() < 1e-9);
    }
}
