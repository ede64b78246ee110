//! Waypoint guidance: one `step` per GPS fix turns position, course and the route into a
//! steering angle and a servo pulse. Pure and allocation-free; the AVR main loop and the
//! planner's software-in-the-loop simulator call exactly this.
//!
//! Conventions: angles in degrees, bearings/courses true and clockwise from north, positive
//! steering = right turn. Heading error = bearing − course wrapped into (−180°, 180°]
//! (negative → turn left, thesis §4.2).

use crate::air::AirData;
use crate::geo::{cos_lat, flat_leg, local_ne_m, wrap_180, GeoPoint, Leg};
use crate::mathf::sin_cos;
use crate::params::{Param, Params};
use crate::terminal::{AirNow, Stage, Terminal};

/// A route point. `alt_m` is the altitude (m MSL) at which the plan expects to be over it:
/// once the vehicle sinks below it, that stage of the descent is over and the next waypoint
/// becomes active even if this one was not reached. The last waypoint is the target.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Waypoint {
    pub pos: GeoPoint,
    pub alt_m: f32,
}

/// What the flight-phase logic wants from the steering this step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SteerCommand {
    /// Servo at trim (parafoil packed, or just deployed).
    Neutral,
    /// PI steering toward the active waypoint.
    Seek,
    /// Maximum turn in `SPIRAL_DIR` (spiral over the target, final approach).
    Spiral,
    /// Gentle turn in `SPIRAL_DIR`: what we hold without a trustworthy fix.
    SafeTurn,
}

/// One guidance input, taken from an accepted GPS fix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuidanceInputs {
    /// Time of the fix (any monotonic millisecond clock; wrapping is handled).
    pub time_ms: u32,
    pub pos: GeoPoint,
    /// GPS altitude, m MSL.
    pub alt_m: f32,
    /// Course over ground, degrees true.
    pub course_deg: f32,
    pub ground_speed_mps: f32,
    /// Altitude of the landing ground (the home), m MSL: terminal guidance's height.
    pub ground_alt_m: f32,
    pub command: SteerCommand,
}

/// What the after-step `Guidance::plan` needs of an accepted fix under canopy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanInput {
    pub time_ms: u32,
    pub course_deg: f32,
    pub speed_mps: f32,
    /// Height above the landing ground (the home), m.
    pub height_m: f32,
}

/// Result of one guidance step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuidanceOutputs {
    /// Index of the active waypoint after sequencing.
    pub waypoint_index: u16,
    /// The last waypoint passed in this step (by capture or by altitude), if any.
    pub reached: Option<u16>,
    /// Bearing to the active waypoint, [0, 360) (`geo::flat_leg`; NaN on the terminal leg).
    pub bearing_deg: f32,
    pub distance_m: f32,
    /// bearing − course in (−180, 180] (0 while the course is meaningless: ground speed < MIN_GS).
    pub heading_error_deg: f32,
    /// Steering command, ±STEER_MAX, positive = right.
    pub steer_deg: f32,
    /// Servo pulse, SERVO_MIN..=SERVO_MAX.
    pub servo_us: u16,
    /// The active waypoint is the last one (the target).
    pub on_target: bool,
    /// Inside CAPTURE_M of the last waypoint (the target): the spiral-mode condition.
    pub in_target_capture: bool,
    pub integrator_deg: f32,
}

/// Position relative to the route, before any steering decision (the phase logic needs it
/// to pick the steering command).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nav {
    /// Index of the active waypoint after sequencing.
    pub waypoint_index: u16,
    /// The last waypoint passed in this step (by capture or by altitude), if any.
    pub reached: Option<u16>,
    /// Bearing to the active waypoint, [0, 360) (`geo::flat_leg`), and the distance; NaN
    /// on the target leg with terminal guidance (GUIDE_MODE 1), which needs neither.
    pub bearing_deg: f32,
    pub distance_m: f32,
    /// The active waypoint is the last one (the target).
    pub on_target: bool,
    /// Inside CAPTURE_M of the target: the spiral-mode condition.
    pub in_target_capture: bool,
}

