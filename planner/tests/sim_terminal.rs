//! Terminal guidance (GUIDE_MODE 1, the default) with the firmware in the loop: its wind
//! estimate converges in a steady wind, it flies a pattern upwind of the target while it has
//! height to lose, and its final leg ends on the target in a steady wind from any direction.

use homeward_firmware::autopilot::Outputs;
use homeward_firmware::params::{Param, Params};
use homeward_firmware::terminal::Stage;
use homeward_planner::geo::LocalFrame;
use homeward_planner::sim::autopilot::{FirmwareAutopilot, FixFeed, SitlAutopilot};
use homeward_planner::sim::descent::Descent;
use homeward_planner::sim::free_fall::FreeFallBody;
use homeward_planner::sim::gps::{GpsFix, GpsModel};
use homeward_planner::sim::kinematic::{Kinematic, KinematicParams};
use homeward_planner::sim::random::run_rng;
use homeward_planner::sim::sitl::{fly, SitlConfig, Touchdown};
use homeward_planner::sim::vec3::Vec3;
use homeward_planner::sim::Airframe;
use homeward_planner::wind::{ConstantWind, Wind};

/// One fix as the firmware saw it, with its estimates after stepping it.
#[derive(Debug, Clone, Copy)]
struct Seen {
    north_m: f64,
    east_m: f64,
    stage: Option<Stage>,
    wind: (f32, f32),
    airspeed_mps: f32,
    alt_m: f64,
}

/// The firmware's autopilot, logging what it saw and estimated at every fix.
struct Recorder {
    inner: FirmwareAutopilot,
    log: Vec<Seen>,
    params: Params,
}

impl SitlAutopilot for Recorder {
    fn on_fix(&mut self, t_s: f64, fix: &GpsFix) {
        self.inner.on_fix(t_s, fix);
        self.inner.firmware.plan();
        let fw = &self.inner.firmware;
        let air = fw.air();
        self.log.push(Seen {
            north_m: fix.north_m,
            east_m: fix.east_m,
            stage: fw.stage(),
            wind: (air.wind_n_mps, air.wind_e_mps),
            airspeed_mps: air.airspeed_mps(&self.params),
            alt_m: fix.alt_m,
        });
    }

    fn outputs(&mut self, t_s: f64) -> Outputs {
        self.inner.outputs(t_s)
    }
}

struct Flight {
    touchdown: Touchdown,
    log: Vec<Seen>,
    kin: KinematicParams,
}

/// Released 300 m above a 1,500 m deployment over `release` (north, east of the target),
/// into a steady `wind`, kinematic model, default GPS noise, default parameters.
fn fly_in(wind: Wind, release: (f64, f64), seed: u64) -> Flight {
    let frame = LocalFrame::new(40.0, -88.0);
    let af = Airframe::thesis_parafoil();
    let kin = KinematicParams::identify(&af).unwrap();
    let mut params = Params::defaults();
    params.set(Param::DeployAltM, 1500.0).unwrap();
    let inner = FirmwareAutopilot::released(
        frame,
        &[(0.0, 0.0, 0.0)],
        params.clone(),
        FixFeed::Direct,
        0.0,
    )
    .unwrap();
    let mut ap = Recorder {
        inner,
        log: Vec::new(),
        params,
    };
    let cfg = SitlConfig {
        gps: GpsModel::default(),
        ..SitlConfig::default()
    };
    let fall = FreeFallBody {
        t_s: 0.0,
        pos: Vec3::new(release.0, release.1, 1800.0),
        sink_mps: 0.0,
        mass_kg: af.mass.mass_kg,
        cd_area_m2: af.packed.cd_area_m2,
        step_s: kin.step_s,
        vel_ned: Vec3::ZERO,
    };
    let open = |pos: Vec3, t: f64| {
        let mut k = Kinematic::new(kin, frame, pos, 0.0);
        k.t_s = t;
        k
    };
    let mut d = Descent::packed(fall, frame, open);
    let w = ConstantWind(wind);
    let mut rng = run_rng(seed, 0);
    let touchdown = fly(&mut d, &mut ap, &w, &cfg, &mut rng, |_, _| {});
    Flight {
        touchdown,
        log: ap.log,
        kin,
    }
}

