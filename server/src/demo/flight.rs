//! The demo flight, software in the loop: the planner's simulator physics (US76 atmosphere,
//! the packed payload's drag-limited fall `sim::free_fall::FreeFallBody`, the kinematic
//! parafoil identified from the thesis airframe) flies the firmware's own autopilot
//! ([`VirtualVehicle`]) in the true wind ([`super::plan::TrueWind`], not the forecast the plan
//! was made with). The vehicle sees only NMEA on its GPS input and drives only its servo and
//! relays; the physics follows them — the cut-down relay releases the balloon, the deploy
//! relay opens the canopy. It waits on the pad until it holds a mission (at least its pad
//! time, [`PAD_S`] unless `--demo-pad-s` says otherwise; without one, three times that).

use homeward_firmware::params::Param;
use homeward_firmware::phase::Phase;
use homeward_planner::geo::{LocalFrame, Ne};
use homeward_planner::scenario::FreeFallSpec;
use homeward_planner::sim::flight_model::FlightModel;
use homeward_planner::sim::free_fall::FreeFallBody;
use homeward_planner::sim::kinematic::{Kinematic, KinematicParams};
use homeward_planner::sim::sitl::ServoLinkage;
use homeward_planner::sim::vec3::Vec3;
use homeward_planner::units::M_PER_FT;
use homeward_planner::wind::{Wind, WindField};

use super::plan::TrueWind;

use crate::vehicle::{ByteSink, VirtualVehicle};

/// Launch site: Deer Trail, Colorado, where the EOSS flights start.
pub const LAUNCH_LAT_DEG: f64 = 39.62;
pub const LAUNCH_LON_DEG: f64 = -104.04;
pub const LAUNCH_ALT_M: f64 = 1580.0;
pub const ASCENT_RATE_MPS: f64 = 5.0;
/// The demo is shorter than a real flight: cut down at 12 km, deploy at 4 km (the vehicle's
/// bench values; the uploaded plan sets them again).
pub const DEMO_CUT_ALT_M: f32 = 12_000.0;
pub const DEMO_DEPLOY_ALT_M: f32 = 4_000.0;
/// The balloon bursts here if the cut-down never fires.
pub const BURST_ALT_M: f64 = 14_000.0;
/// The thesis's payload packed: 12 lb, Cd 0.8, 0.5 ft² (160.57 ft/s at sea level).
pub const FREE_FALL: FreeFallSpec = FreeFallSpec {
    mass_kg: 12.0 * 0.453_592_37,
    drag_coefficient: 0.8,
    area_m2: 0.5 * M_PER_FT * M_PER_FT,
};
/// Least time on the pad before launch by default, s: the autopilot sets its home from the
/// first fixes, and the team has time to upload a mission while it is in PRELAUNCH (30 s at
/// the default 20×).
pub const PAD_S: f64 = 600.0;
/// Without a mission the vehicle launches anyway after this many pad times.
const PAD_MAX_FACTOR: f64 = 3.0;
/// Simulated seconds per real second on the pad, at most.
pub const PAD_SPEED_MAX: f64 = 50.0;
/// Free-fall integration step, s.
const FALL_STEP_S: f64 = 0.02;
const STEP_S: f64 = 0.1;
/// The vehicle's main loop runs this often (the AVR loop spins much faster; 50 Hz is plenty).
const TICK_MS: u32 = 20;
/// Simulated time the payload keeps reporting from the ground after touching down, s: long
/// past the firmware's LANDED (LAND_S still) for the team to see it, then the demo is over.
/// Without an end a forgotten demo grew its landed flight by a fix a second for hours.
pub const LANDED_TAIL_S: f64 = 600.0;

/// Westerlies with a jet near 11 km, and a light southerly: drift east-north-east.
#[derive(Debug, Clone, Copy, Default)]
pub struct DemoWind;

