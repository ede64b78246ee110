//! Software in the loop: the firmware's whole autopilot (GPS validation, phases,
//! guidance, deploy relay) flying the kinematic and 6-DOF models from release.

use homeward_firmware::autopilot::Event;
use homeward_firmware::gps::FixFault;
use homeward_firmware::params::{Param, Params};
use homeward_firmware::phase::Phase;
use homeward_planner::geo::LocalFrame;
use homeward_planner::sim::autopilot::{FirmwareAutopilot, FixFeed};
use homeward_planner::sim::descent::Descent;
use homeward_planner::sim::free_fall::FreeFallBody;
use homeward_planner::sim::gps::{GpsFault, GpsModel};
use homeward_planner::sim::kinematic::{Kinematic, KinematicParams};
use homeward_planner::sim::montecarlo::CanopyStart;
use homeward_planner::sim::random::run_rng;
use homeward_planner::sim::scenario::SimScenario;
use homeward_planner::sim::sitl::{fly, ServoLinkage, SitlConfig, Touchdown};
use homeward_planner::sim::vec3::Vec3;
use homeward_planner::sim::{Airframe, SixDofOptions};
use homeward_planner::wind::{ConstantWind, Wind};

fn frame() -> LocalFrame {
    LocalFrame::new(40.0, -88.0)
}

struct Flight {
    touchdown: Touchdown,
    deployed_at: Option<Vec3>,
    events: Vec<Event>,
    /// (time, pulse) of every model step.
    pulses: Vec<(f64, u16)>,
}

struct Setup {
    release: Vec3,
    deploy_alt_m: f64,
    params: Params,
    feed: FixFeed,
    gps: GpsModel,
    wind: ConstantWind,
    six_dof: bool,
}

impl Default for Setup {
    fn default() -> Self {
        Self {
            release: Vec3::new(2000.0, -1500.0, 2300.0),
            deploy_alt_m: 2000.0,
            params: Params::defaults(),
            feed: FixFeed::Direct,
            gps: GpsModel::perfect(1.0),
            wind: ConstantWind(Wind::default()),
            six_dof: false,
        }
    }
}

fn fly_setup(s: Setup) -> Flight {
    let af = Airframe::thesis_parafoil();
    let kin = KinematicParams::identify(&af).unwrap();
    let mut params = s.params;
    params
        .set(Param::DeployAltM, s.deploy_alt_m as f32)
        .unwrap();
    let mut ap =
        FirmwareAutopilot::released(frame(), &[(0.0, 0.0, 0.0)], params, s.feed, 0.0).unwrap();
    let cfg = SitlConfig {
        gps: s.gps,
        ..SitlConfig::default()
    };
    let fall = |step_s| FreeFallBody {
        t_s: 0.0,
        pos: s.release,
        sink_mps: 0.0,
        mass_kg: af.mass.mass_kg,
        cd_area_m2: af.packed.cd_area_m2,
        step_s,
        vel_ned: Vec3::ZERO,
    };
    let mut pulses = Vec::new();
    let mut rng = run_rng(1, 0);
    let (touchdown, deployed_at) = if s.six_dof {
        let scenario = SimScenario::thesis();
        let canopy = CanopyStart::new(&scenario, &kin, 0.0).unwrap();
        let open = |pos: Vec3, t: f64| canopy.open(pos, t, 0.0, &s.wind);
        let mut d = Descent::packed(fall(SixDofOptions::default().step_s), frame(), open);
        let td = fly(&mut d, &mut ap, &s.wind, &cfg, &mut rng, |_, smp| {
            pulses.push((smp.time_s, smp.pulse_us))
        });
        (td, d.deployed_at)
    } else {
        let open = |pos: Vec3, t: f64| {
            let mut k = Kinematic::new(kin, frame(), pos, 0.0);
            k.t_s = t;
            k
        };
        let mut d = Descent::packed(fall(kin.step_s), frame(), open);
        let td = fly(&mut d, &mut ap, &s.wind, &cfg, &mut rng, |_, smp| {
            pulses.push((smp.time_s, smp.pulse_us))
        });
        (td, d.deployed_at)
    };
    Flight {
        touchdown,
        deployed_at,
        events: ap.events,
        pulses,
    }
}

fn phases(f: &Flight) -> Vec<Phase> {
    f.events
        .iter()
        .filter_map(|e| match e {
            Event::Phase(t) => Some(t.to),
            _ => None,
        })
        .collect()
}

