//! What the flight panel shows, derived from the stored fixes: rates over a short window
//! (single-fix differences are too noisy), the descent rate normalised to sea level, and
//! the distance and bearing to the target.

use homeward_planner::canopy::density_speed_factor;
use homeward_planner::geo::{bearing_deg, ground_distance_m};
use homeward_planner::replay::{WIND_BIN_M, WIND_MIN_SPAN_S};
use homeward_planner::track::Fix as TrackFix;
use homeward_planner::wind::ascent::winds_from_ascent;
use homeward_wire::Fix;

use crate::units::Units;

/// Window over which vertical rate and ground speed are averaged, ms.
pub const RATE_WINDOW_MS: i64 = 10_000;

/// The latest state of the flight, in SI units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FlightState {
    pub alt_m: Option<f64>,
    /// Up positive.
    pub vertical_rate_mps: Option<f64>,
    /// Descent rate (positive down) a canopy would have at sea level: the rate divided by
    /// √(ρ0/ρ), so one number can be compared with the canopy's rating all the way down.
    pub sea_level_descent_rate_mps: Option<f64>,
    pub ground_speed_mps: Option<f64>,
    pub course_deg: Option<f64>,
    /// Guessed from the altitude history when the autopilot does not report one.
    pub phase: &'static str,
    pub distance_to_target_m: Option<f64>,
    pub bearing_to_target_deg: Option<f64>,
    /// Time of the highest fix, Unix ms: the burst once the flight comes down.
    pub highest_fix_ms: Option<i64>,
}

/// The fix at least `RATE_WINDOW_MS` before the last, or the first one.
fn window_start(fixes: &[Fix]) -> Option<&Fix> {
    let last = fixes.last()?;
    fixes
        .iter()
        .rev()
        .find(|f| last.time_ms - f.time_ms >= RATE_WINDOW_MS)
        .or(fixes.first())
}

/// Phase from the vertical rate: a balloon rises at ~5 m/s, anything under ±1 m/s is on
/// the ground (before or after), a fall faster than 15 m/s is free fall.
pub fn phase_from_rate(vertical_rate_mps: f64, ever_rose: bool) -> &'static str {
    if vertical_rate_mps > 1.0 {
        "ascent"
    } else if vertical_rate_mps < -15.0 {
        "free fall"
    } else if vertical_rate_mps < -1.0 {
        "descent"
    } else if ever_rose {
        "landed"
    } else {
        "prelaunch"
    }
}

/// The panel's numbers from the fixes so far (oldest first) and the target, if any.
pub fn flight_state(fixes: &[Fix], target: Option<(f64, f64)>) -> FlightState {
    let Some(last) = fixes.last() else {
        return FlightState {
            phase: "no fix",
            ..FlightState::default()
        };
    };
    let start = window_start(fixes).unwrap_or(last);
    let dt_s = (last.time_ms - start.time_ms) as f64 / 1000.0;
    let vertical_rate_mps = match (last.alt_m, start.alt_m) {
        (Some(a), Some(b)) if dt_s > 0.0 => Some((a - b) / dt_s),
        _ => None,
    };
    // Normalised at the window's mean altitude, where the averaged rate applies.
    let sea_level_descent_rate_mps = match (vertical_rate_mps, last.alt_m, start.alt_m) {
        (Some(v), Some(a), Some(b)) if v < 0.0 => Some(-v / density_speed_factor(0.5 * (a + b))),
        _ => None,
    };
    let moved_m = ground_distance_m(start.lat_deg, start.lon_deg, last.lat_deg, last.lon_deg);
    let ground_speed_mps = last.speed_mps.or((dt_s > 0.0).then(|| moved_m / dt_s));
    let course_deg = last.course_deg.or((moved_m > 1.0)
        .then(|| bearing_deg(start.lat_deg, start.lon_deg, last.lat_deg, last.lon_deg)));
    let first_alt = fixes.iter().find_map(|f| f.alt_m);
    let highest = fixes
        .iter()
        .filter_map(|f| Some((f.time_ms, f.alt_m?)))
        .reduce(|a, b| if b.1 > a.1 { b } else { a });
    let max_alt = highest.map_or(f64::MIN, |h| h.1);
    let ever_rose = first_alt.is_some_and(|a| max_alt - a > 100.0);
    FlightState {
        alt_m: last.alt_m,
        vertical_rate_mps,
        sea_level_descent_rate_mps,
        ground_speed_mps,
        course_deg,
        phase: vertical_rate_mps.map_or("no rate yet", |v| phase_from_rate(v, ever_rose)),
        distance_to_target_m: target
            .map(|(lat, lon)| ground_distance_m(last.lat_deg, last.lon_deg, lat, lon)),
        bearing_to_target_deg: target
            .map(|(lat, lon)| bearing_deg(last.lat_deg, last.lon_deg, lat, lon)),
        highest_fix_ms: highest.map(|h| h.0),
    }
}