impl Nav {
    /// What the phase logic sees with no route at all (no mission, no home yet).
    pub const NOWHERE: Nav = Nav {
        waypoint_index: 0,
        reached: None,
        bearing_deg: 0.0,
        distance_m: f32::MAX,
        on_target: false,
        in_target_capture: false,
    };
}

/// Guidance state: the active waypoint, the PI integrator and the air-data estimates.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Guidance {
    active: u16,
    integrator_deg: f32,
    last_ms: Option<u32>,
    /// Wind and airspeed (fed by `plan` under canopy).
    pub air: AirData,
    air_last_ms: Option<u32>,
    terminal: Terminal,
    /// The terminal guidance steered the last step.
    terminal_on: bool,
    /// The target and the cosine of its latitude (its local frame), cached.
    target: Option<(GeoPoint, f32)>,
    /// North, east of the target, m (terminal leg only).
    target_ne: (f32, f32),
    /// Ground velocity (north, east) of the last fix `plan` saw, m/s.
    ground: (f32, f32),
    /// The last step's course was within ON_COURSE_DEG of its command: flying straight
    /// (the air-data correction's condition, see `air`).
    on_course: bool,
}

/// Longest integration step: after a GPS gap the integrator must not jump.
const MAX_DT_MS: u32 = 2000;
/// Beyond this course error a turn planned on one side goes that way, not the short way.
const FORCED_TURN_DEG: f32 = 120.0;
/// Within this course error the vehicle flies straight on its command (a few times the
/// GPS course noise at canopy speeds).
const ON_COURSE_DEG: f32 = 15.0;

impl Guidance {
    pub const fn new() -> Self {
        Guidance {
            active: 0,
            integrator_deg: 0.0,
            last_ms: None,
            air: AirData::new(),
            air_last_ms: None,
            terminal: Terminal::new(),
            terminal_on: false,
            target: None,
            target_ne: (0.0, 0.0),
            ground: (0.0, 0.0),
            on_course: false,
        }
    }

    /// The terminal guidance's stage, while it steers.
    pub fn stage(&self) -> Option<Stage> {
        self.terminal_on.then_some(self.terminal.stage)
    }

    /// The sink rate scales with the fitted airspeed: both grow as 1/√ρ and as √(wing
    /// loading), so SINK_MPS (sea level, like AIRSPEED_MPS) holds at any ground altitude.
    fn air_now(&self, p: &Params) -> AirNow {
        AirNow {
            wind: (self.air.wind_n_mps, self.air.wind_e_mps),
            ground: self.ground,
            airspeed_mps: self.air.airspeed_mps(p),
            sink_mps: p.get(Param::SinkMps) * self.air.airspeed_ratio(),
            shear: self.air.shear,
        }
    }

    /// Restarts the route at its first waypoint (a new mission became active); the air-data
    /// estimates stay.
    pub fn restart(&mut self) {
        self.active = 0;
        self.integrator_deg = 0.0;
        self.last_ms = None;
        self.terminal = Terminal::new();
        self.target = None;
    }

    /// The work of a fix under canopy that its servo command need not wait for (the AVR runs
    /// it in the main-loop pass after the step): the wind fit learns the fix's ground
    /// velocity, then the terminal guidance revises its plan.
    #[inline(never)]
    pub fn plan(&mut self, fix: &PlanInput, p: &Params) {
        let (s, c) = sin_cos(fix.course_deg * (core::f32::consts::PI / 180.0));
        let dt_s = match self.air_last_ms {
            Some(t) => fix.time_ms.wrapping_sub(t).min(MAX_DT_MS) as f32 * 1e-3,
            None => 0.0,
        };
        self.air_last_ms = Some(fix.time_ms);
        self.ground = (fix.speed_mps * c, fix.speed_mps * s);
        let correcting =
            self.terminal_on && self.on_course && self.terminal.stage >= Stage::Approach;
        self.air.update(self.ground, dt_s, correcting, p);
        if !correcting {
            self.air.learn_shear(fix.height_m);
        }
        if self.terminal_on {
            let air = self.air_now(p);
            self.terminal.plan(self.target_ne, fix.height_m, &air, p);
        }
    }

