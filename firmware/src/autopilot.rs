//! The whole vehicle logic behind one façade: GPS validation, flight phases, guidance, relays,
//! mission, home and parameters. The AVR main loop feeds it bytes and a millisecond clock and
//! applies `outputs()` to the pins; the planner's simulator does the same with simulated fixes.

use crate::air::AirData;
use crate::gps::{Fix, FixFault, Gps, GpsEvent};
use crate::guidance::{
    open_loop_steer_deg, servo_us, Guidance, GuidanceInputs, GuidanceOutputs, Nav, PlanInput,
    Waypoint,
};
use crate::params::{Param, ParamError, Params};
use crate::phase::{Phase, PhaseMachine, Transition};
use crate::storage::{self, Eeprom, Mission};
use crate::terminal::Stage;

/// What the hardware should do now.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    pub servo_us: u16,
    pub cutdown_relay: bool,
    pub deploy_relay: bool,
}

/// Something the ground should hear about (sent as STATUSTEXT and friends by the link).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    Phase(Transition),
    WaypointReached(u16),
    GpsFault(FixFault),
    GpsStale,
    GpsRecovered,
    FlyingHome,
    NoHome,
    HomeSet,
    MissionActive(u16),
    /// Booted into a stored in-flight phase (the processor was reset mid-flight).
    Resumed(Phase),
}

/// Small FIFO of events; the oldest is dropped when full (the link drains it every loop).
#[derive(Clone, Debug)]
pub struct Events {
    buf: [Option<Event>; 8],
    head: u8,
    len: u8,
}

impl Events {
    const fn new() -> Self {
        Events {
            buf: [None; 8],
            head: 0,
            len: 0,
        }
    }

    fn push(&mut self, e: Event) {
        let cap = self.buf.len() as u8;
        if self.len == cap {
            self.head = (self.head + 1) % cap;
            self.len -= 1;
        }
        self.buf[((self.head + self.len) % cap) as usize] = Some(e);
        self.len += 1;
    }

    pub fn pop(&mut self) -> Option<Event> {
        if self.len == 0 {
            return None;
        }
        let e = self.buf[self.head as usize].take();
        self.head = (self.head + 1) % self.buf.len() as u8;
        self.len -= 1;
        e
    }
}

/// The mission, or the home point when no valid mission exists (a free function, so that the
/// guidance can be borrowed beside it).
fn route_of<'a>(mission: &'a Mission, home: &'a Option<Waypoint>) -> &'a [Waypoint] {
    if !mission.is_empty() {
        mission.items()
    } else {
        match home {
            Some(h) => core::slice::from_ref(h),
            None => &[],
        }
    }
}

/// Which relay a ground test drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relay {
    Cutdown,
    Deploy,
}

pub struct Autopilot {
    pub params: Params,
    pub gps: Gps,
    guidance: Guidance,
    phases: PhaseMachine,
    mission: Mission,
    home: Option<Waypoint>,
    /// The home taken from the first fix still has to be written to EEPROM (done in `tick`,
    /// outside the timed guidance step: an EEPROM byte takes 3.4 ms).
    home_unsaved: bool,
    /// The phase changed and must be stored (in `tick`, for the same reason as the home).
    phase_unsaved: bool,
    last_nav: Option<GuidanceOutputs>,
    servo_us: u16,
    cutdown_until_ms: Option<u32>,
    deploy_until_ms: Option<u32>,
    gps_ok: bool,
    last_fix_ms: Option<u32>,
    /// The last fix under canopy, for `plan` (the work that need not delay its servo).
    plan_input: Option<PlanInput>,
    stale_reported: bool,
    last_fault: Option<FixFault>,
    pub stale_events: u16,
    pub events: Events,
}

impl Autopilot {
    /// Starts from what the EEPROM holds: parameters (defaults if invalid), home and mission.
    pub fn boot<E: Eeprom>(e: &mut E) -> Self {
        let params = storage::load_params(e).unwrap_or_default();
        let home = storage::load_home(e);
        let mission = storage::load_mission(e);
        let mut ap = Autopilot {
            servo_us: servo_us(0.0, &params),
            params,
            gps: Gps::new(),
            guidance: Guidance::new(),
            phases: PhaseMachine::new(),
            mission,
            home,
            home_unsaved: false,
            phase_unsaved: false,
            last_nav: None,
            cutdown_until_ms: None,
            deploy_until_ms: None,
            gps_ok: false,
            last_fix_ms: None,
            plan_input: None,
            stale_reported: false,
            last_fault: None,
            stale_events: 0,
            events: Events::new(),
        };
        // A reset in flight must not start over in PRELAUNCH (which never deploys): continue
        // in the stored phase. A flight that ended (LANDED) starts the next one afresh.
        match storage::load_phase(e) {
            Some(Phase::Prelaunch) | Some(Phase::Landed) | None => {}
            Some(p) => {
                ap.phases = PhaseMachine::resume(p, 0);
                ap.events.push(Event::Resumed(p));
            }
        }
        ap.announce_route();
        ap
    }