impl WindField for DemoWind {
    fn wind_at(&self, _t_s: f64, _lat_deg: f64, _lon_deg: f64, alt_m: f64) -> Wind {
        let jet = (-((alt_m - 11_000.0) / 4_000.0).powi(2)).exp();
        Wind {
            east_mps: 4.0 + 16.0 * jet,
            north_mps: 1.5,
        }
    }
}

enum Physics {
    Pad,
    Ascent,
    FreeFall(FreeFallBody),
    Canopy(Box<Kinematic>),
    Landed,
}

/// The true state of the flight, one step at a time.
pub struct DemoFlight {
    pub vehicle: VirtualVehicle,
    frame: LocalFrame,
    physics: Physics,
    t_s: f64,
    /// North, east (m from the launch site), altitude MSL (m).
    pos: Vec3,
    vel_ned: Vec3,
    canopy: KinematicParams,
    /// Least time on the pad, s.
    pad_s: f64,
    servo: ServoLinkage,
    next_gps_s: f64,
    next_tick_ms: u32,
    servo_us: u16,
    /// When the physics touched down, s.
    landed_at_s: Option<f64>,
}

/// What one step produced for the outside world.
#[derive(Default)]
pub struct StepOutput {
    /// NMEA the tracker (and the vehicle's GPS) emitted this step.
    pub nmea: Option<String>,
    /// MAVLink the vehicle sent.
    pub mavlink: Vec<u8>,
}

impl DemoFlight {
    /// `key`: the ground station's signing key, set into the vehicle as at the bench; `pad_s`:
    /// the least time on the pad before launch.
    pub fn new(key: &[u8; 32], pad_s: f64) -> anyhow::Result<Self> {
        // The airframe the demo's plan names: one vehicle for the planner and the physics.
        let airframe = super::plan::demo_parafoil().airframe()?;
        let canopy = KinematicParams::identify(&airframe)
            .map_err(|e| anyhow::anyhow!("cannot trim {}: {e:?}", airframe.name))?;
        let mut vehicle = VirtualVehicle::with_key(key);
        for (p, v) in [
            (Param::CutAltM, DEMO_CUT_ALT_M),
            (Param::DeployAltM, DEMO_DEPLOY_ALT_M),
        ] {
            vehicle
                .set_param(p, v)
                .map_err(|e| anyhow::anyhow!("demo parameter {p:?} = {v} refused: {e:?}"))?;
        }
        Ok(Self {
            vehicle,
            frame: LocalFrame::new(LAUNCH_LAT_DEG, LAUNCH_LON_DEG),
            physics: Physics::Pad,
            t_s: 0.0,
            pos: Vec3::new(0.0, 0.0, LAUNCH_ALT_M),
            vel_ned: Vec3::ZERO,
            canopy,
            pad_s,
            servo: ServoLinkage::default(),
            next_gps_s: 0.0,
            next_tick_ms: 0,
            servo_us: 1500,
            landed_at_s: None,
        })
    }

    pub fn time_s(&self) -> f64 {
        self.t_s
    }

    /// Simulated seconds per real second now, for a demo run at `speed`.
    pub fn speed(&self, speed: f64) -> f64 {
        match self.physics {
            Physics::Pad => speed.min(PAD_SPEED_MAX),
            _ => speed,
        }
    }

    pub fn landed(&self) -> bool {
        matches!(self.physics, Physics::Landed)
    }

    /// The flight is over: [`LANDED_TAIL_S`] after touching down. Nothing more to step.
    pub fn ended(&self) -> bool {
        self.landed_at_s
            .is_some_and(|t| self.t_s >= t + LANDED_TAIL_S)
    }

    pub fn phase(&self) -> Phase {
        self.vehicle.ap.phase()
    }

    pub fn position(&self) -> (f64, f64, f64) {
        let (lat, lon) = self.frame.to_geo(Ne {
            north_m: self.pos.x,
            east_m: self.pos.y,
        });
        (lat, lon, self.pos.z)
    }

