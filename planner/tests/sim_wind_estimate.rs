//! The firmware's on-board wind estimate (a circle fit to the GPS ground velocities, no
//! compass) in the loop: flying the kinematic model from release in a steady wind under the
//! thesis's guidance (GUIDE_MODE 0), its estimate converges on that wind once the vehicle
//! turns (the final spiral), GPS noise and latency included. (Terminal guidance's pattern:
//! `sim_terminal.rs`.)

mod common;

use common::flight::{fly_in, Seen};
use homeward_firmware::params::{Param, Params};
use homeward_firmware::phase::Phase;
use homeward_planner::wind::Wind;

#[test]
fn the_wind_estimate_converges_on_a_steady_wind_once_the_vehicle_turns() {
    let wind = Wind {
        north_mps: -3.0,
        east_mps: 4.5,
    };
    let mut params = Params::defaults();
    params.set(Param::GuideMode, 0.0).unwrap();
    let f = fly_in(params, wind, (-600.0, 400.0), 1);
    assert!(f.touchdown.landed);
    // Packed, nothing is estimated.
    assert!(f
        .log
        .iter()
        .filter(|s| s.phase < Phase::Control)
        .all(|s| s.fits == 0));
    let spiral: Vec<&Seen> = f
        .log
        .iter()
        .filter(|s| matches!(s.phase, Phase::Spiral | Phase::Final))
        .collect();
    assert!(spiral.len() > 60, "{} fixes turning", spiral.len());
    // After 40 s (a full turn) every estimate is within 0.5 m/s of the wind, the airspeed
    // within 5 % of the trim's true airspeed there.
    f.assert_estimates_converged(&spiral[40..], wind);
}