/// Winds measured on the ascent so far, (alt_m, east_mps, north_mps) per altitude bin, by
/// the planner's own estimator (a free balloon drifts with the air); fixes without an
/// altitude are skipped.
pub fn ascent_winds(fixes: &[Fix]) -> Vec<(f64, f64, f64)> {
    let Some(t0) = fixes.first().map(|f| f.time_ms) else {
        return Vec::new();
    };
    let track: Vec<TrackFix> = fixes
        .iter()
        .filter_map(|f| {
            Some(TrackFix {
                t_s: (f.time_ms - t0) as f64 / 1000.0,
                lat_deg: f.lat_deg,
                lon_deg: f.lon_deg,
                alt_m: f.alt_m?,
            })
        })
        .collect();
    winds_from_ascent(&track, WIND_BIN_M, WIND_MIN_SPAN_S)
        .levels()
        .map(|(z, w)| (z, w.east_mps, w.north_mps))
        .collect()
}

/// Age of the last received byte, seconds, as the link panel shows it.
pub fn age_s(now_ms: i64, last_rx_ms: Option<i64>) -> Option<f64> {
    last_rx_ms.map(|t| ((now_ms - t) as f64 / 1000.0).max(0.0))
}

/// Speed a chase car is assumed to average over the ground (straight line) when it is
/// not measurably moving: 50 km/h, country roads with turns.
pub const CHASE_ROAD_SPEED_MPS: f64 = 13.9;

/// Below this the car counts as parked and the ETA uses `CHASE_ROAD_SPEED_MPS`.
const MOVING_MPS: f64 = 3.0;

/// From the chase car to somewhere: straight-line distance, initial bearing, and the time
/// to get there at the car's speed (or the assumed road speed when parked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg {
    pub distance_m: f64,
    pub bearing_deg: f64,
    pub eta_s: f64,
}

pub fn chase_leg(car: (f64, f64), car_speed_mps: Option<f64>, to: (f64, f64)) -> Leg {
    let distance_m = ground_distance_m(car.0, car.1, to.0, to.1);
    let speed = car_speed_mps
        .filter(|v| *v > MOVING_MPS)
        .unwrap_or(CHASE_ROAD_SPEED_MPS);
    Leg {
        distance_m,
        bearing_deg: bearing_deg(car.0, car.1, to.0, to.1),
        eta_s: distance_m / speed,
    }
}

/// Cross-check of a flight's sources: how far each source's newest fix is from the
/// primary's fix nearest to it in time, the server's rule (`/api/flights/{id}/sources`),
/// in the order given ("W3EAX-10 ↔ W3EAX-11 87 m · W3EAX-10 ↔ chase 6.12 km"). Two trackers
/// on one balloon should agree; their newest fixes may be minutes apart. The autopilot
/// rides the payload and is left out; empty until the primary and another source have a
/// fix. Text, not numbers, for the console's wasm budget.
pub fn apart(primary: &str, tracks: &[(&str, &[Fix])], u: Units) -> String {
    let mut text = String::new();
    let Some((_, p)) = tracks.iter().find(|(s, _)| *s == primary) else {
        return text;
    };
    for (s, f) in tracks
        .iter()
        .filter(|(s, _)| *s != primary && *s != "autopilot")
        .filter_map(|(s, t)| Some((s, t.last()?)))
    {
        let Some(p) = homeward_wire::nearest_in_time(p, f.time_ms) else {
            continue;
        };
        let d = ground_distance_m(p.lat_deg, p.lon_deg, f.lat_deg, f.lon_deg);
        if !text.is_empty() {
            text.push_str(" · ");
        }
        text.push_str(&format!("{primary} ↔ {s} {}", crate::units::distance(d, u)));
    }
    text
}

/// Predicted burst and landing times (Unix ms) and the whole flight's duration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Times {
    pub burst_ms: Option<i64>,
    /// `burst_ms` is the observed burst (it has happened), not a prediction.
    pub burst_seen: bool,
    pub landing_ms: Option<i64>,
    pub flight_ms: Option<i64>,
}

/// The plan's times: seconds after launch of burst and landing, from the launch time.
pub fn planned_times(launch_ms: i64, burst_s: Option<f64>, landing_s: Option<f64>) -> Times {
    let at = |s: f64| launch_ms + (s * 1000.0).round() as i64;
    Times {
        burst_ms: burst_s.map(at),
        landing_ms: landing_s.map(at),
        flight_ms: landing_s.map(|s| (s * 1000.0).round() as i64),
        burst_seen: false,
    }
}

