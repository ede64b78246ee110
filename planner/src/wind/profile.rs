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
        if alt_m <= self.alts_m[0] {
            return self.winds[0];
        }
        if alt_m >= self.alts_m[n - 1] {
            return self.winds[n - 1];
        }
        // Branch-free binary search for the last level at or below alt_m: predictions
        // ask this thousands of times, and a few dozen levels is the usual size.
        let (mut lo, mut len) = (0, n);
        while len > 1 {
            let half = len / 2;
            if self.alts_m[lo + half] <= alt_m {
                lo += half;
            }
            len -= half;
        }
        let (a0, a1) = (self.alts_m[lo], self.alts_m[lo + 1]);
        self.winds[lo].lerp(self.winds[lo + 1], (alt_m - a0) / (a1 - a0))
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
    fn finds_the_bracketing_levels_of_every_altitude() {
        // Irregular levels; within each interval the wind is the straight line between
        // its two ends, which a plain scan computes independently.
        let alts: Vec<f64> = (0..23).map(|i| (i * i) as f64 * 37.0 + i as f64).collect();
        let levels: Vec<(f64, Wind)> = alts
            .iter()
            .enumerate()
            .map(|(i, &a)| {
                (
                    a,
                    Wind {
                        east_mps: (i % 5) as f64,
                        north_mps: -(i as f64),
                    },
                )
            })
            .collect();
        let p = WindProfile::new(levels.clone());
        for k in 0..2000 {
            let z = k as f64 * 10.0 + 0.5;
            let Some(i) = levels.windows(2).position(|w| w[0].0 <= z && z < w[1].0) else {
                continue;
            };
            let (a, b) = (levels[i], levels[i + 1]);
            let expect = a.1.lerp(b.1, (z - a.0) / (b.0 - a.0));
            let got = p.at_alt(z);
            assert!(
                (got.east_mps - expect.east_mps).abs() < 1e-12
                    && (got.north_mps - expect.north_mps).abs() < 1e-12,
                "{z}"
            );
        }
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
