//! The firmware's on-board wind estimate (a circle fit to the GPS ground velocities, no
//! compass) in the loop: flying the kinematic model from release in a steady wind, its
//! estimate converges on that wind once the vehicle turns (the final spiral), GPS noise and
//! latency included.

use homeward_firmware::autopilot::Outputs;
use homeward_firmware::params::{Param, Params};
use homeward_firmware::phase::Phase;
use homeward_planner::geo::LocalFrame;
use homeward_planner::sim::autopilot::{FirmwareAutopilot, FixFeed, SitlAutopilot};
use homeward_planner::sim::descent::Descent;
use homeward_planner::sim::free_fall::FreeFallBody;
use homeward_planner::sim::gps::{GpsFix, GpsModel};
use homeward_planner::sim::kinematic::{Kinematic, KinematicParams};
use homeward_planner::sim::random::run_rng;
use homeward_planner::sim::sitl::{fly, SitlConfig};
use homeward_planner::sim::vec3::Vec3;
use homeward_planner::sim::Airframe;
use homeward_planner::wind::{ConstantWind, Wind};

/// One fix as the firmware saw it, with its estimates after it.
#[derive(Debug, Clone, Copy)]
struct Seen {
    phase: Phase,
    fits: u16,
    wind: (f32, f32),
    airspeed_mps: f32,
    alt_m: f64,
}

/// The firmware's autopilot, logging its estimates at every fix (after the post-step `plan`).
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
            phase: fw.phase(),
            fits: air.fits,
            wind: (air.wind_n_mps, air.wind_e_mps),
            airspeed_mps: air.airspeed_mps(&self.params),
            alt_m: fix.alt_m,
        });
    }

    fn outputs(&mut self, t_s: f64) -> Outputs {
        self.inner.outputs(t_s)
    }
}

#[test]
fn the_wind_estimate_converges_on_a_steady_wind_once_the_vehicle_turns() {
    let wind = Wind {
        north_mps: -3.0,
        east_mps: 4.5,
    };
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
        pos: Vec3::new(-600.0, 400.0, 1800.0),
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
    let mut rng = run_rng(1, 0);
    let td = fly(
        &mut d,
        &mut ap,
        &ConstantWind(wind),
        &cfg,
        &mut rng,
        |_, _| {},
    );
    assert!(td.landed);
    // Packed, nothing is estimated.
    assert!(ap
        .log
        .iter()
        .filter(|s| s.phase < Phase::Control)
        .all(|s| s.fits == 0));
    let spiral: Vec<&Seen> = ap
        .log
        .iter()
        .filter(|s| matches!(s.phase, Phase::Spiral | Phase::Final))
        .collect();
    assert!(spiral.len() > 60, "{} fixes turning", spiral.len());
    // After 40 s (a full turn) every estimate is within 0.5 m/s of the wind, the airspeed
    // within 5 % of the trim's true airspeed there (banked, the canopy flies a little faster).
    for s in &spiral[40..] {
        let err = (f64::from(s.wind.0) - wind.north_mps).hypot(f64::from(s.wind.1) - wind.east_mps);
        assert!(err < 0.5, "wind estimate {:?} at {:.0} m", s.wind, s.alt_m);
        let tas = kin.airspeed_sl_mps
            * (1.225 / homeward_planner::atmosphere::density_clamped_kg_m3(s.alt_m)).sqrt();
        let rel = f64::from(s.airspeed_mps) / tas - 1.0;
        assert!(rel.abs() < 0.05, "airspeed {} vs {tas:.2}", s.airspeed_mps);
    }
}