/// The times from the live state: during the ascent burst when the climb reaches the
/// planned burst altitude, landing the plan's descent time later; on the way down, landing
/// when the current descent rate reaches the ground, and burst is the observed one: the
/// highest fix. `descent_s` is the plan's burst to landing, `first_fix_ms` the flight's start.
pub fn live_times(
    state: &FlightState,
    last_fix_ms: i64,
    first_fix_ms: i64,
    burst_alt_m: f64,
    ground_alt_m: f64,
    descent_s: Option<f64>,
) -> Times {
    let (Some(alt), Some(rate)) = (state.alt_m, state.vertical_rate_mps) else {
        return Times::default();
    };
    let after = |s: f64| last_fix_ms + (s * 1000.0).round() as i64;
    let (burst_ms, landing_ms) = match state.phase {
        "ascent" if rate > 0.0 => {
            let burst = after((burst_alt_m - alt).max(0.0) / rate);
            (
                Some(burst),
                descent_s.map(|d| burst + (d * 1000.0).round() as i64),
            )
        }
        "free fall" | "descent" if rate < 0.0 => (
            state.highest_fix_ms,
            Some(after((alt - ground_alt_m).max(0.0) / -rate)),
        ),
        "landed" => (state.highest_fix_ms, Some(last_fix_ms)),
        _ => (None, None),
    };
    Times {
        burst_ms,
        burst_seen: burst_ms.is_some() && state.phase != "ascent",
        landing_ms,
        flight_ms: landing_ms.map(|l| l - first_fix_ms),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fix(t_s: i64, lat: f64, lon: f64, alt: f64) -> Fix {
        Fix {
            time_ms: t_s * 1000,
            lat_deg: lat,
            lon_deg: lon,
            alt_m: Some(alt),
            course_deg: None,
            speed_mps: None,
        }
    }

    #[test]
    fn a_balloon_rising_50_m_in_10_s_climbs_at_5_m_s() {
        let fixes: Vec<Fix> = (0..=20)
            .map(|t| fix(t, 39.6, -104.0, 1600.0 + 5.0 * t as f64))
            .collect();
        let s = flight_state(&fixes, None);
        assert!((s.vertical_rate_mps.unwrap() - 5.0).abs() < 1e-9);
        assert_eq!(s.phase, "ascent");
        assert_eq!(s.sea_level_descent_rate_mps, None);
    }

    #[test]
    fn a_descent_at_sea_level_keeps_its_rate_when_normalised() {
        let fixes: Vec<Fix> = (0..=10)
            .map(|t| fix(t, 39.6, -104.0, 50.0 - 5.0 * t as f64))
            .collect();
        let s = flight_state(&fixes, None);
        assert!((s.sea_level_descent_rate_mps.unwrap() - 5.0).abs() < 0.01);
    }

    #[test]
    fn a_descent_at_10_km_normalises_to_the_slower_sea_level_rate() {
        // At 10 km √(ρ0/ρ) = 1.721: 17.21 m/s there is 10 m/s at sea level.
        let fixes = vec![
            fix(0, 39.6, -104.0, 10_086.05),
            fix(10, 39.6, -104.0, 9_913.95),
        ];
        let s = flight_state(&fixes, None);
        assert!((s.sea_level_descent_rate_mps.unwrap() - 10.0).abs() < 0.02);
        assert_eq!(s.phase, "free fall");
    }

    #[test]
    fn speed_and_course_come_from_positions_when_the_receiver_gives_none() {
        // 0.01° of latitude north in 100 s: 1111.95 m, 11.12 m/s, course 000.
        let fixes = vec![
            fix(0, 39.60, -104.0, 1600.0),
            fix(100, 39.61, -104.0, 1600.0),
        ];
        let s = flight_state(&fixes, None);
        assert!((s.ground_speed_mps.unwrap() - 11.1195).abs() < 1e-3);
        assert!(s.course_deg.unwrap().abs() < 1e-6);
    }

    #[test]
    fn distance_and_bearing_point_from_the_payload_to_the_target() {
        let fixes = vec![fix(0, 0.0, 0.0, 100.0)];
        let s = flight_state(&fixes, Some((0.0, 1.0)));
        assert!((s.bearing_to_target_deg.unwrap() - 90.0).abs() < 1e-9);
        assert!((s.distance_to_target_m.unwrap() - 111_195.08).abs() < 1.0);
    }

    #[test]
    fn each_source_is_measured_from_the_primary_fix_nearest_in_time_and_the_autopilot_is_left_out()
    {
        // The primary was at 39° at t = 5 s and has moved 1° north since.
        let p = [
            fix(0, 38.5, -104.0, 9000.0),
            fix(5, 39.0, -104.0, 9000.0),
            fix(60, 40.0, -104.0, 9000.0),
        ];
        let q = [fix(4, 39.001, -104.0, 9010.0)];
        let car = [fix(3, 38.0, -104.0, 1600.0), fix(6, 38.0, -104.0, 1600.0)];
        let ap = [fix(4, 39.5, -104.0, 9000.0)];
        let tracks: [(&str, &[Fix]); 4] = [
            ("W3EAX-11", &q),
            ("chase", &car),
            ("autopilot", &ap),
            ("W3EAX-10", &p),
        ];
        // 0.001° and 1° of latitude: 111.195 m and 111.195 km.
        assert_eq!(
            apart("W3EAX-10", &tracks, Units::Metric),
            "W3EAX-10 ↔ W3EAX-11 111 m · W3EAX-10 ↔ chase 111.20 km"
        );
        assert_eq!(
            apart("W3EAX-10", &tracks, Units::Imperial),
            "W3EAX-10 ↔ W3EAX-11 365 ft · W3EAX-10 ↔ chase 69.09 mi"
        );
        assert_eq!(apart("LetFik2", &tracks, Units::Metric), "");
    }

    #[test]
    fn a_balloon_drifting_east_at_10_m_s_measures_a_wind_toward_the_east() {
        // Rising 5 m/s for 20 minutes while moving 10 m/s east (0.000117°/s of longitude at 39.6°N).
        let per_s = 10.0 / (111_195.08 * 39.6f64.to_radians().cos());
        let fixes: Vec<Fix> = (0..1200)
            .map(|t| fix(t, 39.6, -104.0 + per_s * t as f64, 1600.0 + 5.0 * t as f64))
            .collect();
        let w = ascent_winds(&fixes);
        assert!(w.len() > 10);
        for (_, e, n) in &w {
            assert!((e - 10.0).abs() < 0.05 && n.abs() < 0.05, "{e} {n}");
        }
    }

    #[test]
    fn back_on_the_ground_after_a_climb_is_landed_not_prelaunch() {
        assert_eq!(phase_from_rate(0.0, true), "landed");
        assert_eq!(phase_from_rate(0.0, false), "prelaunch");
    }

    #[test]
    fn a_parked_car_111_km_south_of_the_payload_is_two_hours_away_due_north() {
        let leg = chase_leg((38.0, -104.0), Some(0.5), (39.0, -104.0));
        assert!((leg.distance_m - 111_195.08).abs() < 1.0);
        assert!(leg.bearing_deg.abs() < 1e-9);
        assert!((leg.eta_s - 111_195.08 / CHASE_ROAD_SPEED_MPS).abs() < 1.0);
        let driving = chase_leg((38.0, -104.0), Some(25.0), (39.0, -104.0));
        assert!((driving.eta_s - 111_195.08 / 25.0).abs() < 1.0);
    }

    #[test]
    fn planned_times_count_from_the_launch() {
        let t = planned_times(1_000_000, Some(5600.0), Some(7200.5));
        assert_eq!(t.burst_ms, Some(6_600_000));
        assert_eq!(t.landing_ms, Some(8_200_500));
        assert_eq!(t.flight_ms, Some(7_200_500));
    }

    #[test]
    fn climbing_at_5_m_s_1000_m_below_burst_bursts_in_200_s() {
        let fixes: Vec<Fix> = (0..=20)
            .map(|t| fix(t, 39.6, -104.0, 27_000.0 - 100.0 + 5.0 * t as f64))
            .collect();
        let s = flight_state(&fixes, None);
        let t = live_times(&s, 20_000, 0, 28_000.0, 1500.0, Some(3000.0));
        // At 27 000 m after the last fix; 1000 m to go at 5 m/s.
        assert_eq!(t.burst_ms, Some(20_000 + 200_000));
        assert_eq!(t.landing_ms, Some(220_000 + 3_000_000));
        assert_eq!(t.flight_ms, t.landing_ms);
    }

    #[test]
    fn descending_at_5_m_s_500_m_up_lands_in_100_s() {
        let fixes: Vec<Fix> = (0..=10)
            .map(|t| fix(t, 39.6, -104.0, 2050.0 - 5.0 * t as f64))
            .collect();
        let s = flight_state(&fixes, None);
        let t = live_times(&s, 10_000, 0, 28_000.0, 1500.0, None);
        assert_eq!(t.landing_ms, Some(10_000 + 100_000));
        // Coming down: the burst shown is the observed one, the highest fix.
        assert_eq!((t.burst_ms, t.burst_seen), (Some(0), true));
    }
}
