//! The autopilot side of software in the loop: GPS fixes in, servo pulse out — the
//! same boundary the AVR main loop has. [`FirmwareAutopilot`] runs the firmware
//! crate's `guidance::Guidance::step` unchanged.

use super::geo::LocalFrame;
use super::gps::GpsFix;
use homeward_firmware::geo::GeoPoint;
use homeward_firmware::guidance::{Guidance, GuidanceInputs, SteerCommand, Waypoint};
use homeward_firmware::params::{Param, Params};

/// Anything that turns GPS fixes into a steering-servo pulse.
pub trait Autopilot {
    /// One fix delivered; returns the servo pulse to hold until the next one, µs.
    fn on_fix(&mut self, fix: &GpsFix) -> u16;
}

/// What the autopilot does below FINAL_AGL_M above the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinalApproach {
    /// The thesis's spiral mode (App. B.1/C): maximum turn down to the ground. The wind
    /// carries the spiral: the miss grows by about wind × FINAL_AGL_M / sink rate.
    Spiral,
    /// Keep seeking the target (circling it in the capture-less orbit the steering law flies).
    Seek,
}

/// The firmware's guidance with the flight-phase choice the thesis describes: seek
/// the active waypoint; spiral (maximum turn) inside the target's capture circle, and
/// below FINAL_AGL_M above the target as `final_approach` says. (The firmware crate
/// has no phase logic of its own yet; when it does, this adapter should call it.)
#[derive(Debug, Clone)]
pub struct FirmwareAutopilot {
    pub guidance: Guidance,
    pub params: Params,
    pub route: Vec<Waypoint>,
    pub frame: LocalFrame,
    pub target_alt_m: f64,
    pub final_approach: FinalApproach,
    in_capture: bool,
    /// Outputs of the last step, for logs.
    pub last_steer_deg: f32,
}

impl FirmwareAutopilot {
    /// Fly a route of `(north_m, east_m, alt_m)` waypoints in `frame`; the last is the
    /// target, on the ground at `target_alt_m`.
    pub fn with_route(
        frame: LocalFrame,
        route: &[(f64, f64, f64)],
        target_alt_m: f64,
        params: Params,
    ) -> Self {
        let route = route
            .iter()
            .map(|&(n, e, alt)| {
                let (lat, lon) = frame.to_geodetic(n, e);
                Waypoint {
                    pos: GeoPoint::from_deg(lat, lon),
                    alt_m: alt as f32,
                }
            })
            .collect();
        Self {
            guidance: Guidance::new(),
            params,
            route,
            frame,
            target_alt_m,
            final_approach: FinalApproach::Spiral,
            in_capture: false,
            last_steer_deg: 0.0,
        }
    }

    /// Fly to one target (north/east m in `frame`, altitude MSL of the ground there).
    pub fn to_target(
        frame: LocalFrame,
        target_north_m: f64,
        target_east_m: f64,
        target_alt_m: f64,
        params: Params,
    ) -> Self {
        let (lat, lon) = frame.to_geodetic(target_north_m, target_east_m);
        Self {
            guidance: Guidance::new(),
            params,
            route: vec![Waypoint {
                pos: GeoPoint::from_deg(lat, lon),
                alt_m: target_alt_m as f32,
            }],
            frame,
            target_alt_m,
            final_approach: FinalApproach::Spiral,
            in_capture: false,
            last_steer_deg: 0.0,
        }
    }
}

impl Autopilot for FirmwareAutopilot {
    fn on_fix(&mut self, fix: &GpsFix) -> u16 {
        let (lat, lon) = self.frame.to_geodetic(fix.north_m, fix.east_m);
        let final_alt = self.target_alt_m + f64::from(self.params.get(Param::FinalAglM));
        let spiral_low = self.final_approach == FinalApproach::Spiral && fix.alt_m < final_alt;
        let command = if self.in_capture || spiral_low {
            SteerCommand::Spiral
        } else {
            SteerCommand::Seek
        };
        let inputs = GuidanceInputs {
            // The firmware's millisecond clock wraps; so does this one.
            time_ms: (fix.time_s * 1000.0).round() as i64 as u32,
            pos: GeoPoint::from_deg(lat, lon),
            alt_m: fix.alt_m as f32,
            course_deg: fix.course_deg as f32,
            ground_speed_mps: fix.ground_speed_mps as f32,
            command,
        };
        let out = self.guidance.step(&inputs, &self.route, &self.params);
        self.in_capture = out.in_target_capture;
        self.last_steer_deg = out.steer_deg;
        out.servo_us
    }
}
