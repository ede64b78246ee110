//! Terminal guidance (GUIDE_MODE 1, the default) with the firmware in the loop: its wind
//! estimate converges in a steady wind, it flies a pattern upwind of the target while it has
//! height to lose, and its final leg ends on the target in a steady wind from any direction.

mod common;

use common::flight::{fly_in, Flight, Seen};
use homeward_firmware::params::{Param, Params};
use homeward_firmware::terminal::Stage;
use homeward_planner::wind::Wind;

fn stages(f: &Flight) -> Vec<Stage> {
    let mut v: Vec<Stage> = Vec::new();
    for s in f.log.iter().filter_map(|s| s.stage) {
        if v.last() != Some(&s) {
            v.push(s);
        }
    }
    v
}

#[test]
fn the_wind_estimate_converges_on_a_steady_wind_in_the_pattern() {
    let wind = Wind {
        north_mps: -3.0,
        east_mps: 4.5,
    };
    let f = fly_in(Params::defaults(), wind, (0.0, 0.0), 1);
    let pattern: Vec<&Seen> = f
        .log
        .iter()
        .filter(|s| s.stage == Some(Stage::Pattern))
        .collect();
    // About a lap (the approach leaves it with SPARE_FRAC of its time to spare).
    assert!(pattern.len() >= 90, "{} pattern fixes", pattern.len());
    // After the first lap every estimate is within 0.5 m/s of the wind, the airspeed within 5 %.
    f.assert_estimates_converged(&pattern[pattern.len() / 2..], wind);
}

#[test]
fn with_height_to_lose_it_flies_its_pattern_upwind_of_the_target_then_approaches() {
    let wind = Wind {
        north_mps: 0.0,
        east_mps: 4.0,
    };
    let f = fly_in(Params::defaults(), wind, (300.0, 200.0), 2);
    let seen = stages(&f);
    println!("stages {seen:?}, miss {:.1} m", f.miss_m());
    assert_eq!(
        seen,
        [Stage::Homing, Stage::Pattern, Stage::Approach, Stage::Final]
    );
    // The wind blows toward the east: every pattern fix lies west of the target.
    let pattern: Vec<&Seen> = f
        .log
        .iter()
        .filter(|s| s.stage == Some(Stage::Pattern))
        .collect();
    // At least half a lap ((4 + 2π) · PATTERN_RADIUS_X / ω ≈ 98 s at the default TURN_DPS):
    // released 300 m above deployment near the target, it reaches the pattern with more
    // height than the approach needs. (Measured: 93 fixes, about one lap.)
    assert!(pattern.len() > 50, "{} pattern fixes", pattern.len());
    let upwind = pattern.iter().filter(|s| s.east_m < 0.0).count();
    assert!(
        upwind * 10 >= pattern.len() * 9,
        "{upwind} of {} pattern fixes upwind",
        pattern.len()
    );
    assert!(f.touchdown.landed);
}

#[test]
fn the_final_leg_ends_on_the_target_in_a_steady_wind_from_any_direction() {
    let p = Params::defaults();
    // The turn radius the pattern and the half turn to final are planned on (≈ 81 m).
    let turn_radius_m =
        f64::from(p.get(Param::AirspeedMps)) / f64::from(p.get(Param::TurnDps)).to_radians();
    let mut misses = Vec::new();
    for k in 0..8u32 {
        let toward = f64::from(k) * 45.0_f64.to_radians();
        let wind = Wind {
            north_mps: 4.0 * toward.cos(),
            east_mps: 4.0 * toward.sin(),
        };
        let f = fly_in(Params::defaults(), wind, (-400.0, 300.0), 10 + u64::from(k));
        println!(
            "wind toward {:>3}°: miss {:.1} m, stages {:?}",
            k * 45,
            f.miss_m(),
            stages(&f)
        );
        assert!(f.touchdown.landed);
        misses.push(f.miss_m());
    }
    misses.sort_by(f64::total_cmp);
    let median = (misses[3] + misses[4]) / 2.0;
    let worst = misses[7];
    // What the design can claim: the touchdown point is steered only on the last straight
    // leg, and the S-turns that lose the spare height swing it up to a turn radius across the
    // final course, so a touchdown can land a turn radius off (plus GPS noise, 3 m σ, and
    // the wind fit's error); typically it is within half of one. Measured over these eight
    // winds: 14–73 m, median 31 m (a thesis spiral misses by the drift of its last turns:
    // the realistic Monte Carlo's CEP50 fell from 390 m to 77 m).
    assert!(
        worst < 1.25 * turn_radius_m,
        "worst miss {worst:.1} m (turn radius {turn_radius_m:.0} m)"
    );
    assert!(
        median < 0.5 * turn_radius_m,
        "median miss {median:.1} m (turn radius {turn_radius_m:.0} m)"
    );
}
