//! Winds measured by a balloon on its own ascent: a free balloon drifts with the air,
//! so its horizontal velocity through an altitude band is the wind in that band.

use super::{Wind, WindField, WindProfile};
use crate::geo::{wrap_lon_deg, LocalFrame};
use crate::track::{highest_index, Fix};

/// Fixes within this height of the lowest one before the top are the payload waiting on
/// the pad (GPS altitude wanders by about ten metres there), not the balloon in the air.
pub const PAD_HEIGHT_M: f64 = 20.0;

/// One wind measured on the ascent, with where and when it was measured: the bin's mean
/// altitude, and the middle of the bin's first and last fix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredWind {
    pub alt_m: f64,
    pub wind: Wind,
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub t_s: f64,
}

/// Index of the launch: the last fix before the highest one that is still on the pad
/// (within [`PAD_HEIGHT_M`] of the lowest fix before the top); 0 when the track starts in
/// the air.
pub fn launch_index(fixes: &[Fix]) -> usize {
    let Some(top) = highest_index(fixes) else {
        return 0;
    };
    let low = fixes[..=top]
        .iter()
        .map(|f| f.alt_m)
        .fold(f64::INFINITY, f64::min);
    fixes[..=top]
        .iter()
        .rposition(|f| f.alt_m <= low + PAD_HEIGHT_M)
        .unwrap_or(0)
}

/// Altitude of the launch site: the median of the pad fixes up to the launch (GPS noise
/// averages out there; the launch fix itself is up to [`PAD_HEIGHT_M`] above the pad).
pub fn launch_alt_m(fixes: &[Fix]) -> Option<f64> {
    let launch = launch_index(fixes);
    let low = fixes
        .get(..=launch)?
        .iter()
        .map(|f| f.alt_m)
        .fold(f64::INFINITY, f64::min);
    let mut pad: Vec<f64> = fixes[..=launch]
        .iter()
        .map(|f| f.alt_m)
        .filter(|&a| a <= low + PAD_HEIGHT_M)
        .collect();
    pad.sort_by(f64::total_cmp);
    pad.get(pad.len() / 2).copied()
}

/// The winds of the ascending part of a track (from the launch, see [`launch_index`], up
/// to the highest fix) in altitude bins of `bin_m`: each bin's wind is the displacement
/// between the first and last fix inside it over the time between them, measured in a
/// frame at the bin itself (east and north as they are there), at the mean altitude of
/// those fixes; bins crossed in under `min_span_s` seconds are dropped as too noisy.
pub fn measured_ascent_winds(fixes: &[Fix], bin_m: f64, min_span_s: f64) -> Vec<MeasuredWind> {
    let Some(top) = highest_index(fixes) else {
        return Vec::new();
    };
    bin_winds(&fixes[launch_index(fixes)..=top], bin_m, min_span_s)
}

/// The winds of the descent so far (the fixes after the highest one), binned as
/// [`measured_ascent_winds`] bins the ascent, highest bin first. A payload under a
/// parachute drifts with the air as a balloon does; the fast fall just after burst crosses
/// its bins too quickly to be kept.
pub fn measured_descent_winds(fixes: &[Fix], bin_m: f64, min_span_s: f64) -> Vec<MeasuredWind> {
    let Some(top) = highest_index(fixes) else {
        return Vec::new();
    };
    bin_winds(&fixes[top..], bin_m, min_span_s)
}

/// One wind per run of consecutive fixes in the same `bin_m` altitude bin.
fn bin_winds(ascent: &[Fix], bin_m: f64, min_span_s: f64) -> Vec<MeasuredWind> {
    let mut levels = Vec::new();
    let mut i = 0;
    while i < ascent.len() {
        let bin = (ascent[i].alt_m / bin_m).floor();
        let mut j = i;
        let mut alt_sum = 0.0;
        while j < ascent.len() && (ascent[j].alt_m / bin_m).floor() == bin {
            alt_sum += ascent[j].alt_m;
            j += 1;
        }
        let (a, b) = (ascent[i], ascent[j - 1]);
        let span = b.t_s - a.t_s;
        if span >= min_span_s && span > 0.0 {
            let lat = 0.5 * (a.lat_deg + b.lat_deg);
            let lon = wrap_lon_deg(a.lon_deg + 0.5 * wrap_lon_deg(b.lon_deg - a.lon_deg));
            let frame = LocalFrame::new(lat, lon);
            let (pa, pb) = (
                frame.to_local(a.lat_deg, a.lon_deg),
                frame.to_local(b.lat_deg, b.lon_deg),
            );
            levels.push(MeasuredWind {
                alt_m: alt_sum / (j - i) as f64,
                wind: Wind {
                    east_mps: (pb.east_m - pa.east_m) / span,
                    north_mps: (pb.north_m - pa.north_m) / span,
                },
                lat_deg: lat,
                lon_deg: lon,
                t_s: 0.5 * (a.t_s + b.t_s),
            });
        }
        i = j;
    }
    levels
}