    fn announce_route(&mut self) {
        if !self.mission.is_empty() {
            self.events
                .push(Event::MissionActive(self.mission.len() as u16));
        } else if self.home.is_some() {
            self.events.push(Event::FlyingHome);
        } else {
            self.events.push(Event::NoHome);
        }
    }

    pub fn phase(&self) -> Phase {
        self.phases.phase()
    }

    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    pub fn home(&self) -> Option<&Waypoint> {
        self.home.as_ref()
    }

    pub fn last_nav(&self) -> Option<&GuidanceOutputs> {
        self.last_nav.as_ref()
    }

    /// The wind and airspeed estimates.
    pub fn air(&self) -> &AirData {
        &self.guidance.air
    }

    /// The terminal guidance's stage while it steers (GUIDE_MODE 1, on the target leg).
    pub fn stage(&self) -> Option<Stage> {
        self.guidance.stage()
    }

    /// True while the last fix was accepted and is fresh.
    pub fn gps_ok(&self) -> bool {
        self.gps_ok
    }

    /// The route guidance flies: the mission, or the home point when no valid mission exists.
    pub fn route(&self) -> &[Waypoint] {
        route_of(&self.mission, &self.home)
    }

    /// Parses one GPS byte; returns a fix event when a GGA completes (step it with `on_gps_event`).
    pub fn gps_byte(&mut self, byte: u8, now_ms: u32) -> Option<GpsEvent> {
        self.gps.push(byte, now_ms, &self.params)
    }

    /// One guidance step: the phase machine and the steering act on an accepted fix only.
    pub fn on_gps_event(&mut self, ev: GpsEvent) {
        match ev {
            GpsEvent::Rejected(fault) => {
                self.gps_ok = false;
                if self.last_fault != Some(fault) {
                    self.last_fault = Some(fault);
                    self.events.push(Event::GpsFault(fault));
                }
                self.hold_open_loop();
            }
            GpsEvent::Accepted(fix) => {
                self.last_fault = None;
                if self.stale_reported {
                    self.stale_reported = false;
                    self.events.push(Event::GpsRecovered);
                }
                self.gps_ok = true;
                self.step_fix(&fix);
            }
        }
    }

    /// The guidance step proper, for a fix that passed validation (the simulator calls this).
    pub fn step_fix(&mut self, fix: &Fix) {
        self.last_fix_ms = Some(fix.time_ms);
        if self.home.is_none() && self.phases.phase() == Phase::Prelaunch {
            // No stored home: the launch site is the best fallback target we have.
            let h = Waypoint {
                pos: fix.pos,
                alt_m: fix.alt_m,
            };
            self.home = Some(h);
            self.home_unsaved = true;
            self.events.push(Event::HomeSet);
        }
        let ground_alt_m = self.home.map(|h| h.alt_m).unwrap_or(0.0);
        // Navigate, let the phase logic decide on this fix, then steer for the resulting phase
        // (so e.g. the spiral starts on the very fix that entered the capture circle).
        let nav = match route_of(&self.mission, &self.home) {
            [] => None,
            route => Some(
                self.guidance
                    .navigate(&fix.pos, fix.alt_m, route, &self.params),
            ),
        };
        if let Some(seq) = nav.and_then(|n| n.reached) {
            self.events.push(Event::WaypointReached(seq));
        }
        let transition = self.phases.on_fix(
            fix,
            nav.as_ref().unwrap_or(&Nav::NOWHERE),
            ground_alt_m,
            &self.params,
        );
        if let Some(t) = transition {
            self.on_transition(t, fix.time_ms);
        }
        let command = self.phases.steer_command(true, &self.params);
        let inputs = GuidanceInputs {
            time_ms: fix.time_ms,
            pos: fix.pos,
            alt_m: fix.alt_m,
            course_deg: fix.course_deg,
            ground_speed_mps: fix.ground_speed_mps,
            ground_alt_m,
            command,
        };
        let out = nav.map(|n| self.guidance.steer(&n, &inputs, &self.params));
        if matches!(
            self.phases.phase(),
            Phase::Control | Phase::Spiral | Phase::Final
        ) {
            // Under canopy: the wind fit learns from the fix in `plan`, after the servo is set.
            self.plan_input = Some(PlanInput {
                time_ms: fix.time_ms,
                course_deg: fix.course_deg,
                speed_mps: fix.ground_speed_mps,
                height_m: fix.alt_m - ground_alt_m,
            });
        }
        self.servo_us = match &out {
            Some(o) => o.servo_us,
            // No route: only the open-loop commands make sense.
            None => servo_us(open_loop_steer_deg(command, &self.params), &self.params),
        };
        self.last_nav = out;
    }

