//! Predicting the rest of the real EOSS flights from after burst, with only what was
//! known then, against their recorded landings.

mod common;

use homeward_planner::geo::ground_distance_m;
use homeward_planner::predict::descent_fit::{DescentPrior, DEFAULT_SEA_LEVEL_RATE_MPS};
use homeward_planner::replay::{
    predict_descent, predict_from_log, sweep, Assumptions, GroundSource, ReplayError, SWEEP_SECONDS,
};
use homeward_planner::track::{parse_nmea, Track};

const FLIGHTS: [&str; 2] = ["EOSS-322-22", "EOSS-340-23"];

fn track(name: &str) -> Track {
    parse_nmea(&common::read_text(&format!("flights/{name}.nmea"))).unwrap()
}

/// No plan: the default rate as a loose prior, the ground at the launch altitude.
fn no_plan() -> Assumptions {
    Assumptions {
        descent: DescentPrior::from_plan(None),
        ground: None,
    }
}

#[test]
fn eoss_flights_predicted_from_ten_minutes_after_burst() {
    for name in FLIGHTS {
        let t = track(name);
        let p = predict_from_log(&t, 600.0, &no_plan(), None).unwrap();
        let d = &p.predicted;
        let from_start = ground_distance_m(
            d.from.lat_deg,
            d.from.lon_deg,
            p.recorded_landing.lat_deg,
            p.recorded_landing.lon_deg,
        );
        println!(
            "{name}: from {:.0} m, v0 {:.2} m/s k {:.3} ({} windows), {} wind levels, miss {:.0} m of {:.0} m still to drift",
            d.from.alt_m, d.fit.law.sea_level_rate_mps, d.fit.law.k, d.fit.samples, d.wind_levels, p.miss_m, from_start
        );
        assert!(d.fit.samples > 10);
        // A parachute descends at a few m/s at sea level.
        assert!(
            (2.0..12.0).contains(&d.fit.law.sea_level_rate_mps),
            "{:?}",
            d.fit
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
    for name in FLIGHTS {
        let t = track(name);
        let early = predict_from_log(&t, 300.0, &no_plan(), None).unwrap();
        let late = predict_from_log(&t, 1500.0, &no_plan(), None).unwrap();
        println!(
            "{name}: miss from burst+300 {:.0} m, from burst+1500 {:.0} m",
            early.miss_m, late.miss_m
        );
        assert!(late.miss_m < early.miss_m, "{name}");
    }
}

#[test]
fn the_fitted_law_lands_the_payload_when_it_really_landed() {
    // From 15 minutes after burst the law fitted so far must give the remaining descent
    // time within a few per cent: the descent law, not the wind, is what this pins.
    for name in FLIGHTS {
        let t = track(name);
        let p = predict_from_log(&t, 900.0, &no_plan(), None).unwrap();
        let last = *t.fixes.last().unwrap();
        // The landing: the first fix within 30 m of the final resting altitude.
        let landed = t
            .fixes
            .iter()
            .find(|f| f.t_s > p.predicted.from.t_s && f.alt_m < last.alt_m + 30.0)
            .unwrap();
        let predicted_s = p.predicted.trajectory.landing().unwrap().t_s - p.predicted.from.t_s;
        let real_s = landed.t_s - p.predicted.from.t_s;
        println!(
            "{name}: from burst+900 predicted {predicted_s:.0} s more descent, real {real_s:.0} s (k {:.3})",
            p.predicted.fit.law.k
        );
        assert!(
            (predicted_s / real_s - 1.0).abs() < 0.05,
            "{name}: {predicted_s} s vs {real_s} s"
        );
    }
}

#[test]
fn from_burst_itself_uses_the_plans_rate_or_the_default() {
    let t = track("EOSS-322-22");
    let p = predict_from_log(&t, 0.0, &no_plan(), None).unwrap();
    assert_eq!(p.predicted.fit.samples, 0);
    assert_eq!(
        p.predicted.fit.law.sea_level_rate_mps,
        DEFAULT_SEA_LEVEL_RATE_MPS
    );
    let planned = Assumptions {
        descent: DescentPrior::from_plan(Some(4.4)),
        ground: None,
    };
    let p = predict_from_log(&t, 0.0, &planned, None).unwrap();
    println!("EOSS-322-22 from burst at 4.4 m/s: miss {:.0} m", p.miss_m);
    assert_eq!(p.predicted.fit.law.sea_level_rate_mps, 4.4);
    assert!(p.miss_m.is_finite());
}

#[test]
fn a_start_inside_a_telemetry_gap_predicts_from_the_first_fix_after_it() {
    // EOSS-340 has no fix for 144 s around burst+1200.
    let t = track("EOSS-340-23");
    let b = t.fixes[t.burst_index().unwrap()].t_s;
    let gap = t
        .fixes
        .windows(2)
        .find(|w| w[0].t_s < b + 1200.0 && w[1].t_s > b + 1200.0)
        .expect("the gap");
    assert!(gap[1].t_s - gap[0].t_s > 100.0);
    let p = predict_from_log(&t, 1200.0, &no_plan(), None).unwrap();
    assert_eq!(p.predicted.from.t_s, gap[1].t_s);
    assert!(p.miss_m < 5_000.0, "{}", p.miss_m);
}

#[test]
fn the_ground_is_the_given_landing_area_else_the_launch_altitude() {
    let t = track("EOSS-340-23");
    let p = predict_from_log(&t, 600.0, &no_plan(), None).unwrap();
    assert_eq!(p.predicted.ground.source, GroundSource::Launch);
    // The pad, where the log starts: GPS altitude wanders by metres there.
    assert!((p.predicted.ground.alt_m - t.fixes[0].alt_m).abs() < 10.0);
    assert!((p.predicted.landing.alt_m - p.predicted.ground.alt_m).abs() < 1e-3);
    let given = Assumptions {
        ground: Some((1450.0, GroundSource::LandingArea)),
        ..no_plan()
    };
    let q = predict_from_log(&t, 600.0, &given, None).unwrap();
    assert_eq!(q.predicted.ground.source, GroundSource::LandingArea);
    assert!((q.predicted.landing.alt_m - 1450.0).abs() < 1e-3);
    // Lower ground: a longer fall, so a later landing.
    assert!(
        q.predicted.trajectory.landing().unwrap().t_s
            > p.predicted.trajectory.landing().unwrap().t_s
    );
}

#[test]
fn the_sweep_predicts_from_every_moment_and_says_when_the_log_ended() {
    let t = track("EOSS-322-22");
    let rows = sweep(&t, &SWEEP_SECONDS, &no_plan(), None);
    assert_eq!(rows.len(), SWEEP_SECONDS.len());
    for r in &rows {
        let p = r.result.as_ref().unwrap();
        println!(
            "EOSS-322-22 burst+{:.0}: miss {:.0} m",
            r.requested_s, p.miss_m
        );
        assert!(p.seconds_after_burst >= r.requested_s);
    }
    let late = sweep(&t, &[1.0e6], &no_plan(), None);
    assert!(matches!(late[0].result, Err(ReplayError::TooLate(_))));
}

#[test]
fn live_prediction_while_still_ascending_is_a_release_now_on_the_plans_law() {
    let t = track("EOSS-340-23");
    let burst = t.burst_index().unwrap();
    // Halfway up: the highest fix is the latest one, nothing has descended yet.
    let known = &t.fixes[..burst / 2];
    let planned = Assumptions {
        descent: DescentPrior::from_plan(Some(5.0)),
        ground: None,
    };
    let p = predict_descent(known, &planned, None).unwrap();
    assert_eq!(p.fit.samples, 0);
    assert_eq!(p.fit.law.sea_level_rate_mps, 5.0);
    assert!((p.landing.alt_m - p.ground.alt_m).abs() < 1e-3);
    assert_eq!(p.from, p.burst);
}

#[test]
fn one_corrupted_altitude_is_not_taken_for_the_burst() {
    let clean = track("EOSS-340-23");
    let burst = clean.burst_index().unwrap();
    let mut glitched = clean.clone();
    // A fix mid-ascent reading 5 km above the real burst (as a radio error that still
    // passed its checksum would).
    let mid = burst / 2;
    glitched.fixes[mid].alt_m = clean.fixes[burst].alt_m + 5000.0;
    assert_eq!(glitched.burst_index(), Some(burst));
    let a = predict_from_log(&clean, 900.0, &no_plan(), None).unwrap();
    let b = predict_from_log(&glitched, 900.0, &no_plan(), None).unwrap();
    assert_eq!(a.predicted.from, b.predicted.from);
    assert!(
        (a.miss_m - b.miss_m).abs() < 50.0,
        "{} vs {}",
        a.miss_m,
        b.miss_m
    );
}
