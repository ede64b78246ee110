//! Flight phases as one explicit state machine (thesis App. B stages):
//! PRELAUNCH → ASCENT → RELEASE → FREE FALL → DEPLOY → CONTROL ⇄ SPIRAL → FINAL → LANDED.
//! Only accepted fixes and ground commands move it; every move is returned as a `Transition`
//! so the caller can log it (STATUSTEXT) and fire relays.

use crate::gps::Fix;
use crate::guidance::{Nav, SteerCommand};
use crate::params::{Param, Params};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(u8)]
pub enum Phase {
    Prelaunch,
    Ascent,
    Release,
    FreeFall,
    Deploy,
    Control,
    Spiral,
    Final,
    Landed,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Prelaunch => "PRELAUNCH",
            Phase::Ascent => "ASCENT",
            Phase::Release => "RELEASE",
            Phase::FreeFall => "FREE_FALL",
            Phase::Deploy => "DEPLOY",
            Phase::Control => "CONTROL",
            Phase::Spiral => "SPIRAL",
            Phase::Final => "FINAL",
            Phase::Landed => "LANDED",
        }
    }

    pub fn from_u8(v: u8) -> Option<Phase> {
        use Phase::*;
        [
            Prelaunch, Ascent, Release, FreeFall, Deploy, Control, Spiral, Final, Landed,
        ]
        .get(v as usize)
        .copied()
    }
}

/// Why the phase changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reason {
    Climbing,
    CutAltitude,
    Command,
    Burst,
    Falling,
    DeployAltitude,
    CanopyOpen,
    Captured,
    DriftedOut,
    FinalHeight,
    Stationary,
}