    /// Bytes from the ground station to the vehicle.
    pub fn uplink(&mut self, bytes: &[u8], out: &mut ByteSink) {
        self.vehicle
            .uplink_bytes(bytes, (self.t_s * 1000.0) as u32, out);
    }

    /// Advances the flight by one step; `epoch_ms` is the UTC time of t = 0.
    pub fn step(&mut self, epoch_ms: i64) -> StepOutput {
        let mut out = StepOutput::default();
        self.advance_physics();
        self.t_s += STEP_S;
        if self.landed_at_s.is_none() && self.landed() {
            self.landed_at_s = Some(self.t_s);
        }
        let now_ms = (self.t_s * 1000.0) as u32;
        let mut sink = ByteSink::default();
        // The main-loop turns before this instant come first: a turn timed before the fix
        // it follows would find that fix in its future and the GPS stale.
        self.ticks(now_ms - 1, &mut sink);
        if self.t_s >= self.next_gps_s {
            self.next_gps_s += 1.0;
            let nmea = self.nmea(epoch_ms + (self.t_s * 1000.0) as i64);
            self.vehicle.gps_bytes(nmea.as_bytes(), now_ms);
            out.nmea = Some(nmea);
        }
        self.ticks(now_ms, &mut sink);
        out.mavlink = sink.0;
        out
    }

    /// The vehicle's main-loop turns up to `until_ms`.
    fn ticks(&mut self, until_ms: u32, sink: &mut ByteSink) {
        while self.next_tick_ms <= until_ms {
            let o = self.vehicle.tick(self.next_tick_ms, sink);
            self.servo_us = o.servo_us;
            self.follow_relays(o.cutdown_relay, o.deploy_relay);
            self.next_tick_ms += TICK_MS;
        }
    }

    /// The physics obeys the relays: cut-down releases, deploy opens the canopy.
    fn follow_relays(&mut self, cutdown: bool, deploy: bool) {
        match self.physics {
            Physics::Ascent if cutdown => self.physics = self.released(),
            Physics::FreeFall(_) if deploy => {
                let heading = self.vel_ned.y.atan2(self.vel_ned.x);
                let mut k = Kinematic::new(self.canopy, self.frame, self.pos, heading);
                k.t_s = self.t_s;
                self.physics = Physics::Canopy(Box::new(k));
            }
            _ => {}
        }
    }

    /// The packed payload let go where the balloon was, rising at the ascent rate.
    fn released(&self) -> Physics {
        let s = FREE_FALL;
        Physics::FreeFall(FreeFallBody {
            t_s: self.t_s,
            pos: self.pos,
            sink_mps: -ASCENT_RATE_MPS,
            mass_kg: s.mass_kg,
            cd_area_m2: s.drag_coefficient * s.area_m2,
            step_s: FALL_STEP_S,
            vel_ned: self.vel_ned,
        })
    }