    pub fn active_waypoint(&self) -> u16 {
        self.active
    }

    /// Where we are relative to the route: sequences the active waypoint (by capture radius
    /// and altitude) and returns the leg to it. `route` must not be empty.
    pub fn navigate(&mut self, pos: &GeoPoint, alt_m: f32, route: &[Waypoint], p: &Params) -> Nav {
        let capture_m = p.get(Param::CaptureM);
        let last = route.len().saturating_sub(1) as u16;
        if self.active > last {
            self.active = last;
        }
        let mut reached = None;
        let terminal = p.get(Param::GuideMode) >= 0.5;
        // Waypoints passed by altitude need no geometry: skip them before computing a leg, so
        // a step costs one great-circle leg plus one per waypoint captured on this fix.
        let l = loop {
            if self.active < last && alt_m < route[self.active as usize].alt_m {
                reached = Some(self.active);
                self.active += 1;
                continue;
            }
            if terminal && self.active == last {
                // Terminal guidance works in the target's flat frame: no great-circle leg.
                let t = route[last as usize].pos;
                let cos_t = match self.target {
                    Some((q, c)) if q == t => c,
                    _ => {
                        let c = cos_lat(&t);
                        self.target = Some((t, c));
                        self.terminal = Terminal::new();
                        c
                    }
                };
                self.target_ne = local_ne_m(&t, pos, cos_t);
                break Leg {
                    bearing_deg: f32::NAN,
                    distance_m: f32::NAN,
                };
            }
            let l = flat_leg(pos, &route[self.active as usize].pos);
            if self.active < last && l.distance_m <= capture_m {
                reached = Some(self.active);
                self.active += 1;
                continue;
            }
            break l;
        };
        Nav {
            waypoint_index: self.active,
            reached,
            bearing_deg: l.bearing_deg,
            distance_m: l.distance_m,
            on_target: self.active == last,
            in_target_capture: self.active == last && l.distance_m <= capture_m,
        }
    }

    /// The steering law for `inp.command` along `nav` (PI on the heading error for `Seek`).
    pub fn steer(&mut self, nav: &Nav, inp: &GuidanceInputs, p: &Params) -> GuidanceOutputs {
        let dt_s = match self.last_ms {
            Some(t) => inp.time_ms.wrapping_sub(t).min(MAX_DT_MS) as f32 * 1e-3,
            None => 0.0,
        };
        self.last_ms = Some(inp.time_ms);

        let steer_max = p.get(Param::SteerMax);
        let course_valid = inp.ground_speed_mps >= p.get(Param::MinGsMps);
        self.terminal_on = false;
        let mut want_deg = nav.bearing_deg;
        let mut turn = 0.0;
        if inp.command == SteerCommand::Seek && nav.on_target && p.get(Param::GuideMode) >= 0.5 {
            let air = self.air_now(p);
            want_deg = self
                .terminal
                .step(self.target_ne, inp.alt_m - inp.ground_alt_m, &air, p);
            turn = self.terminal.turn(p);
            self.terminal_on = true;
        }
        let heading_error_deg = if course_valid {
            let e = wrap_180(want_deg - inp.course_deg);
            // A turn planned on one side (the half turn to final) goes that way.
            if turn != 0.0 && e.abs() > FORCED_TURN_DEG && e * turn < 0.0 {
                e + 360.0 * turn
            } else {
                e
            }
        } else {
            0.0
        };
        self.on_course = course_valid && heading_error_deg.abs() < ON_COURSE_DEG;
        let steer_deg = match inp.command {
            SteerCommand::Seek => {
                if course_valid {
                    let i_max = p.get(Param::SteerIMax);
                    self.integrator_deg = (self.integrator_deg
                        + p.get(Param::SteerKi) * heading_error_deg * dt_s)
                        .clamp(-i_max, i_max);
                    let kp = if self.terminal_on {
                        self.terminal.loop_gain_x() * p.get(Param::SteerKp)
                    } else {
                        p.get(Param::SteerKp)
                    };
                    (kp * heading_error_deg + self.integrator_deg).clamp(-steer_max, steer_max)
                } else {
                    0.0
                }
            }
            other => {
                self.integrator_deg = 0.0;
                open_loop_steer_deg(other, p)
            }
        };

        GuidanceOutputs {
            waypoint_index: nav.waypoint_index,
            reached: nav.reached,
            bearing_deg: nav.bearing_deg,
            distance_m: nav.distance_m,
            heading_error_deg,
            steer_deg,
            servo_us: servo_us(steer_deg, p),
            on_target: nav.on_target,
            in_target_capture: nav.in_target_capture,
            integrator_deg: self.integrator_deg,
        }
    }