fn miss(f: &Flight) -> f64 {
    f.touchdown.north_m.hypot(f.touchdown.east_m)
}

#[test]
fn kinematic_parameters_identified_from_the_6dof_match_its_trim() {
    let af = Airframe::thesis_parafoil();
    let kin = KinematicParams::identify(&af).unwrap();
    let trim = homeward_planner::sim::glide_trim(&af, 0.0).unwrap();
    assert!((kin.airspeed_sl_mps - trim.airspeed_mps).abs() < 1e-12);
    assert!(kin.turn_rate_per_da_sl > 0.0 && kin.turn_time_s > 0.0 && kin.turn_time_s < 10.0);
    // Banking costs height: at least the load factor's √n (k ≥ ¼ for small banks).
    assert!(kin.sink_per_tan2_bank > 0.25, "{kin:?}");
}

#[test]
fn the_firmware_opens_the_canopy_at_its_deployment_altitude_and_steers_to_the_final_spiral() {
    let f = fly_setup(Setup::default());
    let deployed = f.deployed_at.expect("the deploy relay fired");
    // Deployment on the first fix below DEPLOY_ALT_M: at most one fix period of free
    // fall (≤ 60 m/s here) below it.
    println!("deployed at {:.0} m; phases {:?}", deployed.z, phases(&f));
    assert!(deployed.z <= 2000.0 && deployed.z > 2000.0 - 60.0);
    let seen = phases(&f);
    assert_eq!(
        seen[..4],
        [
            Phase::Release,
            Phase::FreeFall,
            Phase::Deploy,
            Phase::Control
        ]
    );
    assert_eq!(seen.last(), Some(&Phase::Final), "spiral below FINAL_AGL_M");
    assert!(f.touchdown.landed);
}

#[test]
fn guided_kinematic_descent_in_calm_air_ends_over_the_target() {
    let f = fly_setup(Setup::default());
    println!("miss {:.1} m after {:.0} s", miss(&f), f.touchdown.time_s);
    assert!(miss(&f) < 150.0);
}

#[test]
fn guided_6dof_descent_in_wind_ends_over_the_target() {
    let wind = Wind {
        east_mps: 3.0,
        north_mps: 1.0,
    };
    let f = fly_setup(Setup {
        wind: ConstantWind(wind),
        six_dof: true,
        ..Setup::default()
    });
    // Below FINAL_AGL_M the thesis's spiral mode turns at full deflection and lets the
    // wind carry it: the miss is bounded by that drift plus the spiral's diameter.
    let af = Airframe::thesis_parafoil();
    let kin = KinematicParams::identify(&af).unwrap();
    let final_agl = f64::from(Params::defaults().get(Param::FinalAglM));
    let sink = kin.airspeed_sl_mps * kin.glide_angle_rad.sin();
    let bound = wind.east_mps.hypot(wind.north_mps) * final_agl / sink + 150.0;
    println!("6-DOF miss {:.1} m (bound {bound:.0} m)", miss(&f));
    assert!(f.touchdown.landed);
    assert!(miss(&f) < bound);
}

#[test]
fn seeking_down_to_the_ground_lands_closer_in_wind_than_the_thesis_final_spiral() {
    let wind = ConstantWind(Wind {
        east_mps: 3.0,
        north_mps: 1.0,
    });
    let mut thesis = Params::defaults();
    thesis.set(Param::GuideMode, 0.0).unwrap();
    let spiral = fly_setup(Setup {
        wind,
        params: thesis.clone(),
        ..Setup::default()
    });
    let mut params = thesis;
    params.set(Param::FinalAglM, 0.0).unwrap();
    let seek = fly_setup(Setup {
        wind,
        params,
        ..Setup::default()
    });
    println!("spiral {:.0} m, seek {:.0} m", miss(&spiral), miss(&seek));
    assert!(miss(&seek) < miss(&spiral));
}

#[test]
fn nmea_bytes_through_the_firmware_parser_fly_like_direct_fixes() {
    let direct = fly_setup(Setup::default());
    let nmea = fly_setup(Setup {
        feed: FixFeed::Nmea,
        ..Setup::default()
    });
    println!("direct {:.1} m, NMEA {:.1} m", miss(&direct), miss(&nmea));
    assert_eq!(phases(&direct), phases(&nmea));
    assert!(miss(&nmea) < 150.0);
    assert!(!nmea.events.iter().any(|e| matches!(e, Event::GpsFault(_))));
}