    fn on_transition(&mut self, t: Transition, now_ms: u32) {
        self.events.push(Event::Phase(t));
        self.phase_unsaved = true;
        let relay_ms = (self.params.get(Param::RelayS) * 1000.0) as u32;
        match t.to {
            Phase::Release => self.cutdown_until_ms = Some(now_ms.wrapping_add(relay_ms)),
            Phase::Deploy => {
                self.deploy_until_ms = Some(now_ms.wrapping_add(relay_ms));
                self.guidance.restart();
            }
            _ => {}
        }
    }

    fn hold_open_loop(&mut self) {
        let cmd = self.phases.steer_command(false, &self.params);
        self.servo_us = servo_us(open_loop_steer_deg(cmd, &self.params), &self.params);
    }

    /// A fix's work that its servo command need not wait for is pending (see `plan`).
    pub fn plan_pending(&self) -> bool {
        self.plan_input.is_some()
    }

    /// The rest of the last fix's work, after its step has set the servo: the wind fit
    /// learns from it. `tick` runs it when the main loop has not (the AVR runs and times it
    /// on its own).
    #[inline(never)]
    pub fn plan(&mut self) {
        if let Some(f) = self.plan_input.take() {
            self.guidance.plan(&f, &self.params);
        }
    }

    /// Periodic housekeeping (every main-loop pass): the pending `plan`, stale-fix detection,
    /// relay timing and deferred EEPROM writes.
    pub fn tick<E: Eeprom>(&mut self, now_ms: u32, e: &mut E) -> Outputs {
        self.plan();
        if self.home_unsaved {
            self.home_unsaved = false;
            if let Some(h) = self.home {
                storage::save_home(e, &h);
            }
        }
        if self.phase_unsaved {
            self.phase_unsaved = false;
            storage::save_phase(e, self.phases.phase());
        }
        let stale_ms = (self.params.get(Param::GpsStaleS) * 1000.0) as u32;
        let stale = matches!(self.last_fix_ms, Some(t) if now_ms.wrapping_sub(t) > stale_ms);
        if stale {
            if !self.stale_reported {
                self.stale_reported = true;
                self.stale_events = self.stale_events.saturating_add(1);
                self.events.push(Event::GpsStale);
            }
            self.gps_ok = false;
            self.hold_open_loop();
        }
        self.outputs(now_ms)
    }

    pub fn outputs(&self, now_ms: u32) -> Outputs {
        let on =
            |until: Option<u32>| matches!(until, Some(t) if (t.wrapping_sub(now_ms) as i32) > 0);
        Outputs {
            servo_us: self.servo_us,
            cutdown_relay: on(self.cutdown_until_ms),
            deploy_relay: on(self.deploy_until_ms),
        }
    }

    /// Ground command: cut down. False when the phase does not allow it.
    pub fn command_cutdown(&mut self, now_ms: u32) -> bool {
        let t = self.phases.command_cutdown(now_ms);
        self.commanded(t, now_ms)
    }

    /// Ground command: deploy the parafoil. False when the phase does not allow it.
    pub fn command_deploy(&mut self, now_ms: u32) -> bool {
        let t = self.phases.command_deploy(now_ms);
        self.commanded(t, now_ms)
    }

    /// Ground command: start over in PRELAUNCH (e.g. after a bench test left a flight phase
    /// stored). False when already in PRELAUNCH.
    pub fn command_prelaunch(&mut self, now_ms: u32) -> bool {
        let t = self.phases.command_prelaunch(now_ms);
        if t.is_some() {
            self.cutdown_until_ms = None;
            self.deploy_until_ms = None;
        }
        self.commanded(t, now_ms)
    }