    /// One whole step: `navigate` then `steer`. `route` must not be empty (the caller
    /// substitutes the home point).
    pub fn step(
        &mut self,
        inp: &GuidanceInputs,
        route: &[Waypoint],
        p: &Params,
    ) -> GuidanceOutputs {
        let nav = self.navigate(&inp.pos, inp.alt_m, route, p);
        self.steer(&nav, inp, p)
    }
}

/// Steering for the commands that need no position (all but `Seek`): what is held while no
/// trustworthy fix exists.
pub fn open_loop_steer_deg(command: SteerCommand, p: &Params) -> f32 {
    let steer_max = p.get(Param::SteerMax);
    let dir = if p.get(Param::SpiralDir) < 0.0 {
        -1.0
    } else {
        1.0
    };
    match command {
        SteerCommand::Spiral => dir * steer_max,
        SteerCommand::SafeTurn | SteerCommand::Seek => dir * p.get(Param::SafeSteer).min(steer_max),
        SteerCommand::Neutral => 0.0,
    }
}

/// Servo pulse for a steering angle: trim ± throw · steer / STEER_MAX, reversed if SERVO_REV,
/// clamped to [SERVO_MIN, SERVO_MAX].
pub fn servo_us(steer_deg: f32, p: &Params) -> u16 {
    let frac = steer_deg / p.get(Param::SteerMax);
    let sign = if p.get(Param::ServoRev) >= 0.5 {
        -1.0
    } else {
        1.0
    };
    let us = p.get(Param::ServoTrim) + sign * frac * p.get(Param::ServoThrow);
    let us = us.clamp(p.get(Param::ServoMin), p.get(Param::ServoMax));
    (us + 0.5) as u16
}

#[cfg(test)]
mod tests {
    use super::*;

    const M_PER_DEG: f64 = 111_195.08;

    /// The thesis's law on the target leg too (GUIDE_MODE 0): these tests are about it.
    fn seek_params() -> Params {
        let mut p = Params::defaults();
        p.set(Param::GuideMode, 0.0).unwrap();
        p
    }

    /// A point `north_m`, `east_m` from `origin` (flat-Earth offset: exact enough at these ranges).
    fn offset(origin: GeoPoint, north_m: f64, east_m: f64) -> GeoPoint {
        let lat = origin.lat_deg();
        GeoPoint::from_deg(
            lat + north_m / M_PER_DEG,
            origin.lon_deg() + east_m / (M_PER_DEG * lat.to_radians().cos()),
        )
    }

    fn target() -> GeoPoint {
        GeoPoint::from_deg(36.132332, -97.081171)
    }

    fn input(pos: GeoPoint, course_deg: f32, t_ms: u32) -> GuidanceInputs {
        GuidanceInputs {
            time_ms: t_ms,
            pos,
            alt_m: 1000.0,
            course_deg,
            ground_speed_mps: 8.0,
            ground_alt_m: 0.0,
            command: SteerCommand::Seek,
        }
    }

    fn route_to_target() -> [Waypoint; 1] {
        [Waypoint {
            pos: target(),
            alt_m: 300.0,
        }]
    }

