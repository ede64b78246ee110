//! Geometry of the small SVG charts (altitude vs time, wind profile): linear scales,
//! round tick values and polyline paths. Pure, so the Yew view only lays out elements.

use homeward_wire::Fix;

use crate::decimate::keep_indices;

/// A linear map from a data interval onto a pixel interval (which may be reversed, as the
/// y axis of an SVG is).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    pub d0: f64,
    pub d1: f64,
    pub p0: f64,
    pub p1: f64,
}

impl Scale {
    /// A scale over the data's range (padded to a unit if it is a single value).
    pub fn fit(values: impl Iterator<Item = f64>, p0: f64, p1: f64) -> Self {
        let (mut lo, mut hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        if !lo.is_finite() || !hi.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        if hi - lo < 1e-9 {
            (lo, hi) = (lo - 0.5, hi + 0.5);
        }
        Self {
            d0: lo,
            d1: hi,
            p0,
            p1,
        }
    }

    pub fn px(&self, v: f64) -> f64 {
        self.p0 + (v - self.d0) / (self.d1 - self.d0) * (self.p1 - self.p0)
    }
}

/// About `count` round tick values (1, 2 or 5 × 10ⁿ apart) inside `[lo, hi]`.
pub fn ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) || count == 0 {
        return Vec::new();
    }
    let raw = (hi - lo) / count as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// SVG path data (`M x y L x y ...`) through the points in the two scales.
pub fn path_d(points: &[(f64, f64)], x: &Scale, y: &Scale) -> String {
    let mut d = String::with_capacity(points.len() * 14);
    for (i, &(a, b)) in points.iter().enumerate() {
        if i > 0 {
            d.push(' ');
        }
        d.push(if i == 0 { 'M' } else { 'L' });
        d.push_str(&format!("{:.1} {:.1}", x.px(a), y.px(b)));
    }
    d
}

/// Wind speed and meteorological direction (blowing FROM) of east/north components.
pub fn speed_and_from_deg(east_mps: f64, north_mps: f64) -> (f64, f64) {
    let speed = east_mps.hypot(north_mps);
    let from = (east_mps.atan2(north_mps).to_degrees() + 180.0).rem_euclid(360.0);
    (speed, from)
}

/// (seconds since the first fix, altitude m) of the fixes, at most `max_points` of them,
/// decimated with both axes scaled to the chart's unit square so that neither dominates.
pub fn altitude_series(fixes: &[Fix], max_points: usize) -> Vec<(f64, f64)> {
    let Some(t0) = fixes.first().map(|f| f.time_ms) else {
        return Vec::new();
    };
    let raw: Vec<(f64, f64)> = fixes
        .iter()
        .filter_map(|f| f.alt_m.map(|a| ((f.time_ms - t0) as f64 / 1000.0, a)))
        .collect();
    let x = Scale::fit(raw.iter().map(|p| p.0), 0.0, 1000.0);
    let y = Scale::fit(raw.iter().map(|p| p.1), 0.0, 1000.0);
    let unit: Vec<(f64, f64)> = raw.iter().map(|p| (x.px(p.0), y.px(p.1))).collect();
    keep_indices(&unit, max_points, &[])
        .into_iter()
        .map(|i| raw[i])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scale_maps_the_data_ends_onto_the_pixel_ends_even_reversed() {
        let y = Scale::fit([0.0, 30_000.0].into_iter(), 100.0, 0.0);
        assert_eq!(y.px(0.0), 100.0);
        assert_eq!(y.px(30_000.0), 0.0);
        assert_eq!(y.px(15_000.0), 50.0);
    }

    #[test]
    fn a_flat_series_still_gets_a_usable_scale() {
        let s = Scale::fit([7.0, 7.0].into_iter(), 0.0, 10.0);
        assert_eq!(s.px(7.0), 5.0);
    }

    #[test]
    fn ticks_fall_on_round_values() {
        assert_eq!(
            ticks(0.0, 30_000.0, 3),
            vec![0.0, 10_000.0, 20_000.0, 30_000.0]
        );
        assert_eq!(ticks(3.0, 17.0, 5), vec![5.0, 10.0, 15.0]);
        assert_eq!(ticks(0.0, 1.0, 4), vec![0.0, 0.5, 1.0]);
    }

    #[test]
    fn a_path_moves_to_the_first_point_and_lines_to_the_rest() {
        let x = Scale::fit([0.0, 10.0].into_iter(), 0.0, 100.0);
        let y = Scale::fit([0.0, 1.0].into_iter(), 50.0, 0.0);
        assert_eq!(
            path_d(&[(0.0, 0.0), (5.0, 1.0), (10.0, 0.5)], &x, &y),
            "M0.0 50.0 L50.0 0.0 L100.0 25.0"
        );
    }

    #[test]
    fn the_altitude_series_keeps_the_burst_of_a_long_flight() {
        let fixes: Vec<Fix> = (0..20_000)
            .map(|i| Fix {
                time_ms: i * 1000,
                lat_deg: 0.0,
                lon_deg: 0.0,
                alt_m: Some(if i <= 15_000 {
                    i as f64 * 2.0
                } else {
                    30_000.0 - (i - 15_000) as f64 * 6.0
                }),
                course_deg: None,
                speed_mps: None,
            })
            .collect();
        let s = altitude_series(&fixes, 50);
        assert!(s.len() <= 50);
        assert!(s.contains(&(15_000.0, 30_000.0)));
    }

    #[test]
    fn a_wind_moving_east_blows_from_the_west() {
        let (s, d) = speed_and_from_deg(10.0, 0.0);
        assert!((s - 10.0).abs() < 1e-12 && (d - 270.0).abs() < 1e-9);
    }
}