    fn advance_physics(&mut self) {
        let (lat, lon) = self.frame.to_geo(Ne {
            north_m: self.pos.x,
            east_m: self.pos.y,
        });
        let w = TrueWind.wind_at(self.t_s, lat, lon, self.pos.z);
        let vz = match &mut self.physics {
            Physics::Pad => {
                let has_mission = !self.vehicle.ap.mission().is_empty();
                if self.t_s >= PAD_MAX_FACTOR * self.pad_s
                    || (self.t_s >= self.pad_s && has_mission)
                {
                    self.physics = Physics::Ascent;
                }
                self.vel_ned = Vec3::ZERO;
                return;
            }
            Physics::Ascent => {
                if self.pos.z >= BURST_ALT_M {
                    self.physics = self.released();
                    return;
                }
                ASCENT_RATE_MPS
            }
            Physics::FreeFall(body) => {
                let until = self.t_s + STEP_S;
                while body.t_s < until - 1e-9 {
                    body.step(&TrueWind, &self.frame);
                }
                self.pos = body.pos;
                self.vel_ned = body.vel_ned;
                if self.pos.z <= LAUNCH_ALT_M {
                    self.pos.z = LAUNCH_ALT_M;
                    self.physics = Physics::Landed;
                }
                return;
            }
            Physics::Canopy(k) => {
                k.set_deflection(self.servo.deflection(self.servo_us));
                let until = self.t_s + STEP_S;
                while k.time_s() < until - 1e-9 {
                    k.step(&TrueWind);
                }
                self.pos = k.position();
                self.vel_ned = k.velocity_ned();
                if self.pos.z <= LAUNCH_ALT_M {
                    self.pos.z = LAUNCH_ALT_M;
                    self.physics = Physics::Landed;
                }
                return;
            }
            Physics::Landed => {
                self.vel_ned = Vec3::ZERO;
                return;
            }
        };
        self.vel_ned = Vec3::new(w.north_mps, w.east_mps, -vz);
        self.pos = self.pos + Vec3::new(w.north_mps, w.east_mps, vz) * STEP_S;
        if self.pos.z <= LAUNCH_ALT_M && vz < 0.0 {
            self.pos.z = LAUNCH_ALT_M;
            self.physics = Physics::Landed;
        }
    }

    /// GGA + RMC of the true state.
    fn nmea(&self, time_ms: i64) -> String {
        let (lat_deg, lon_deg) = self.frame.to_geo(Ne {
            north_m: self.pos.x,
            east_m: self.pos.y,
        });
        let p = super::DemoPoint {
            lat_deg,
            lon_deg,
            alt_m: self.pos.z,
            course_deg: self
                .vel_ned
                .y
                .atan2(self.vel_ned.x)
                .to_degrees()
                .rem_euclid(360.0),
            speed_mps: self.vel_ned.x.hypot(self.vel_ned.y),
        };
        let time = chrono::DateTime::from_timestamp_millis(time_ms).unwrap_or_default();
        super::sentences(&p, time).concat()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_firmware_flies_every_phase_of_the_demo_flight() {
        let mut f = DemoFlight::new(&[1; 32], PAD_S).unwrap();
        let mut phases = vec![f.phase()];
        let mut top_alt_m: f64 = 0.0;
        while !(f.landed() && f.phase() == Phase::Landed) && f.time_s() < 4.0 * 3600.0 {
            f.step(1_700_000_000_000);
            top_alt_m = top_alt_m.max(f.position().2);
            if phases.last() != Some(&f.phase()) {
                phases.push(f.phase());
            }
        }
        use Phase::*;
        for p in [
            Prelaunch, Ascent, Release, FreeFall, Deploy, Control, Landed,
        ] {
            assert!(phases.contains(&p), "{p:?} missing from {phases:?}");
        }
        println!(
            "demo flight: phases {phases:?}, top {top_alt_m:.0} m, landed after {:.0} s at {:?}",
            f.time_s(),
            f.position()
        );
        // On the ground until the demo ends, and no further.
        let landed_s = f.time_s();
        while !f.ended() && f.time_s() < landed_s + 2.0 * LANDED_TAIL_S {
            f.step(1_700_000_000_000);
        }
        assert!(f.ended(), "the demo ends after landing");
        assert!(
            f.time_s() - landed_s <= LANDED_TAIL_S + 60.0,
            "{}",
            f.time_s()
        );
        assert_eq!(f.phase(), Phase::Landed);
        assert_eq!(
            f.vehicle.ap.stale_events, 0,
            "the vehicle's GPS never went stale, in the air or on the ground"
        );
        // Released by the cut-down relay at its altitude, not by the balloon bursting.
        assert!(
            (top_alt_m - f64::from(DEMO_CUT_ALT_M)).abs() < 100.0,
            "top {top_alt_m}"
        );
        assert!(f.landed());
    }
}