/// [`measured_ascent_winds`] as a profile in altitude (a bin re-entered after a dip keeps
/// its first estimate).
pub fn winds_from_ascent(fixes: &[Fix], bin_m: f64, min_span_s: f64) -> WindProfile {
    WindProfile::new(
        measured_ascent_winds(fixes, bin_m, min_span_s)
            .into_iter()
            .map(|m| (m.alt_m, m.wind))
            .collect(),
    )
}

/// A measured wind keeps this much weight against the forecast after this long and
/// this far: winds decorrelate over a few hours and about a hundred kilometres, which is
/// also the scale on which a global forecast is right.
pub const MEASURED_AGE_SCALE_S: f64 = 3.0 * 3600.0;
pub const MEASURED_DISTANCE_SCALE_M: f64 = 100_000.0;

/// The winds measured on the ascent blended with a forecast: above the highest measured
/// level the forecast alone; below it each level's measurement weighted by
/// `exp(−age/T − distance/L)` from when and where it was measured to where it is used, the
/// forecast taking the rest. With no forecast the measurements alone.
pub struct MeasuredOverForecast<'a> {
    profile: WindProfile,
    /// The measurements by altitude, for their time and place.
    levels: Vec<MeasuredWind>,
    forecast: Option<&'a dyn WindField>,
    /// What the descent has shown so far ([`MeasuredOverForecast::corrected_by_descent`]):
    /// below this altitude (m), the winds it measured minus these ones, fading with depth.
    descent_correction: Option<(f64, Wind)>,
}

/// Depth over which a wind difference measured at one level carries to the levels below
/// it, m: the vertical correlation length of forecast wind errors (the same 1.5 km the
/// simulator draws its forecast-error profiles with, `sim::scenario::SimUncertainty`).
pub const WIND_ERROR_CORRELATION_M: f64 = 1500.0;

/// The descent's last this many metres of measured winds set the correction.
pub const DESCENT_CORRECTION_SPAN_M: f64 = 1000.0;

impl<'a> MeasuredOverForecast<'a> {
    pub fn new(mut levels: Vec<MeasuredWind>, forecast: Option<&'a dyn WindField>) -> Self {
        levels.sort_by(|a, b| a.alt_m.total_cmp(&b.alt_m));
        levels.dedup_by(|b, a| a.alt_m == b.alt_m);
        let profile = WindProfile::new(levels.iter().map(|m| (m.alt_m, m.wind)).collect());
        Self {
            profile,
            levels,
            forecast,
            descent_correction: None,
        }
    }

    /// These winds corrected by what the descent measured so far (`descent`, highest bin
    /// first, see [`measured_descent_winds`]): the mean difference between the descent's
    /// winds and these over its last [`DESCENT_CORRECTION_SPAN_M`] is added below the lowest
    /// of them, fading as `exp(−depth / WIND_ERROR_CORRELATION_M)`: the levels still ahead
    /// are likeliest to be off the way the levels just passed were.
    pub fn corrected_by_descent(mut self, descent: &[MeasuredWind]) -> Self {
        let Some(lowest) = descent.iter().map(|m| m.alt_m).reduce(f64::min) else {
            return self;
        };
        let recent: Vec<&MeasuredWind> = descent
            .iter()
            .filter(|m| m.alt_m <= lowest + DESCENT_CORRECTION_SPAN_M)
            .collect();
        let n = recent.len() as f64;
        let (mut de, mut dn) = (0.0, 0.0);
        for m in &recent {
            let w = self.wind_at(m.t_s, m.lat_deg, m.lon_deg, m.alt_m);
            de += (m.wind.east_mps - w.east_mps) / n;
            dn += (m.wind.north_mps - w.north_mps) / n;
        }
        self.descent_correction = Some((
            lowest,
            Wind {
                east_mps: de,
                north_mps: dn,
            },
        ));
        self
    }

    pub fn len(&self) -> usize {
        self.levels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.levels.is_empty()
    }

    pub fn profile(&self) -> &WindProfile {
        &self.profile
    }

