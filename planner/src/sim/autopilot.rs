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

/// The firmware's guidance with the flight-phase choice the thesis describes: seek
/// the active waypoint; spiral (maximum turn) inside the target's capture circle and
/// below FINAL_AGL_M above the target (thesis App. B.1/C).
#[derive(Debug, Clone)]
pub struct FirmwareAutopilot {
    pub guidance: Guidance,
    pub params: Params,
    pub route: Vec<Waypoint>,
    pub frame: LocalFrame,
    pub target_alt_m: f64,
    in_capture: bool,
    /// Outputs of the last step, for logs.
    pub last_steer_deg: f32,
}

impl FirmwareAutopilot {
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
            in_capture: false,
            last_steer_deg: 0.0,
        }
    }
}

impl Autopilot for FirmwareAutopilot {
    fn on_fix(&mut self, fix: &GpsFix) -> u16 {
        let (lat, lon) = self.frame.to_geodetic(fix.north_m, fix.east_m);
        let final_alt = self.target_alt_m + f64::from(self.params.get(Param::FinalAglM));
        let command = if self.in_capture || fix.alt_m < final_alt {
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