    /// Acts on the transition a ground command made, if the phase allowed one.
    fn commanded(&mut self, t: Option<Transition>, now_ms: u32) -> bool {
        match t {
            Some(t) => {
                self.on_transition(t, now_ms);
                true
            }
            None => false,
        }
    }

    /// Ground test of a relay (PRELAUNCH only, so a test can never release in flight).
    pub fn relay_test(&mut self, relay: Relay, on: bool, now_ms: u32) -> bool {
        if self.phases.phase() != Phase::Prelaunch {
            return false;
        }
        let until =
            on.then(|| now_ms.wrapping_add((self.params.get(Param::RelayS) * 1000.0) as u32));
        match relay {
            Relay::Cutdown => self.cutdown_until_ms = until,
            Relay::Deploy => self.deploy_until_ms = until,
        }
        true
    }

    /// Sets and persists the home point.
    pub fn set_home<E: Eeprom>(&mut self, home: Waypoint, e: &mut E) {
        storage::save_home(e, &home);
        self.home = Some(home);
        self.home_unsaved = false;
        self.events.push(Event::HomeSet);
    }

    /// Current position as a home candidate (for MAV_CMD_DO_SET_HOME with param1 = 1).
    pub fn here(&self) -> Option<Waypoint> {
        self.gps.last_fix().map(|f| Waypoint {
            pos: f.pos,
            alt_m: f.alt_m,
        })
    }

    /// Sets and persists a parameter.
    pub fn set_param<E: Eeprom>(&mut self, p: Param, v: f32, e: &mut E) -> Result<(), ParamError> {
        self.params.set(p, v)?;
        storage::save_params(e, &self.params);
        Ok(())
    }