fn miss(f: &Flight) -> f64 {
    f.touchdown.north_m.hypot(f.touchdown.east_m)
}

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
    let f = fly_in(wind, (0.0, 0.0), 1);
    let pattern: Vec<&Seen> = f
        .log
        .iter()
        .filter(|s| s.stage == Some(Stage::Pattern))
        .collect();
    assert!(pattern.len() > 100, "{} pattern fixes", pattern.len());
    // After the first lap every estimate is within 0.5 m/s of the wind; the airspeed within
    // 5 % of the trim's true airspeed there (banked, the canopy flies a little faster).
    for s in &pattern[pattern.len() / 2..] {
        let err = (f64::from(s.wind.0) - wind.north_mps).hypot(f64::from(s.wind.1) - wind.east_mps);
        assert!(err < 0.5, "wind estimate {:?} at {:.0} m", s.wind, s.alt_m);
        let tas = f.kin.airspeed_sl_mps
            * (1.225 / homeward_planner::atmosphere::density_clamped_kg_m3(s.alt_m)).sqrt();
        let rel = f64::from(s.airspeed_mps) / tas - 1.0;
        assert!(rel.abs() < 0.05, "airspeed {} vs {tas:.2}", s.airspeed_mps);
    }
}

#[test]
fn with_height_to_lose_it_flies_its_pattern_upwind_of_the_target_then_approaches() {
    let wind = Wind {
        north_mps: 0.0,
        east_mps: 4.0,
    };
    let f = fly_in(wind, (300.0, 200.0), 2);
    let seen = stages(&f);
    println!("stages {seen:?}, miss {:.1} m", miss(&f));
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
    assert!(pattern.len() > 100);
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
    let mut worst: f64 = 0.0;
    for k in 0..8u32 {
        let toward = f64::from(k) * 45.0_f64.to_radians();
        let wind = Wind {
            north_mps: 4.0 * toward.cos(),
            east_mps: 4.0 * toward.sin(),
        };
        let f = fly_in(wind, (-400.0, 300.0), 10 + u64::from(k));
        println!(
            "wind toward {:>3}°: miss {:.1} m, stages {:?}",
            k * 45,
            miss(&f),
            stages(&f)
        );
        assert!(f.touchdown.landed);
        worst = worst.max(miss(&f));
    }
    // GPS noise (3 m σ, wandering) and the S-turns' half width remain.
    assert!(worst < 30.0, "worst miss {worst:.1} m");
}

#[test]
#[ignore]
fn debug_trace() {
    let v = |k: &str, d: f64| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let f = fly_in(
        Wind {
            north_mps: v("WN", 0.0),
            east_mps: v("WE", 4.0),
        },
        (v("RN", 300.0), v("RE", 200.0)),
        v("SEED", 2.0) as u64,
    );
    let k = f.kin;
    println!("kin: airspeed {:.2} glide {:.3} sink {:.2} turn/da {:.3} full-turn {:.1} deg/s tau {:.2} sinkk {:.2}",
        k.airspeed_sl_mps, k.glide_angle_rad, k.airspeed_sl_mps * k.glide_angle_rad.sin(), k.turn_rate_per_da_sl,
        (k.turn_rate_per_da_sl * 0.15).to_degrees(), k.turn_time_s, k.sink_per_tan2_bank);
    for (i, s) in f.log.iter().enumerate() {
        if s.alt_m < 400.0 || i % 10 == 0 {
            println!(
                "{i} {:?} n {:.0} e {:.0} alt {:.0} wind {:.1},{:.1} va {:.2}",
                s.stage, s.north_m, s.east_m, s.alt_m, s.wind.0, s.wind.1, s.airspeed_mps
            );
        }
    }
    println!("touchdown {:?}", f.touchdown);
}
