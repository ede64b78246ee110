//! Predicting the rest of the real EOSS flights from after burst, with only what was
//! known then, against their recorded landings.

mod common;

use homeward_planner::geo::ground_distance_m;
use homeward_planner::replay::{predict_from_log, ReplayError};
use homeward_planner::track::parse_nmea;

fn track(name: &str) -> homeward_planner::track::Track {
    parse_nmea(&common::read_text(&format!("flights/{name}.nmea"))).unwrap()
}

#[test]
fn eoss_flights_predicted_from_ten_minutes_after_burst() {
    for name in ["EOSS-322-22", "EOSS-340-23"] {
        let t = track(name);
        let p = predict_from_log(&t, 600.0, None).unwrap();
        let from_start = ground_distance_m(
            p.from.lat_deg,
            p.from.lon_deg,
            p.recorded_landing.lat_deg,
            p.recorded_landing.lon_deg,
        );
        println!(
            "{name}: from {:.0} m, rate {:.2} m/s (estimated), {} wind levels, miss {:.0} m of {:.0} m still to drift",
            p.from.alt_m, p.descent_rate_mps, p.wind_levels, p.miss_m, from_start
        );
        assert!(p.descent_rate_estimated);
        // A parachute descends at a few m/s at sea level.
        assert!(
            (2.0..12.0).contains(&p.descent_rate_mps),
            "{}",
            p.descent_rate_mps
        );
        // The prediction must beat "it lands where it is now" by a wide margin.
        assert!(
            p.miss_m < 0.2 * from_start,
            "{name}: miss {} m vs {} m",
            p.miss_m,
            from_start
        );
    }
}

#[test]
fn predicting_later_in_the_descent_misses_by_less() {
    for name in ["EOSS-322-22", "EOSS-340-23"] {
        let t = track(name);
        let early = predict_from_log(&t, 300.0, None).unwrap();
        let late = predict_from_log(&t, 1500.0, None).unwrap();
        println!(
            "{name}: miss from burst+300 {:.0} m, from burst+1500 {:.0} m",
            early.miss_m, late.miss_m
        );
        assert!(late.miss_m < early.miss_m, "{name}");
    }
}

#[test]
fn from_burst_itself_needs_a_given_descent_rate() {
    let t = track("EOSS-322-22");
    assert_eq!(
        predict_from_log(&t, 0.0, None).unwrap_err(),
        ReplayError::NoDescentRate
    );
    let p = predict_from_log(&t, 0.0, Some(5.0)).unwrap();
    println!("EOSS-322-22 from burst at 5 m/s: miss {:.0} m", p.miss_m);
    assert!(!p.descent_rate_estimated);
    assert!(p.miss_m.is_finite());
}

#[test]
fn a_start_after_the_landing_is_an_error() {
    let t = track("EOSS-340-23");
    assert!(matches!(
        predict_from_log(&t, 1.0e6, None),
        Err(ReplayError::TooLate(_))
    ));
}

#[test]
fn live_prediction_while_still_ascending_needs_a_descent_rate() {
    let t = track("EOSS-340-23");
    let burst = t.burst_index().unwrap();
    // Halfway up: the highest fix is the latest one, nothing has descended yet.
    let known = &t.fixes[..burst / 2];
    let ground = t.fixes[0].alt_m;
    assert_eq!(
        homeward_planner::replay::predict_descent(known, ground, None).unwrap_err(),
        ReplayError::NoDescentRate
    );
    let p = homeward_planner::replay::predict_descent(known, ground, Some(5.0)).unwrap();
    assert!((p.landing.alt_m - ground).abs() < 1e-3);
    assert_eq!(p.from, p.burst);
}
