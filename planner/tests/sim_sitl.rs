//! Software in the loop: the firmware's guidance flying the kinematic and 6-DOF models.

use homeward_firmware::params::Params;
use homeward_planner::sim::autopilot::{FinalApproach, FirmwareAutopilot};
use homeward_planner::sim::kinematic::{Kinematic, KinematicParams};
use homeward_planner::sim::montecarlo::six_dof_at;
use homeward_planner::sim::random::run_rng;
use homeward_planner::sim::scenario::{Scenario, Uncertainty};
use homeward_planner::sim::sitl::{fly, SitlConfig};
use homeward_planner::sim::vec3::Vec3;
use homeward_planner::sim::Airframe;
use homeward_planner::wind::{ConstantWind, Wind};

fn calm_scenario() -> Scenario {
    Scenario {
        uncertainty: Uncertainty::none(),
        ..Scenario::thesis_default()
    }
}

#[test]
fn kinematic_parameters_identified_from_the_6dof_match_its_trim() {
    let af = Airframe::thesis_parafoil();
    let kin = KinematicParams::identify(&af).unwrap();
    let trim = homeward_planner::sim::glide_trim(&af, 0.0).unwrap();
    println!("{kin:?}");
    assert!((kin.airspeed_sl_mps - trim.airspeed_mps).abs() < 1e-12);
    assert!(kin.turn_rate_per_da_sl > 0.0 && kin.turn_time_s > 0.0 && kin.turn_time_s < 10.0);
}

#[test]
fn guided_kinematic_descent_in_calm_air_ends_over_the_target() {
    let s = calm_scenario();
    let kin = KinematicParams::identify(&s.airframe).unwrap();
    let wind = ConstantWind(Wind::default());
    let mut m = Kinematic::new(kin, s.frame, Vec3::new(3000.0, -2000.0, 3000.0), 0.0);
    let mut ap = FirmwareAutopilot::to_target(s.frame, 0.0, 0.0, 0.0, Params::defaults());
    let mut rng = run_rng(1, 0);
    let td = fly(
        &mut m,
        &mut ap,
        &wind,
        &SitlConfig::default(),
        &mut rng,
        |_, _| {},
    );
    let miss = td.north_m.hypot(td.east_m);
    println!(
        "landed after {:.0} s, {} fixes, miss {miss:.1} m",
        td.time_s, td.fixes
    );
    assert!(td.landed);
    assert!(miss < 150.0);
}

#[test]
fn guided_6dof_descent_in_wind_ends_over_the_target() {
    let s = calm_scenario();
    let kin = KinematicParams::identify(&s.airframe).unwrap();
    let wind = ConstantWind(Wind {
        east_mps: 3.0,
        north_mps: 1.0,
    });
    let deploy = Vec3::new(2500.0, -1500.0, 2000.0);
    let mut m = six_dof_at(&s, &kin, deploy, 0.0, 0.0, &wind).unwrap();
    let mut ap = FirmwareAutopilot::to_target(s.frame, 0.0, 0.0, 0.0, Params::defaults());
    let mut rng = run_rng(1, 0);
    let td = fly(
        &mut m,
        &mut ap,
        &wind,
        &SitlConfig::default(),
        &mut rng,
        |_, _| {},
    );
    let miss = td.north_m.hypot(td.east_m);
    // Below FINAL_AGL_M the thesis's spiral mode turns at full deflection and lets the
    // wind carry it: the miss is bounded by that drift plus the spiral's diameter.
    let final_agl = f64::from(Params::defaults().get(homeward_firmware::params::Param::FinalAglM));
    let sink = kin.airspeed_sl_mps * kin.glide_angle_rad.sin();
    let bound = 3f64.hypot(1.0) * final_agl / sink + 150.0;
    println!(
        "6-DOF landed after {:.0} s, miss {miss:.1} m (bound {bound:.0} m)",
        td.time_s
    );
    assert!(td.landed);
    assert!(miss < bound);
}

#[test]
fn seeking_down_to_the_ground_lands_closer_in_wind_than_the_thesis_final_spiral() {
    let s = calm_scenario();
    let kin = KinematicParams::identify(&s.airframe).unwrap();
    let wind = ConstantWind(Wind {
        east_mps: 3.0,
        north_mps: 1.0,
    });
    let miss = |mode: FinalApproach| {
        let mut m = Kinematic::new(kin, s.frame, Vec3::new(1500.0, -1500.0, 1500.0), 0.0);
        let mut ap = FirmwareAutopilot::to_target(s.frame, 0.0, 0.0, 0.0, Params::defaults());
        ap.final_approach = mode;
        let td = fly(
            &mut m,
            &mut ap,
            &wind,
            &SitlConfig::default(),
            &mut run_rng(4, 0),
            |_, _| {},
        );
        td.north_m.hypot(td.east_m)
    };
    let (spiral, seek) = (miss(FinalApproach::Spiral), miss(FinalApproach::Seek));
    println!("final spiral misses by {spiral:.0} m, seeking by {seek:.0} m");
    assert!(seek < spiral);
}

#[test]
fn servo_pulse_maps_onto_deflection_about_trim() {
    let l = homeward_planner::sim::sitl::ServoLinkage::default();
    assert_eq!(l.deflection(1500), 0.0);
    assert_eq!(l.deflection(2000), l.da_at_full_throw);
    assert_eq!(l.deflection(1250), -0.5 * l.da_at_full_throw);
    assert_eq!(
        l.deflection(2200),
        l.da_at_full_throw,
        "clamped past full travel"
    );
}