#[test]
fn a_frozen_gps_altitude_is_refused_by_the_firmware_which_holds_its_safe_turn() {
    let f = fly_setup(Setup {
        feed: FixFeed::Nmea,
        gps: GpsModel {
            fault: GpsFault::AltitudeFreezeWindow {
                start_s: 100.0,
                duration_s: 60.0,
            },
            ..GpsModel::perfect(1.0)
        },
        ..Setup::default()
    });
    assert!(f
        .events
        .contains(&Event::GpsFault(FixFault::FrozenAltitude)));
    // GPS_FROZEN_S (10 s) after the freeze began the fixes are refused: the firmware
    // holds SAFE_STEER (5° of 25° → 1500 + 100 µs) until the altitude moves again.
    let safe_turn = f.pulses.iter().filter(|(t, _)| (115.0..158.0).contains(t));
    assert!(safe_turn.clone().count() > 100);
    assert!(safe_turn.into_iter().all(|&(_, us)| us == 1600));
    // Refused fixes go stale after GPS_STALE_S; the first fix after the window is
    // accepted again and reported, and the guidance steers once more before landing.
    let at = |e: Event| f.events.iter().position(|x| *x == e);
    let (fault, stale, recovered) = (
        at(Event::GpsFault(FixFault::FrozenAltitude)),
        at(Event::GpsStale),
        at(Event::GpsRecovered),
    );
    assert!(
        fault < stale && stale < recovered && recovered.is_some(),
        "{:?}",
        f.events
    );
    let steering_again = f
        .pulses
        .iter()
        .filter(|(t, _)| (161.0..175.0).contains(t))
        .any(|&(_, us)| us != 1600);
    assert!(steering_again, "guidance resumes after the freeze");
    assert!(f.touchdown.landed && f.touchdown.time_s > 175.0);
}

#[test]
fn servo_pulse_maps_onto_deflection_about_trim() {
    let l = ServoLinkage::default();
    assert_eq!(l.deflection(1500), 0.0);
    assert_eq!(l.deflection(2000), l.da_at_full_throw);
    assert_eq!(l.deflection(1250), -0.5 * l.da_at_full_throw);
    assert_eq!(
        l.deflection(2200),
        l.da_at_full_throw,
        "clamped past full travel"
    );
}

#[test]
fn kinematic_and_6dof_models_take_the_same_time_to_come_down() {
    let kin = fly_setup(Setup::default());
    let six = fly_setup(Setup {
        six_dof: true,
        ..Setup::default()
    });
    let (tk, ts) = (kin.touchdown.time_s, six.touchdown.time_s);
    println!(
        "kinematic {tk:.0} s, 6-DOF {ts:.0} s; misses {:.0} / {:.0} m",
        miss(&kin),
        miss(&six)
    );
    assert!((tk / ts - 1.0).abs() < 0.05);
}

#[test]
fn em406a_altitude_freeze_above_23_7_km_is_refused_and_the_canopy_still_opens_on_time() {
    let f = fly_setup(Setup {
        release: Vec3::new(0.0, 0.0, 30_000.0),
        deploy_alt_m: 5000.0,
        feed: FixFeed::Nmea,
        gps: GpsModel {
            fault: GpsFault::AltitudeFreezeAbove { alt_m: 23_700.0 },
            ..GpsModel::perfect(1.0)
        },
        // Moving over the ground: a frozen altitude only counts while the fix moves.
        wind: ConstantWind(Wind {
            east_mps: 10.0,
            north_mps: 0.0,
        }),
        ..Setup::default()
    });
    let fault_at = f
        .events
        .iter()
        .position(|e| *e == Event::GpsFault(FixFault::FrozenAltitude));
    let free_fall_at = f
        .events
        .iter()
        .position(|e| matches!(e, Event::Phase(t) if t.to == Phase::FreeFall));
    println!("{:?}", f.events);
    assert!(fault_at.is_some(), "the frozen altitude is refused");
    assert!(
        fault_at < free_fall_at,
        "free fall is only declared on good fixes"
    );
    let deployed = f.deployed_at.expect("the canopy opened");
    assert!(
        deployed.z <= 5000.0 && deployed.z > 5000.0 - 100.0,
        "{}",
        deployed.z
    );
}
