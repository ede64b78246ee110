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
        let f = fly_in(wind, (-400.0, 300.0), 10 + u64::from(k));
        println!(
            "wind toward {:>3}°: miss {:.1} m, stages {:?}",
            k * 45,
            miss(&f),
            stages(&f)
        );
        assert!(f.touchdown.landed);
        misses.push(miss(&f));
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
