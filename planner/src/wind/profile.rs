//! A wind that depends on altitude only: what soundings, tables, CSV files and
//! winds measured on an ascent all become.

use super::{Wind, WindField};
use crate::geo::{LocalFrame, Ne};
use std::cell::Cell;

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
        match self.ends(alt_m) {
            Some(w) => w,
            None => self.between(self.level_below(alt_m), alt_m),
        }
    }

    /// [`Self::at_alt`], the same value, found from `near`: the level of the caller's last
    /// lookup, updated. A vehicle stays between the same two levels for many steps, where
    /// the search costs as much as the rest of a kinematic step.
    #[inline]
    pub fn at_alt_near(&self, alt_m: f64, near: &Cell<usize>) -> Wind {
        if let Some(w) = self.ends(alt_m) {
            return w;
        }
        let a = &self.alts_m;
        let brackets = |i: usize| a[i] <= alt_m && alt_m < a[i + 1];
        // Here there are at least two levels.
        let h = near.get().min(a.len() - 2);
        let lo = if brackets(h) {
            h
        } else if h + 2 < a.len() && brackets(h + 1) {
            h + 1
        } else if h > 0 && brackets(h - 1) {
            h - 1
        } else {
            self.level_below(alt_m)
        };
        near.set(lo);
        self.between(lo, alt_m)
    }

    /// The wind when `alt_m` is outside the levels (or there are none), held constant.
    #[inline]
    fn ends(&self, alt_m: f64) -> Option<Wind> {
        let n = self.alts_m.len();
        if n == 0 {
            return Some(Wind::default());
        }
        if alt_m <= self.alts_m[0] {
            return Some(self.winds[0]);
        }
        if alt_m >= self.alts_m[n - 1] {
            return Some(self.winds[n - 1]);
        }
        None
    }

    /// The last level at or below `alt_m`, strictly inside the levels.
    fn level_below(&self, alt_m: f64) -> usize {
        // Branch-free binary search: predictions ask this thousands of times, and a few
        // dozen levels is the usual size.
        let (mut lo, mut len) = (0, self.alts_m.len());
        while len > 1 {
            let half = len / 2;
            if self.alts_m[lo + half] <= alt_m {
                lo += half;
            }
            len -= half;
        }
        lo
    }

    #[inline]
    fn between(&self, lo: usize, alt_m: f64) -> Wind {
        let (a0, a1) = (self.alts_m[lo], self.alts_m[lo + 1]);
        self.winds[lo].lerp(self.winds[lo + 1], (alt_m - a0) / (a1 - a0))
    }
}

impl WindField for WindProfile {
    fn wind_at(&self, _t_s: f64, _lat_deg: f64, _lon_deg: f64, alt_m: f64) -> Wind {
        self.at_alt(alt_m)
    }

    fn wind_at_local(&self, _t_s: f64, _frame: &LocalFrame, _ne: Ne, alt_m: f64) -> Wind {
        self.at_alt(alt_m)
    }

    fn as_profile(&self) -> Option<&WindProfile> {
        Some(self)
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
    fn a_lookup_from_the_last_level_gives_the_plain_lookups_value() {
        let levels: Vec<(f64, Wind)> = (0..40)
            .map(|i| {
                let a = (i * i) as f64 * 11.0 + 3.0 * i as f64;
                let w = Wind {
                    east_mps: (a * 0.013).sin() * 9.0,
                    north_mps: (a * 0.007).cos() * 4.0,
                };
                (a, w)
            })
            .collect();
        let p = WindProfile::new(levels.clone());
        let top = levels.last().map_or(0.0, |l| l.0);
        // A descent in small steps, climbs, jumps across many levels, the levels
        // themselves, both ends and beyond, and a stale place past the last level.
        let mut path: Vec<f64> = (0..4000).map(|k| top + 50.0 - k as f64 * 4.5).collect();
        path.extend((0..300).map(|k| k as f64 * 3.0));
        path.extend([9000.0, 10.0, 16_000.0, -5.0, f64::NAN, 250.0]);
        path.extend(levels.iter().map(|l| l.0));
        let near = Cell::new(0);
        for (k, &z) in path.iter().enumerate() {
            if k == 100 {
                near.set(10_000);
            }
            let (a, b) = (p.at_alt(z), p.at_alt_near(z, &near));
            assert_eq!(
                (a.east_mps.to_bits(), a.north_mps.to_bits()),
                (b.east_mps.to_bits(), b.north_mps.to_bits()),
                "{z}"
            );
        }
        let (empty, one) = (
            WindProfile::default(),
            WindProfile::new(vec![(5.0, levels[3].1)]),
        );
        assert_eq!(empty.at_alt_near(7.0, &near), Wind::default());
        assert_eq!(one.at_alt_near(7.0, &near), levels[3].1);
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