    /// Weight of the measurement nearest `alt_m` in altitude, used at (t, lat, lon).
    pub fn measured_weight(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> f64 {
        let i = self.levels.partition_point(|m| m.alt_m < alt_m);
        let m = match (i.checked_sub(1).map(|j| self.levels[j]), self.levels.get(i)) {
            (Some(a), Some(b)) if alt_m - a.alt_m < b.alt_m - alt_m => a,
            (_, Some(b)) => *b,
            (Some(a), None) => a,
            (None, None) => return 0.0,
        };
        let age = (t_s - m.t_s).abs();
        let d = crate::geo::ground_distance_m(m.lat_deg, m.lon_deg, lat_deg, lon_deg);
        (-age / MEASURED_AGE_SCALE_S - d / MEASURED_DISTANCE_SCALE_M).exp()
    }
}

impl MeasuredOverForecast<'_> {
    /// The blend, before any descent correction.
    fn blended(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind {
        let Some(f) = self.forecast else {
            return self.profile.at_alt(alt_m);
        };
        let fw = f.wind_at(t_s, lat_deg, lon_deg, alt_m);
        match self.levels.last() {
            Some(top) if alt_m <= top.alt_m => {
                let w = self.measured_weight(t_s, lat_deg, lon_deg, alt_m);
                fw.lerp(self.profile.at_alt(alt_m), w)
            }
            _ => fw,
        }
    }
}

impl WindField for MeasuredOverForecast<'_> {
    fn wind_at(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind {
        let w = self.blended(t_s, lat_deg, lon_deg, alt_m);
        match self.descent_correction {
            Some((below_m, d)) if alt_m < below_m => {
                let k = (-(below_m - alt_m) / WIND_ERROR_CORRELATION_M).exp();
                Wind {
                    east_mps: w.east_mps + k * d.east_mps,
                    north_mps: w.north_mps + k * d.north_mps,
                }
            }
            _ => w,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Ne;

    /// A balloon rising at 5 m/s while drifting 10 m/s east and 2 m/s south.
    fn drifting_track() -> Vec<Fix> {
        let frame = LocalFrame::new(40.0, -104.0);
        (0..=600)
            .map(|s| {
                let t = s as f64;
                let (lat, lon) = frame.to_geo(Ne {
                    north_m: -2.0 * t,
                    east_m: 10.0 * t,
                });
                Fix {
                    t_s: t,
                    lat_deg: lat,
                    lon_deg: lon,
                    alt_m: 1500.0 + 5.0 * t,
                }
            })
            .collect()
    }

    #[test]
    fn a_balloon_drifting_east_measures_a_west_wind() {
        let p = winds_from_ascent(&drifting_track(), 250.0, 10.0);
        assert!(p.len() >= 10);
        for (_, w) in p.levels() {
            assert!((w.east_mps - 10.0).abs() < 0.02, "{w:?}");
            assert!((w.north_mps + 2.0).abs() < 0.02, "{w:?}");
        }
        let w = p.at_alt(2500.0);
        // Toward 101.3° means from 281.3°.
        assert!((w.direction_from_deg() - (270.0 + 2f64.atan2(10.0).to_degrees())).abs() < 0.2);
    }

    #[test]
    fn the_descent_corrects_the_levels_below_it_by_what_it_found_above() {
        let mut t = drifting_track();
        let top = *t.last().unwrap();
        let frame = LocalFrame::new(top.lat_deg, top.lon_deg);
        // Down at 5 m/s from 4.5 km to 3 km, drifting 14 m/s east: 4 m/s more than the
        // ascent found at those levels.
        for s in 1..=300 {
            let (lat, lon) = frame.to_geo(Ne {
                north_m: 0.0,
                east_m: 14.0 * s as f64,
            });
            t.push(Fix {
                t_s: top.t_s + s as f64,
                lat_deg: lat,
                lon_deg: lon,
                alt_m: top.alt_m - 5.0 * s as f64,
            });
        }
        let descent = measured_descent_winds(&t, 250.0, 10.0);
        assert!(descent.len() >= 5);
        assert!(descent
            .iter()
            .all(|m| (m.wind.east_mps - 14.0).abs() < 0.05));
        let ascent = measured_ascent_winds(&t, 250.0, 10.0);
        let w = MeasuredOverForecast::new(ascent, None).corrected_by_descent(&descent);
        let lowest = descent
            .iter()
            .map(|m| m.alt_m)
            .fold(f64::INFINITY, f64::min);
        let east = |alt: f64| w.wind_at(top.t_s, top.lat_deg, top.lon_deg, alt).east_mps;
        // Just below the descent: the 4 m/s difference; it fades with depth; above, unchanged.
        assert!(
            (east(lowest - 1.0) - 14.0).abs() < 0.05,
            "{}",
            east(lowest - 1.0)
        );
        let deep = lowest - WIND_ERROR_CORRELATION_M;
        assert!((east(deep) - (10.0 + 4.0 / std::f64::consts::E)).abs() < 0.05);
        assert!((east(lowest + 100.0) - 10.0).abs() < 0.05);
    }

    #[test]
    fn the_descent_after_burst_is_not_used() {
        let mut t = drifting_track();
        let top = *t.last().unwrap();
        // Descent blowing the other way must not change the ascent's estimate.
        for s in 1..=300 {
            t.push(Fix {
                t_s: top.t_s + s as f64,
                lat_deg: top.lat_deg + s as f64 * 1e-3,
                lon_deg: top.lon_deg,
                alt_m: top.alt_m - 10.0 * s as f64,
            });
        }
        let p = winds_from_ascent(&t, 250.0, 10.0);
        assert!((p.at_alt(3000.0).north_mps + 2.0).abs() < 0.02);
    }

    #[test]
    fn pad_fixes_before_launch_are_not_a_calm_lowest_wind() {
        let mut t: Vec<Fix> = (0..600)
            .map(|s| Fix {
                t_s: s as f64,
                lat_deg: 40.0,
                lon_deg: -104.0,
                // The pad: GPS altitude wandering a few metres.
                alt_m: 1500.0 + 3.0 * (s as f64 * 0.1).sin(),
            })
            .collect();
        t.extend(drifting_track().into_iter().map(|f| Fix {
            t_s: f.t_s + 600.0,
            ..f
        }));
        // The launch is where it rises above the pad's wander: within its first seconds.
        assert!(
            (600..605).contains(&launch_index(&t)),
            "{}",
            launch_index(&t)
        );
        let p = winds_from_ascent(&t, 250.0, 10.0);
        let (_, lowest) = p.levels().next().unwrap();
        assert!((lowest.east_mps - 10.0).abs() < 0.05, "{lowest:?}");
    }

    #[test]
    fn winds_are_measured_in_the_frame_where_they_blow() {
        // Far north, drifting 10 m/s east (in the local east at each fix) while carried
        // 20 m/s north for 100 km: a frame at the launch would shrink the east component
        // by the change of cos(latitude), some 3 %.
        let mut f = Fix {
            t_s: 0.0,
            lat_deg: 60.0,
            lon_deg: 10.0,
            alt_m: 500.0,
        };
        let mut t = Vec::new();
        for _ in 0..5000 {
            t.push(f);
            let (lat, lon) = LocalFrame::new(f.lat_deg, f.lon_deg).to_geo(Ne {
                north_m: 20.0,
                east_m: 10.0,
            });
            f = Fix {
                t_s: f.t_s + 1.0,
                lat_deg: lat,
                lon_deg: lon,
                alt_m: f.alt_m + 5.0,
            };
        }
        let m = measured_ascent_winds(&t, 250.0, 10.0);
        assert!(m.len() > 90);
        for w in &m {
            assert!((w.wind.east_mps - 10.0).abs() < 0.02, "{w:?}");
            assert!((w.wind.north_mps - 20.0).abs() < 0.02, "{w:?}");
        }
        // Each sample says where it was measured: the last one near the top of the track.
        let last = m.last().unwrap();
        assert!((last.lat_deg - t[4990].lat_deg).abs() < 0.01, "{last:?}");
    }

    #[test]
    fn measured_winds_lean_on_the_forecast_as_they_age_and_the_payload_moves_away() {
        use crate::wind::ConstantWind;
        let m = measured_ascent_winds(&drifting_track(), 250.0, 10.0);
        let calm = ConstantWind(Wind::default());
        let alone = MeasuredOverForecast::new(m.clone(), None);
        let blended = MeasuredOverForecast::new(m.clone(), Some(&calm));
        let here = m[5];
        // Where and when it was measured: the measurement.
        let w = blended.wind_at(here.t_s, here.lat_deg, here.lon_deg, here.alt_m);
        assert!((w.east_mps - 10.0).abs() < 0.05, "{w:?}");
        // Three hours later and 100 km away: e^−2 of it, the calm forecast the rest.
        let (lat, lon) = LocalFrame::new(here.lat_deg, here.lon_deg).to_geo(Ne {
            north_m: 100_000.0,
            east_m: 0.0,
        });
        let w = blended.wind_at(here.t_s + MEASURED_AGE_SCALE_S, lat, lon, here.alt_m);
        assert!((w.east_mps - 10.0 * (-2.0f64).exp()).abs() < 0.05, "{w:?}");
        // Above the highest measurement: the forecast alone; without one, the top wind held.
        let top = m.last().unwrap().alt_m;
        assert_eq!(
            blended.wind_at(0.0, 40.0, -104.0, top + 500.0),
            Wind::default()
        );
        assert!((alone.wind_at(0.0, 40.0, -104.0, top + 500.0).east_mps - 10.0).abs() < 0.05);
    }
}
