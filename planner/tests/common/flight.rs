//! One descent with the firmware in the loop, for the tests of its on-board estimates and
//! terminal guidance: released 300 m above a 1,500 m deployment, kinematic model, a steady
//! wind, default GPS noise, every fix logged with what the firmware estimated after it.

use homeward_firmware::autopilot::Outputs;
use homeward_firmware::params::{Param, Params};
use homeward_firmware::phase::Phase;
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

/// One fix as the firmware saw it, with its estimates after it (after the post-step `plan`).
#[derive(Debug, Clone, Copy)]
pub struct Seen {
    pub east_m: f64,
    pub alt_m: f64,
    pub phase: Phase,
    pub stage: Option<Stage>,
    pub fits: u16,
    pub wind: (f32, f32),
    pub airspeed_mps: f32,
}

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
            alt_m: fix.alt_m,
            phase: fw.phase(),
            stage: fw.stage(),
            fits: air.fits,
            wind: (air.wind_n_mps, air.wind_e_mps),
            airspeed_mps: air.airspeed_mps(&self.params),
        });
    }

    fn outputs(&mut self, t_s: f64) -> Outputs {
        self.inner.outputs(t_s)
    }
}

pub struct Flight {
    pub touchdown: Touchdown,
    pub log: Vec<Seen>,
    pub kin: KinematicParams,
}

impl Flight {
    /// Horizontal distance of the touchdown from the target, m.
    pub fn miss_m(&self) -> f64 {
        self.touchdown.north_m.hypot(self.touchdown.east_m)
    }

    /// Asserts every fix in `fixes` estimated `wind` within 0.5 m/s and the airspeed within
    /// 5 % of the trim's true airspeed there (banked, the canopy flies a little faster).
    pub fn assert_estimates_converged(&self, fixes: &[&Seen], wind: Wind) {
        for s in fixes {
            let err =
                (f64::from(s.wind.0) - wind.north_mps).hypot(f64::from(s.wind.1) - wind.east_mps);
            assert!(err < 0.5, "wind estimate {:?} at {:.0} m", s.wind, s.alt_m);
            let tas = self.kin.airspeed_sl_mps
                * (1.225 / homeward_planner::atmosphere::density_clamped_kg_m3(s.alt_m)).sqrt();
            let rel = f64::from(s.airspeed_mps) / tas - 1.0;
            assert!(rel.abs() < 0.05, "airspeed {} vs {tas:.2}", s.airspeed_mps);
        }
    }
}

/// Released over `release` (north, east of the target at the origin), into a steady `wind`,
/// with `params` (DEPLOY_ALT_M set to 1,500 m here).
pub fn fly_in(mut params: Params, wind: Wind, release: (f64, f64), seed: u64) -> Flight {
    let frame = LocalFrame::new(40.0, -88.0);
    let af = Airframe::thesis_parafoil();
    let kin = KinematicParams::identify(&af).unwrap();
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
    let mut rng = run_rng(seed, 0);
    let touchdown = fly(
        &mut d,
        &mut ap,
        &ConstantWind(wind),
        &cfg,
        &mut rng,
        |_, _| {},
    );
    Flight {
        touchdown,
        log: ap.log,
        kin,
    }
}
