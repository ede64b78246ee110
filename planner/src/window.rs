//! Launch window: one scenario planned at every launch time of a window, on one
//! time-varying forecast read once, for the team's go/no-go by hour. Each launch gets its
//! own prediction (ascent, burst, free fall, deployment) through the 4-D field, the robust
//! landing region of its controlled descent, and — when the target is inside it — the
//! nominal guided plan's miss.
//!
//! The robust region is the scenario's own uncertainty set (the thesis's ±5 mph / ±10°, or
//! the team's). GEFS ensemble members would be the better set, but no GEFS data is fetched:
//! `homeward wind fetch` brings the deterministic GFS only.

use serde::Serialize;

use crate::geo::GeoPoint;
use crate::mission::{plan_in_reach, predict_scenario, reach};
use crate::predict::State;
use crate::scenario::Scenario;
use crate::wind::{TimeShifted, WindField};

/// One launch time of the window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowEntry {
    pub launch_unix_s: i64,
    pub burst: Option<State>,
    pub deployment: Option<State>,
    /// The final-approach aim is inside the robust landing region.
    pub reachable: bool,
    /// How far inside the robust landing region the aim is, m; negative: how far out (at
    /// least). `None` when the region is empty or the hour could not be planned.
    pub margin_m: Option<f64>,
    /// Miss of the nominal guided plan from the target, m (reachable hours).
    pub guided_miss_m: Option<f64>,
    /// Out of reach: the robust landing region's point nearest the aim.
    pub nearest_reachable: Option<GeoPoint>,
    /// Why this hour has no plan (no deployment, no controlled descent, …).
    pub error: Option<String>,
}

/// Plans `s` at each launch time. `forecast` counts its time from `origin_unix_s` (for a
/// GFS file, its run time); states in the entries count from their own launch.
pub fn plan_window(
    s: &Scenario,
    forecast: &dyn WindField,
    origin_unix_s: i64,
    launches_unix_s: &[i64],
) -> Vec<WindowEntry> {
    launches_unix_s
        .iter()
        .map(|&launch| {
            let wind = TimeShifted {
                inner: forecast,
                offset_s: (launch - origin_unix_s) as f64,
            };
            plan_launch(s, &wind, launch)
        })
        .collect()
}

fn plan_launch(s: &Scenario, wind: &dyn WindField, launch_unix_s: i64) -> WindowEntry {
    let mut entry = WindowEntry {
        launch_unix_s,
        burst: None,
        deployment: None,
        reachable: false,
        margin_m: None,
        guided_miss_m: None,
        nearest_reachable: None,
        error: None,
    };
    let prediction = match predict_scenario(s, wind) {
        Ok(p) => p,
        Err(e) => {
            entry.error = Some(e.to_string());
            return entry;
        }
    };
    entry.burst = Some(prediction.burst);
    entry.deployment = prediction.deployment;
    let r = match reach(s, wind, &prediction) {
        Ok(r) => r,
        Err(e) => {
            entry.error = Some(e.to_string());
            return entry;
        }
    };
    entry.reachable = r.reachable();
    entry.margin_m = r.margin_m();
    if !entry.reachable {
        entry.nearest_reachable = r.nearest_reachable();
        return entry;
    }
    match plan_in_reach(s, wind, prediction, r) {
        Ok(plan) => entry.guided_miss_m = Some(plan.guided_miss_m),
        Err(e) => entry.error = Some(e.to_string()),
    }
    entry
}

/// Launch times from `from` to `to` (both Unix s, inclusive) every `step_s`.
pub fn launch_times(from_unix_s: i64, to_unix_s: i64, step_s: i64) -> Vec<i64> {
    if step_s <= 0 || to_unix_s < from_unix_s {
        return Vec::new();
    }
    (0..=(to_unix_s - from_unix_s) / step_s)
        .map(|k| from_unix_s + k * step_s)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wind::Wind;

    /// The example's own winds, strengthening with time: later launches drift further. (In
    /// weaker winds than the example's the thesis parafoil outruns every layer, deploys at
    /// the burst, and the waypoint search from 28 km finds no path through its states.)
    struct Strengthening(Box<dyn WindField>);
    impl WindField for Strengthening {
        fn wind_at(&self, t_s: f64, lat: f64, lon: f64, alt_m: f64) -> Wind {
            let w = self.0.wind_at(t_s, lat, lon, alt_m);
            let k = 1.0 + t_s / 36_000.0;
            Wind {
                east_mps: k * w.east_mps,
                north_mps: k * w.north_mps,
            }
        }
    }

    fn scenario() -> Scenario {
        include_str!("../scenarios/example.toml").parse().unwrap()
    }

    #[test]
    fn launch_times_cover_the_window_inclusive() {
        assert_eq!(launch_times(0, 7200, 3600), vec![0, 3600, 7200]);
        assert_eq!(launch_times(0, 5400, 3600), vec![0, 3600]);
        assert!(launch_times(10, 0, 3600).is_empty());
        assert!(launch_times(0, 10, 0).is_empty());
    }

    #[test]
    fn each_launch_flies_its_own_hour_of_the_forecast() {
        let s = scenario();
        let hours: Vec<i64> = (0..6).map(|h| h * 3600).collect();
        let forecast = Strengthening(s.wind_field(None).unwrap());
        let w = plan_window(&s, &forecast, 0, &hours);
        assert_eq!(w.len(), 6);
        let launch = s.launch;
        let drift: Vec<f64> = w
            .iter()
            .map(|e| {
                let b = e.burst.unwrap_or_else(|| panic!("{e:?}"));
                crate::geo::ground_distance_m(launch.lat_deg, launch.lon_deg, b.lat_deg, b.lon_deg)
            })
            .collect();
        // Stronger winds at each later hour carry the burst further from the launch.
        assert!(drift.windows(2).all(|p| p[1] > p[0]), "{drift:?}");
        // Reachability and margin agree: inside means a positive margin and a guided miss.
        for e in &w {
            assert_eq!(e.error, None, "{e:?}");
            let m = e.margin_m.expect("a margin for every planned hour");
            assert_eq!(e.reachable, m >= -1.0, "{e:?}");
            assert_eq!(e.reachable, e.guided_miss_m.is_some(), "{e:?}");
            assert_eq!(!e.reachable, e.nearest_reachable.is_some(), "{e:?}");
        }
    }
}