    #[test]
    fn target_to_the_right_of_the_course_steers_right_and_raises_the_pulse() {
        // Flying north, target due east of us: error +90°, Kp 0.35 → 31.5°, limited to 25°.
        let p = seek_params();
        let here = offset(target(), 0.0, -500.0);
        let out = Guidance::new().step(&input(here, 0.0, 0), &route_to_target(), &p);
        assert!((out.heading_error_deg - 90.0).abs() < 0.1);
        assert_eq!(out.steer_deg, 25.0);
        assert_eq!(out.servo_us, 2000);
    }

    #[test]
    fn target_to_the_left_of_the_course_steers_left_and_lowers_the_pulse() {
        // Flying north, target 10° left of the nose: error −10°, steer −3.5°, pulse 1500 − 70.
        let p = seek_params();
        let b = 10f64.to_radians();
        let here = offset(target(), -1000.0 * b.cos(), 1000.0 * b.sin());
        let out = Guidance::new().step(&input(here, 0.0, 0), &route_to_target(), &p);
        assert!(
            (out.heading_error_deg + 10.0).abs() < 0.05,
            "{}",
            out.heading_error_deg
        );
        assert!((out.steer_deg + 3.5).abs() < 0.02);
        assert_eq!(out.servo_us, 1430);
    }

    #[test]
    fn reversed_servo_mirrors_the_pulse_about_trim() {
        let mut p = seek_params();
        p.set(Param::ServoRev, 1.0).unwrap();
        assert_eq!(servo_us(25.0, &p), 1000);
        assert_eq!(servo_us(-12.5, &p), 1750);
        p.set(Param::ServoTrim, 1520.0).unwrap();
        assert_eq!(servo_us(0.0, &p), 1520);
    }

    #[test]
    fn servo_pulse_never_leaves_its_limits() {
        let mut p = seek_params();
        p.set(Param::ServoTrim, 1900.0).unwrap();
        assert_eq!(servo_us(25.0, &p), 2000);
        p.set(Param::ServoMax, 1800.0).unwrap();
        assert_eq!(servo_us(25.0, &p), 1800);
    }

    #[test]
    fn integrator_accumulates_the_error_over_time_and_stops_at_its_clamp() {
        // Ki 0.1/s, constant error −10°: −1°/s; after 3 s the integrator is −3°, and it stops at −10°.
        let mut p = seek_params();
        p.set(Param::SteerKi, 0.1).unwrap();
        let b = 10f64.to_radians();
        let here = offset(target(), -5000.0 * b.cos(), 5000.0 * b.sin());
        let mut g = Guidance::new();
        let route = route_to_target();
        let mut out = g.step(&input(here, 0.0, 0), &route, &p);
        for k in 1..=3 {
            out = g.step(&input(here, 0.0, k * 1000), &route, &p);
        }
        assert!(
            (out.integrator_deg + 3.0).abs() < 0.02,
            "{}",
            out.integrator_deg
        );
        assert!((out.steer_deg - (-3.5 - 3.0)).abs() < 0.03);
        for k in 4..=40 {
            out = g.step(&input(here, 0.0, k * 1000), &route, &p);
        }
        assert_eq!(out.integrator_deg, -10.0);
        assert!((out.steer_deg + 13.5).abs() < 0.03);
    }

    #[test]
    fn a_long_gps_gap_does_not_kick_the_integrator() {
        let mut p = seek_params();
        p.set(Param::SteerKi, 0.1).unwrap();
        let b = 10f64.to_radians();
        let here = offset(target(), -5000.0 * b.cos(), 5000.0 * b.sin());
        let mut g = Guidance::new();
        g.step(&input(here, 0.0, 0), &route_to_target(), &p);
        let out = g.step(&input(here, 0.0, 60_000), &route_to_target(), &p);
        assert!(
            (out.integrator_deg + 2.0).abs() < 0.02,
            "{}",
            out.integrator_deg
        );
    }

    #[test]
    fn holds_neutral_when_too_slow_for_the_course_to_mean_anything() {
        let p = seek_params();
        let mut inp = input(offset(target(), 0.0, -500.0), 0.0, 0);
        inp.ground_speed_mps = 0.3;
        let out = Guidance::new().step(&inp, &route_to_target(), &p);
        assert_eq!(out.steer_deg, 0.0);
        assert_eq!(out.servo_us, 1500);
    }

