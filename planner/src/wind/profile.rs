//! A wind that depends on altitude only: what soundings, tables, CSV files and
//! winds measured on an ascent all become.

use super::{Wind, WindField};

/// Winds at increasing altitudes; linear in components between levels and held
/// constant beyond the lowest and highest level.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WindProfile {
    alts_m: Vec<f64>,
    winds: Vec<Wind>,
}

impl WindProfile {
    /// Builds a profile from (altitude, wind) levels in any order; levels at the same
    /// altitude keep the first one given.
    pub fn new(mut levels: Vec<(f64, Wind)>) -> Self {
        levels.sort_by(|a, b| a.0.total_cmp(&b.0));
        levels.dedup_by(|b, a| a.0 == b.0);
        let (alts_m, winds) = levels.into_iter().unzip();
        Self { alts_m, winds }
    }

    pub fn len(&self) -> usize {
        self.alts_m.len()
    }

    pub fn is_empty(&self) -> bool {
        self.alts_m.is_empty()
    }

    /// The levels, lowest first.
    pub fn levels(&self) -> impl Iterator<Item = (f64, Wind)> + '_ {
        self.alts_m.iter().copied().zip(self.winds.iter().copied())
    }

    /// Altitude range covered by measurements, m.
    pub fn alt_range_m(&self) -> Option<(f64, f64)> {
        Some((*self.alts_m.first()?, *self.alts_m.last()?))
    }

    /// Wind at an altitude.
    pub fn at_alt(&self, alt_m: f64) -> Wind {
        let n = self.alts_m.len();
        if n == 0 {
            return Wind::default();
        }
        // Index of the first level above alt_m.
        let i = self.alts_m.partition_point(|&a| a <= alt_m);
        if i == 0 {
            return self.winds[0];
        }
        if i == n {
            return self.winds[n - 1];
        }
        let (a0, a1) = (self.alts_m[i - 1], self.alts_m[i]);
        self.winds[i - 1].lerp(self.winds[i], (alt_m - a0) / (a1 - a0))
    }
}

impl WindField for WindProfile {
    fn wind_at(&self, _t_s: f64, _lat_deg: f64, _lon_deg: f64, alt_m: f64) -> Wind {
        self.at_alt(alt_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_components_not_angles() {
        // 10 m/s from the west below, 10 m/s from the east above: halfway is calm,
        // where interpolating angles would give a 10 m/s wind from north or south.
        let p = WindProfile::new(vec![
            (0.0, Wind::from_speed_and_direction_from(10.0, 270.0)),
            (1000.0, Wind::from_speed_and_direction_from(10.0, 90.0)),
        ]);
        assert!(p.at_alt(500.0).speed_mps() < 1e-9);
        assert!((p.at_alt(250.0).east_mps - 5.0).abs() < 1e-9);
    }

    #[test]
    fn holds_end_values_outside_the_measured_range() {
        let w = Wind {
            east_mps: 3.0,
            north_mps: -1.0,
        };
        let p = WindProfile::new(vec![(100.0, w), (200.0, Wind::default())]);
        assert_eq!(p.at_alt(-50.0), w);
        assert_eq!(p.at_alt(5000.0), Wind::default());
    }
}