    /// Makes a freshly committed mission the route.
    pub fn install_mission(&mut self, m: Mission) {
        self.mission = m;
        self.guidance.restart();
        self.announce_route();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::GeoPoint;
    use crate::storage::{MissionWriter, RamEeprom};

    fn fix(t_s: u32, pos: GeoPoint, alt_m: f32, climb: f32, course: f32) -> Fix {
        Fix {
            time_ms: t_s * 1000,
            utc_ms: t_s * 1000,
            pos,
            alt_m,
            course_deg: course,
            ground_speed_mps: 8.0,
            satellites: 8,
            climb_mps: climb,
        }
    }

    fn phases_seen(ap: &mut Autopilot) -> std::vec::Vec<Phase> {
        let mut v = std::vec::Vec::new();
        while let Some(e) = ap.events.pop() {
            if let Event::Phase(t) = e {
                v.push(t.to);
            }
        }
        v
    }

    extern crate std;

    const TARGET: (f64, f64) = (36.2, -97.1);

    /// An autopilot with home at TARGET, flown through the public path (cut down, fall,
    /// deploy, settle) into CONTROL 11 km south of the target; the last fix was at t = 13 s,
    /// flying `course_deg`.
    fn in_control(e: &mut RamEeprom, course_deg: f32) -> Autopilot {
        in_control_with(e, course_deg, 1.0)
    }

    /// `in_control` with GUIDE_MODE set first.
    fn in_control_with(e: &mut RamEeprom, course_deg: f32, guide_mode: f32) -> Autopilot {
        let mut ap = Autopilot::boot(e);
        ap.set_param(Param::GuideMode, guide_mode, e).unwrap();
        let target = GeoPoint::from_deg(TARGET.0, TARGET.1);
        ap.set_home(
            Waypoint {
                pos: target,
                alt_m: 300.0,
            },
            e,
        );
        let far = GeoPoint::from_deg(TARGET.0 - 0.1, TARGET.1);
        assert!(ap.command_cutdown(0));
        for k in 0..7 {
            ap.step_fix(&fix(k, far, 20000.0 - 50.0 * k as f32, -50.0, 0.0));
        }
        assert!(ap.command_deploy(7000));
        for k in 8..14 {
            ap.step_fix(&fix(k, far, 10000.0 - 5.0 * k as f32, -5.0, course_deg));
        }
        assert_eq!(ap.phase(), Phase::Control);
        ap
    }

    #[test]
    fn with_no_mission_the_route_is_the_launch_site() {
        let mut e = RamEeprom::default();
        let mut ap = Autopilot::boot(&mut e);
        assert!(ap.route().is_empty());
        let launch = GeoPoint::from_deg(36.1, -97.1);
        ap.step_fix(&fix(0, launch, 300.0, 0.0, 0.0));
        assert_eq!(
            ap.route(),
            &[Waypoint {
                pos: launch,
                alt_m: 300.0
            }]
        );
        // ... and it is stored by the next tick, so a reboot keeps it.
        ap.tick(100, &mut e);
        assert_eq!(Autopilot::boot(&mut e).home().map(|h| h.pos), Some(launch));
    }

    #[test]
    fn a_complete_mission_replaces_the_home_route() {
        let mut e = RamEeprom::default();
        let mut ap = Autopilot::boot(&mut e);
        let w = MissionWriter::begin(&mut e, ap.mission(), 2).unwrap();
        let a = Waypoint {
            pos: GeoPoint::from_deg(36.2, -97.0),
            alt_m: 2000.0,
        };
        let b = Waypoint {
            pos: GeoPoint::from_deg(36.3, -97.0),
            alt_m: 300.0,
        };
        w.write_item(&mut e, 0, &a);
        w.write_item(&mut e, 1, &b);
        ap.install_mission(w.commit(&mut e));
        assert_eq!(ap.route(), &[a, b]);
    }

    #[test]
    fn a_mission_uploaded_on_the_pad_is_flown_from_its_first_waypoint_after_deployment() {
        // On the pad the vehicle is below every waypoint: guidance skips them all by
        // altitude. The canopy opening starts the route again, from where it is.
        let mut e = RamEeprom::default();
        let mut ap = Autopilot::boot(&mut e);
        let pad = GeoPoint::from_deg(36.0, -97.1);
        let route = [(36.1, 3000.0_f32), (36.15, 2000.0), (36.2, 600.0)];
        let w = MissionWriter::begin(&mut e, ap.mission(), route.len()).unwrap();
        for (i, &(lat, alt_m)) in route.iter().enumerate() {
            let wp = Waypoint {
                pos: GeoPoint::from_deg(lat, -97.1),
                alt_m,
            };
            w.write_item(&mut e, i, &wp);
        }
        ap.install_mission(w.commit(&mut e));
        ap.step_fix(&fix(0, pad, 300.0, 0.0, 0.0));
        assert_eq!(ap.last_nav().map(|n| n.waypoint_index), Some(2));
        // Up, cut down, fall, deploy at 4 km: the first waypoint is active again.
        assert!(ap.command_cutdown(1000));
        for k in 1..7 {
            ap.step_fix(&fix(k, pad, 5000.0 - 50.0 * k as f32, -50.0, 0.0));
        }
        assert!(ap.command_deploy(7000));
        ap.step_fix(&fix(8, pad, 4000.0, -5.0, 0.0));
        assert_eq!(ap.last_nav().map(|n| n.waypoint_index), Some(0));
    }

    #[test]
    fn flies_a_whole_descent_with_relays_firing_at_their_altitudes() {
        let mut e = RamEeprom::default();
        let mut ap = Autopilot::boot(&mut e);
        let pos = GeoPoint::from_deg(36.1, -97.1);
        let target = GeoPoint::from_deg(36.2, -97.1);
        ap.set_home(
            Waypoint {
                pos: target,
                alt_m: 300.0,
            },
            &mut e,
        );
        let mut t = 0;
        let mut step = |ap: &mut Autopilot, alt: f32, climb: f32, _e: &mut RamEeprom| {
            ap.step_fix(&fix(t, pos, alt, climb, 180.0));
            t += 1;
            ap.outputs(t * 1000 - 999)
        };
        step(&mut ap, 300.0, 0.0, &mut e);
        step(&mut ap, 400.0, 5.0, &mut e);
        assert_eq!(ap.phase(), Phase::Ascent);
        let out = step(&mut ap, 30500.0, 5.0, &mut e);
        assert_eq!(ap.phase(), Phase::Release);
        assert!(out.cutdown_relay && !out.deploy_relay);
        assert_eq!(out.servo_us, 1500);
        for k in 0..7 {
            step(&mut ap, 30000.0 - 50.0 * k as f32, -50.0, &mut e);
        }
        assert_eq!(ap.phase(), Phase::FreeFall);
        let out = step(&mut ap, 15000.0, -50.0, &mut e);
        assert_eq!(ap.phase(), Phase::Deploy);
        assert!(out.deploy_relay);
        for k in 0..6 {
            step(&mut ap, 14900.0 - 5.0 * k as f32, -5.0, &mut e);
        }
        assert_eq!(ap.phase(), Phase::Control);
        // Flying south with the target due north: a full right turn is commanded.
        let out = step(&mut ap, 14000.0, -5.0, &mut e);
        assert_eq!(out.servo_us, 2000);
        assert_eq!(
            phases_seen(&mut ap),
            [
                Phase::Ascent,
                Phase::Release,
                Phase::FreeFall,
                Phase::Deploy,
                Phase::Control
            ]
        );
    }

    #[test]
    fn a_stale_fix_in_control_holds_the_gentle_safe_turn() {
        let mut e = RamEeprom::default();
        let mut ap = in_control(&mut e, 90.0);
        let out = ap.tick(13_500, &mut e);
        assert_ne!(out.servo_us, 1600);
        let out = ap.tick(17_001, &mut e);
        assert!(!ap.gps_ok());
        assert_eq!(out.servo_us, 1600, "SAFE_STEER 5° of 25° → 1500 + 100 µs");
    }

    #[test]
    fn the_spiral_starts_on_the_fix_that_enters_the_capture_circle() {
        let mut e = RamEeprom::default();
        let mut ap = in_control_with(&mut e, 0.0, 0.0);
        // The fix that ended DEPLOY already steered: flying north straight at the target → trim.
        assert_eq!(ap.outputs(13_500).servo_us, 1500);
        // Flying west 10 m south of the target: inside 15.24 m → SPIRAL, full right at once.
        let near = GeoPoint::from_deg(TARGET.0 - 10.0 / 111_195.0, TARGET.1);
        ap.step_fix(&fix(14, near, 9900.0, -5.0, 270.0));
        assert_eq!(ap.phase(), Phase::Spiral);
        assert_eq!(ap.outputs(14_500).servo_us, 2000);
    }

    #[test]
    fn a_refused_fix_in_control_turns_gently_and_changes_nothing_else() {
        let mut e = RamEeprom::default();
        let mut ap = in_control(&mut e, 90.0);
        while ap.events.pop().is_some() {}
        ap.on_gps_event(GpsEvent::Rejected(FixFault::FrozenAltitude));
        assert_eq!(ap.phase(), Phase::Control);
        assert!(!ap.gps_ok());
        assert_eq!(ap.outputs(14_500).servo_us, 1600);
        assert_eq!(
            ap.events.pop(),
            Some(Event::GpsFault(FixFault::FrozenAltitude))
        );
        // The same fault again is not reported twice.
        ap.on_gps_event(GpsEvent::Rejected(FixFault::FrozenAltitude));
        assert_eq!(ap.events.pop(), None);
    }

    #[test]
    fn a_reset_mid_flight_resumes_the_stored_phase_and_says_so() {
        let mut e = RamEeprom::default();
        let mut ap = in_control(&mut e, 0.0);
        ap.tick(13_500, &mut e); // stores the phase
        let mut rebooted = Autopilot::boot(&mut e);
        assert_eq!(rebooted.phase(), Phase::Control);
        assert_eq!(rebooted.events.pop(), Some(Event::Resumed(Phase::Control)));
    }

    #[test]
    fn after_landing_the_next_boot_starts_in_prelaunch() {
        let mut e = RamEeprom::default();
        storage::save_phase(&mut e, Phase::Landed);
        assert_eq!(Autopilot::boot(&mut e).phase(), Phase::Prelaunch);
    }

    #[test]
    fn the_prelaunch_command_clears_a_stored_flight_phase() {
        let mut e = RamEeprom::default();
        storage::save_phase(&mut e, Phase::FreeFall);
        let mut ap = Autopilot::boot(&mut e);
        assert_eq!(ap.phase(), Phase::FreeFall);
        assert!(ap.command_prelaunch(100));
        ap.tick(200, &mut e);
        assert_eq!(Autopilot::boot(&mut e).phase(), Phase::Prelaunch);
    }

    #[test]
    fn relay_tests_only_work_on_the_ground() {
        let mut e = RamEeprom::default();
        let mut ap = Autopilot::boot(&mut e);
        assert!(ap.relay_test(Relay::Deploy, true, 0));
        assert!(ap.outputs(100).deploy_relay);
        assert!(!ap.outputs(8000).deploy_relay);
        assert!(ap.command_cutdown(9000));
        assert!(!ap.relay_test(Relay::Deploy, true, 9100));
    }
}