    #[test]
    fn spiral_and_safe_turn_use_the_configured_direction() {
        let mut p = seek_params();
        let mut inp = input(offset(target(), 0.0, -500.0), 0.0, 0);
        inp.command = SteerCommand::Spiral;
        assert_eq!(
            Guidance::new().step(&inp, &route_to_target(), &p).servo_us,
            2000
        );
        inp.command = SteerCommand::SafeTurn;
        assert_eq!(
            Guidance::new().step(&inp, &route_to_target(), &p).servo_us,
            1600
        );
        p.set(Param::SpiralDir, -1.0).unwrap();
        assert_eq!(
            Guidance::new().step(&inp, &route_to_target(), &p).servo_us,
            1400
        );
        inp.command = SteerCommand::Neutral;
        assert_eq!(
            Guidance::new().step(&inp, &route_to_target(), &p).servo_us,
            1500
        );
    }

    #[test]
    fn sequences_to_the_next_waypoint_inside_its_capture_radius() {
        let p = seek_params();
        let wp0 = offset(target(), 2000.0, 0.0);
        let route = [
            Waypoint {
                pos: wp0,
                alt_m: 500.0,
            },
            Waypoint {
                pos: target(),
                alt_m: 300.0,
            },
        ];
        let mut g = Guidance::new();
        let far = g.step(&input(offset(wp0, 100.0, 0.0), 180.0, 0), &route, &p);
        assert_eq!((far.waypoint_index, far.reached), (0, None));
        let near = g.step(&input(offset(wp0, 10.0, 0.0), 180.0, 1000), &route, &p);
        assert_eq!((near.waypoint_index, near.reached), (1, Some(0)));
        assert!((near.bearing_deg - 180.0).abs() < 0.1);
    }

    #[test]
    fn sequences_past_a_waypoint_once_below_its_altitude() {
        let p = seek_params();
        let wp0 = offset(target(), 2000.0, 0.0);
        let route = [
            Waypoint {
                pos: wp0,
                alt_m: 1500.0,
            },
            Waypoint {
                pos: target(),
                alt_m: 300.0,
            },
        ];
        let mut inp = input(offset(wp0, 0.0, 1000.0), 0.0, 0);
        inp.alt_m = 1499.0;
        let out = Guidance::new().step(&inp, &route, &p);
        assert_eq!((out.waypoint_index, out.reached), (1, Some(0)));
    }

    #[test]
    fn sinking_below_several_waypoint_altitudes_at_once_skips_them_all() {
        let p = seek_params();
        let wp = |alt_m| Waypoint {
            pos: offset(target(), 5000.0, 0.0),
            alt_m,
        };
        let route = [
            wp(3000.0),
            wp(2500.0),
            wp(2000.0),
            Waypoint {
                pos: target(),
                alt_m: 300.0,
            },
        ];
        let mut inp = input(offset(target(), 0.0, -2000.0), 0.0, 0);
        inp.alt_m = 1900.0;
        let out = Guidance::new().step(&inp, &route, &p);
        assert_eq!((out.waypoint_index, out.reached), (3, Some(2)));
        assert!((out.bearing_deg - 90.0).abs() < 0.1, "{}", out.bearing_deg);
    }

    #[test]
    fn the_target_is_never_sequenced_past_and_flags_its_capture_circle() {
        let p = seek_params();
        let mut inp = input(offset(target(), 10.0, 0.0), 0.0, 0);
        inp.alt_m = 100.0; // below the target's altitude: still the target
        let out = Guidance::new().step(&inp, &route_to_target(), &p);
        assert_eq!((out.waypoint_index, out.reached), (0, None));
        assert!(out.in_target_capture);
        let out = Guidance::new().step(
            &input(offset(target(), 20.0, 0.0), 0.0, 0),
            &route_to_target(),
            &p,
        );
        assert!(!out.in_target_capture);
    }
}