impl Reason {
    pub fn text(self) -> &'static str {
        match self {
            Reason::Climbing => "climbing",
            Reason::CutAltitude => "cut-down altitude",
            Reason::Command => "ground command",
            Reason::Burst => "burst: sustained descent",
            Reason::Falling => "sustained descent",
            Reason::DeployAltitude => "deployment altitude",
            Reason::CanopyOpen => "canopy open",
            Reason::Captured => "inside capture radius",
            Reason::DriftedOut => "drifted out of capture",
            Reason::FinalHeight => "below final approach height",
            Reason::Stationary => "no vertical motion",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Transition {
    pub from: Phase,
    pub to: Phase,
    pub reason: Reason,
}

/// The phase and the timers its conditions need.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseMachine {
    phase: Phase,
    entered_ms: u32,
    launch_alt_m: Option<f32>,
    descent_since_ms: Option<u32>,
    still_since_ms: Option<u32>,
}

impl Default for PhaseMachine {
    fn default() -> Self {
        Self::new()
    }
}

/// The spiral is left only beyond this multiple of the capture radius, so that a spiral wider
/// than the capture circle does not chatter between SPIRAL and CONTROL.
const SPIRAL_EXIT_FACTOR: f32 = 2.0;

impl PhaseMachine {
    pub const fn new() -> Self {
        PhaseMachine {
            phase: Phase::Prelaunch,
            entered_ms: 0,
            launch_alt_m: None,
            descent_since_ms: None,
            still_since_ms: None,
        }
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Continues in `phase` after a reset (timers restart; the launch altitude is unknown,
    /// which only PRELAUNCH needs).
    pub fn resume(phase: Phase, now_ms: u32) -> Self {
        PhaseMachine {
            phase,
            entered_ms: now_ms,
            ..PhaseMachine::new()
        }
    }

    /// Ground command: back to PRELAUNCH for a new flight (clears a phase resumed after a
    /// reset that did not end in LANDED). Returns the transition unless already there.
    pub fn command_prelaunch(&mut self, now_ms: u32) -> Option<Transition> {
        let from = self.phase;
        if from == Phase::Prelaunch {
            return None;
        }
        *self = PhaseMachine::new();
        self.entered_ms = now_ms;
        Some(Transition {
            from,
            to: Phase::Prelaunch,
            reason: Reason::Command,
        })
    }

    fn go(&mut self, to: Phase, reason: Reason, now_ms: u32) -> Option<Transition> {
        let from = self.phase;
        self.phase = to;
        self.entered_ms = now_ms;
        Some(Transition { from, to, reason })
    }

    /// What the steering should do in this phase; `gps_ok` is false while the fix is stale or
    /// refused. With terminal guidance (GUIDE_MODE 1) FINAL keeps steering to the target.
    pub fn steer_command(&self, gps_ok: bool, p: &Params) -> SteerCommand {
        let terminal = p.get(Param::GuideMode) >= 0.5;
        match self.phase {
            Phase::Control if gps_ok => SteerCommand::Seek,
            Phase::Final if terminal && gps_ok => SteerCommand::Seek,
            Phase::Control => SteerCommand::SafeTurn,
            Phase::Final if terminal => SteerCommand::SafeTurn,
            Phase::Spiral | Phase::Final => SteerCommand::Spiral,
            _ => SteerCommand::Neutral,
        }
    }

    /// Ground command: cut down now. Refused (None) once past ASCENT.
    pub fn command_cutdown(&mut self, now_ms: u32) -> Option<Transition> {
        match self.phase {
            Phase::Prelaunch | Phase::Ascent => self.go(Phase::Release, Reason::Command, now_ms),
            _ => None,
        }
    }

    /// Ground command: deploy the parafoil now. Only while falling packed.
    pub fn command_deploy(&mut self, now_ms: u32) -> Option<Transition> {
        match self.phase {
            Phase::Release | Phase::FreeFall => self.go(Phase::Deploy, Reason::Command, now_ms),
            _ => None,
        }
    }

    /// Advances on an accepted fix. `nav` is this fix's guidance result; `ground_alt_m` the
    /// home (landing ground) altitude. At most one transition per fix.
    pub fn on_fix(
        &mut self,
        fix: &Fix,
        nav: &Nav,
        ground_alt_m: f32,
        p: &Params,
    ) -> Option<Transition> {
        let now = fix.time_ms;
        let held = |since: Option<u32>, secs: f32| matches!(since, Some(t) if now.wrapping_sub(t) as f32 >= secs * 1000.0);
        // Sustained sink (burst / release) and vertical stillness (landed) timers.
        if fix.climb_mps <= -p.get(Param::BurstVzMps) {
            self.descent_since_ms.get_or_insert(now);
        } else {
            self.descent_since_ms = None;
        }
        if fix.climb_mps.abs() < p.get(Param::LandVzMps) {
            self.still_since_ms.get_or_insert(now);
        } else {
            self.still_since_ms = None;
        }
        let falling = held(self.descent_since_ms, p.get(Param::BurstS));
        let still = held(self.still_since_ms, p.get(Param::LandS));
        let final_alt_m = ground_alt_m + p.get(Param::FinalAglM);

        match self.phase {
            Phase::Prelaunch => {
                let launch = *self.launch_alt_m.get_or_insert(fix.alt_m);
                if fix.alt_m < launch {
                    self.launch_alt_m = Some(fix.alt_m);
                } else if fix.alt_m >= launch + p.get(Param::LaunchClimbM) {
                    return self.go(Phase::Ascent, Reason::Climbing, now);
                }
                None
            }
            Phase::Ascent => {
                if fix.alt_m >= p.get(Param::CutAltM) {
                    self.go(Phase::Release, Reason::CutAltitude, now)
                } else if falling {
                    self.go(Phase::Release, Reason::Burst, now)
                } else {
                    None
                }
            }
            Phase::Release => falling.then(|| self.go(Phase::FreeFall, Reason::Falling, now))?,
            Phase::FreeFall => (fix.alt_m <= p.get(Param::DeployAltM))
                .then(|| self.go(Phase::Deploy, Reason::DeployAltitude, now))?,
            Phase::Deploy => {
                if now.wrapping_sub(self.entered_ms) as f32 >= p.get(Param::DeploySettleS) * 1000.0
                {
                    self.go(Phase::Control, Reason::CanopyOpen, now)
                } else {
                    None
                }
            }
            Phase::Control => {
                if fix.alt_m < final_alt_m {
                    self.go(Phase::Final, Reason::FinalHeight, now)
                } else if nav.in_target_capture && p.get(Param::GuideMode) < 0.5 {
                    self.go(Phase::Spiral, Reason::Captured, now)
                } else {
                    None
                }
            }
            Phase::Spiral => {
                if fix.alt_m < final_alt_m {
                    self.go(Phase::Final, Reason::FinalHeight, now)
                } else if !nav.on_target
                    || nav.distance_m > SPIRAL_EXIT_FACTOR * p.get(Param::CaptureM)
                {
                    self.go(Phase::Control, Reason::DriftedOut, now)
                } else {
                    None
                }
            }
            // Only this close to the ground: a thermal can hold a parafoil level higher up.
            Phase::Final => still.then(|| self.go(Phase::Landed, Reason::Stationary, now))?,
            Phase::Landed => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::GeoPoint;

    fn fix(t_s: u32, alt_m: f32, climb_mps: f32) -> Fix {
        Fix {
            time_ms: t_s * 1000,
            utc_ms: t_s * 1000,
            pos: GeoPoint::default(),
            alt_m,
            course_deg: 0.0,
            ground_speed_mps: 5.0,
            satellites: 8,
            climb_mps,
        }
    }

    fn nav(distance_m: f32, in_capture: bool) -> Nav {
        Nav {
            waypoint_index: 0,
            reached: None,
            bearing_deg: 0.0,
            distance_m,
            on_target: true,
            in_target_capture: in_capture,
        }
    }

    const GROUND: f32 = 300.0;

    /// The thesis's spiral over the target and below FINAL_AGL_M (GUIDE_MODE 0).
    fn thesis() -> Params {
        let mut p = Params::defaults();
        p.set(Param::GuideMode, 0.0).unwrap();
        p
    }

    #[test]
    fn terminal_guidance_never_spirals_and_steers_to_the_ground_unless_the_gps_is_lost() {
        let p = Params::defaults();
        let mut m = machine_in(Phase::Control);
        assert_eq!(
            m.on_fix(&fix(0, 2000.0, -4.0), &nav(10.0, true), GROUND, &p),
            None
        );
        let t = m
            .on_fix(&fix(1, GROUND + 300.0, -4.0), &nav(10.0, true), GROUND, &p)
            .unwrap();
        assert_eq!((t.to, t.reason), (Phase::Final, Reason::FinalHeight));
        assert_eq!(m.steer_command(true, &p), SteerCommand::Seek);
        assert_eq!(m.steer_command(false, &p), SteerCommand::SafeTurn);
    }

    fn machine_in(phase: Phase) -> PhaseMachine {
        PhaseMachine {
            phase,
            ..PhaseMachine::new()
        }
    }

    fn far() -> Nav {
        nav(5000.0, false)
    }

    #[test]
    fn leaves_prelaunch_once_climbed_above_the_launch_site() {
        let p = Params::defaults();
        let mut m = PhaseMachine::new();
        assert_eq!(m.on_fix(&fix(0, 300.0, 0.0), &far(), GROUND, &p), None);
        assert_eq!(m.on_fix(&fix(1, 349.0, 5.0), &far(), GROUND, &p), None);
        let t = m.on_fix(&fix(2, 350.0, 5.0), &far(), GROUND, &p).unwrap();
        assert_eq!(
            (t.from, t.to, t.reason),
            (Phase::Prelaunch, Phase::Ascent, Reason::Climbing)
        );
    }

    #[test]
    fn cuts_down_at_the_cut_down_altitude() {
        let p = Params::defaults();
        let mut m = machine_in(Phase::Ascent);
        assert_eq!(m.on_fix(&fix(0, 30479.0, 5.0), &far(), GROUND, &p), None);
        let t = m.on_fix(&fix(1, 30480.0, 5.0), &far(), GROUND, &p).unwrap();
        assert_eq!((t.to, t.reason), (Phase::Release, Reason::CutAltitude));
    }

    #[test]
    fn detects_burst_by_sustained_descent_then_enters_free_fall() {
        let p = Params::defaults();
        let mut m = machine_in(Phase::Ascent);
        for k in 0..5 {
            assert_eq!(
                m.on_fix(
                    &fix(k, 28000.0 - 30.0 * k as f32, -30.0),
                    &far(),
                    GROUND,
                    &p
                ),
                None
            );
        }
        let t = m
            .on_fix(&fix(5, 27850.0, -30.0), &far(), GROUND, &p)
            .unwrap();
        assert_eq!((t.to, t.reason), (Phase::Release, Reason::Burst));
        let t = m
            .on_fix(&fix(6, 27820.0, -30.0), &far(), GROUND, &p)
            .unwrap();
        assert_eq!((t.to, t.reason), (Phase::FreeFall, Reason::Falling));
    }

    #[test]
    fn a_brief_sink_during_ascent_is_not_a_burst() {
        let p = Params::defaults();
        let mut m = machine_in(Phase::Ascent);
        for k in 0..20 {
            let climb = if k % 4 == 0 { 5.0 } else { -8.0 };
            assert_eq!(m.on_fix(&fix(k, 20000.0, climb), &far(), GROUND, &p), None);
        }
    }

    #[test]
    fn deploys_parafoil_below_deployment_altitude() {
        let p = Params::defaults();
        let mut m = machine_in(Phase::FreeFall);
        assert_eq!(m.on_fix(&fix(0, 15241.0, -60.0), &far(), GROUND, &p), None);
        let t = m
            .on_fix(&fix(1, 15200.0, -60.0), &far(), GROUND, &p)
            .unwrap();
        assert_eq!((t.to, t.reason), (Phase::Deploy, Reason::DeployAltitude));
    }

    #[test]
    fn starts_steering_once_the_canopy_has_settled() {
        let p = Params::defaults();
        let mut m = machine_in(Phase::FreeFall);
        m.on_fix(&fix(100, 15000.0, -40.0), &far(), GROUND, &p)
            .unwrap();
        assert_eq!(m.on_fix(&fix(104, 14900.0, -5.0), &far(), GROUND, &p), None);
        let t = m
            .on_fix(&fix(105, 14895.0, -5.0), &far(), GROUND, &p)
            .unwrap();
        assert_eq!((t.to, t.reason), (Phase::Control, Reason::CanopyOpen));
        assert_eq!(m.steer_command(true, &p), SteerCommand::Seek);
        assert_eq!(m.steer_command(false, &p), SteerCommand::SafeTurn);
    }

    #[test]
    fn spirals_inside_the_capture_radius_and_leaves_when_drifted_out() {
        let p = thesis();
        let mut m = machine_in(Phase::Control);
        let t = m
            .on_fix(&fix(0, 2000.0, -4.0), &nav(10.0, true), GROUND, &p)
            .unwrap();
        assert_eq!((t.to, t.reason), (Phase::Spiral, Reason::Captured));
        assert_eq!(m.steer_command(true, &p), SteerCommand::Spiral);
        assert_eq!(
            m.on_fix(&fix(1, 1996.0, -4.0), &nav(25.0, false), GROUND, &p),
            None
        );
        let t = m
            .on_fix(&fix(2, 1992.0, -4.0), &nav(31.0, false), GROUND, &p)
            .unwrap();
        assert_eq!((t.to, t.reason), (Phase::Control, Reason::DriftedOut));
    }

    #[test]
    fn final_approach_below_the_final_height_then_landed_when_still() {
        let p = thesis();
        let mut m = machine_in(Phase::Spiral);
        let t = m
            .on_fix(&fix(0, GROUND + 304.0, -4.0), &nav(10.0, true), GROUND, &p)
            .unwrap();
        assert_eq!((t.to, t.reason), (Phase::Final, Reason::FinalHeight));
        assert_eq!(m.steer_command(true, &p), SteerCommand::Spiral);
        for k in 1..=10 {
            assert_eq!(
                m.on_fix(&fix(k, GROUND, 0.0), &far(), GROUND, &p),
                None,
                "{k}"
            );
        }
        let t = m.on_fix(&fix(11, GROUND, 0.0), &far(), GROUND, &p).unwrap();
        assert_eq!((t.to, t.reason), (Phase::Landed, Reason::Stationary));
        assert_eq!(m.steer_command(true, &p), SteerCommand::Neutral);
    }

    #[test]
    fn level_flight_in_a_thermal_above_the_final_height_is_not_a_landing() {
        let p = Params::defaults();
        let mut m = machine_in(Phase::Control);
        for k in 0..30 {
            assert_eq!(
                m.on_fix(&fix(k, 2000.0, 0.0), &far(), GROUND, &p),
                None,
                "{k}"
            );
        }
        assert_eq!(m.phase(), Phase::Control);
    }

    #[test]
    fn ground_commands_cut_down_and_deploy_only_in_their_phases() {
        let mut m = machine_in(Phase::Ascent);
        assert_eq!(m.command_deploy(0), None);
        let t = m.command_cutdown(0).unwrap();
        assert_eq!((t.to, t.reason), (Phase::Release, Reason::Command));
        assert_eq!(m.command_cutdown(1), None);
        let t = m.command_deploy(2).unwrap();
        assert_eq!((t.to, t.reason), (Phase::Deploy, Reason::Command));
    }

    #[test]
    fn a_ground_command_returns_any_phase_to_prelaunch() {
        let mut m = PhaseMachine::resume(Phase::FreeFall, 0);
        let t = m.command_prelaunch(5).unwrap();
        assert_eq!(
            (t.from, t.to, t.reason),
            (Phase::FreeFall, Phase::Prelaunch, Reason::Command)
        );
        assert_eq!(m.command_prelaunch(6), None);
    }

    #[test]
    fn the_packed_phases_hold_the_servo_neutral() {
        let p = Params::defaults();
        for ph in [
            Phase::Prelaunch,
            Phase::Ascent,
            Phase::Release,
            Phase::FreeFall,
            Phase::Deploy,
        ] {
            assert_eq!(
                machine_in(ph).steer_command(true, &p),
                SteerCommand::Neutral
            );
        }
    }
}
