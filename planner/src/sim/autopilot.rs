//! The autopilot side of software in the loop: GPS fixes in, servo pulse and relays out,
//! the same boundary the AVR main loop has. [`FirmwareAutopilot`] runs the firmware
//! crate's `autopilot::Autopilot` façade unchanged: its GPS validation, flight phases,
//! guidance step, relays, mission and parameters.

use super::gps::GpsFix;
use crate::geo::{LocalFrame, Ne};
use homeward_firmware::autopilot::{Autopilot, Event, Outputs};
use homeward_firmware::geo::GeoPoint;
use homeward_firmware::gps::Fix;
use homeward_firmware::guidance::Waypoint;
use homeward_firmware::params::Params;
use homeward_firmware::phase::Phase;
use homeward_firmware::storage::{save_params, MissionWriter, RamEeprom};
use std::fmt::Write;
use thiserror::Error;

/// Anything that flies on GPS fixes.
pub trait SitlAutopilot {
    /// One fix arrives at `t_s`.
    fn on_fix(&mut self, t_s: f64, fix: &GpsFix);
    /// What the pins say at `t_s` (called every model step).
    fn outputs(&mut self, t_s: f64) -> Outputs;
}

/// How fixes reach the firmware.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FixFeed {
    /// As NMEA RMC + GGA bytes through the firmware's parser and fix validation (the
    /// frozen-altitude, jump and range checks): what the AVR sees on its GPS UART.
    Nmea,
    /// Straight into `Autopilot::step_fix`, skipping parsing and validation: several
    /// times faster, for large ensembles without GPS faults.
    Direct,
    /// As NMEA until the canopy opens, directly after: the validation sees the packed
    /// fall from burst, where the EM-406A's altitude freeze happens (above 23.7 km), at
    /// the cost of a few hundred parsed fixes per run.
    NmeaWhilePacked,
}

#[derive(Debug, Error, PartialEq)]
pub enum AutopilotSetupError {
    #[error("route of {0} waypoints does not fit the firmware's mission store")]
    RouteTooLong(usize),
    #[error("the firmware refused the release command in phase {0}")]
    Release(&'static str),
}

/// The firmware's autopilot booted from a RAM EEPROM holding the parameters, the target
/// as home, and the route as its mission; released from the balloon at construction.
pub struct FirmwareAutopilot {
    pub firmware: Autopilot,
    pub eeprom: RamEeprom,
    pub frame: LocalFrame,
    pub feed: FixFeed,
    /// Every event the firmware raised, in order (phase changes, faults, waypoints).
    pub events: Vec<Event>,
    last_alt: Option<(f64, f32)>,
    line: String,
}

impl FirmwareAutopilot {
    /// `route` is `(north_m, east_m, alt_m)` in `frame`, the target last.
    pub fn released(
        frame: LocalFrame,
        route: &[(f64, f64, f64)],
        params: Params,
        feed: FixFeed,
        t_s: f64,
    ) -> Result<Self, AutopilotSetupError> {
        let to_wp = |&(n, e, alt): &(f64, f64, f64)| {
            let (lat, lon) = frame.to_geo(Ne {
                north_m: n,
                east_m: e,
            });
            Waypoint {
                pos: GeoPoint::from_deg(lat, lon),
                alt_m: alt as f32,
            }
        };
        let mut eeprom = RamEeprom([0xff; 4096]);
        save_params(&mut eeprom, &params);
        let mut fw = Autopilot::boot(&mut eeprom);
        if let Some(target) = route.last() {
            fw.set_home(to_wp(target), &mut eeprom);
        }
        let writer = MissionWriter::begin(&mut eeprom, fw.mission(), route.len())
            .ok_or(AutopilotSetupError::RouteTooLong(route.len()))?;
        for (i, w) in route.iter().enumerate() {
            writer.write_item(&mut eeprom, i, &to_wp(w));
        }
        let mission = writer.commit(&mut eeprom);
        fw.install_mission(mission);
        if !fw.command_cutdown(ms(t_s)) {
            return Err(AutopilotSetupError::Release(fw.phase().name()));
        }
        let mut ap = Self {
            firmware: fw,
            eeprom,
            frame,
            feed,
            events: Vec::new(),
            last_alt: None,
            line: String::with_capacity(96),
        };
        ap.drain_events();
        Ok(ap)
    }

    fn drain_events(&mut self) {
        while let Some(e) = self.firmware.events.pop() {
            self.events.push(e);
        }
    }

    fn feed_nmea(&mut self, t_s: f64, fix: &GpsFix) {
        let (lat, lon) = self.frame.to_geo(Ne {
            north_m: fix.north_m,
            east_m: fix.east_m,
        });
        let now = ms(t_s);
        let utc = (fix.time_s * 100.0).round() as u64; // centiseconds since start
        let (h, m, s, cs) = (
            (utc / 360_000) % 24,
            (utc / 6000) % 60,
            (utc / 100) % 60,
            utc % 100,
        );
        let time = format!("{h:02}{m:02}{s:02}.{cs:02}");
        let (lat_s, ns) = nmea_coord(lat, 2, 'N', 'S');
        let (lon_s, ew) = nmea_coord(lon, 3, 'E', 'W');
        let knots = fix.ground_speed_mps * 3600.0 / 1852.0;
        for body in [
            format!(
                "GPRMC,{time},A,{lat_s},{ns},{lon_s},{ew},{knots:.2},{:.1},141226,,,A",
                fix.course_deg
            ),
            format!(
                "GPGGA,{time},{lat_s},{ns},{lon_s},{ew},1,08,0.9,{:.1},M,0.0,M,,",
                fix.alt_m
            ),
        ] {
            self.line.clear();
            let sum = body.bytes().fold(0u8, |a, b| a ^ b);
            let _ = write!(self.line, "${body}*{sum:02X}\r\n");
            for b in self.line.clone().bytes() {
                if let Some(ev) = self.firmware.gps_byte(b, now) {
                    self.firmware.on_gps_event(ev);
                }
            }
        }
    }

    fn feed_direct(&mut self, t_s: f64, fix: &GpsFix) {
        let (lat, lon) = self.frame.to_geo(Ne {
            north_m: fix.north_m,
            east_m: fix.east_m,
        });
        let alt = fix.alt_m as f32;
        // Climb from the previous fix, as the firmware's validator derives it.
        let climb = match self.last_alt {
            Some((t0, a0)) if fix.time_s > t0 => (alt - a0) / (fix.time_s - t0) as f32,
            _ => 0.0,
        };
        self.last_alt = Some((fix.time_s, alt));
        self.firmware.step_fix(&Fix {
            time_ms: ms(t_s),
            utc_ms: ms(fix.time_s),
            pos: GeoPoint::from_deg(lat, lon),
            alt_m: alt,
            course_deg: fix.course_deg as f32,
            ground_speed_mps: fix.ground_speed_mps as f32,
            satellites: 8,
            climb_mps: climb,
        });
    }
}

impl SitlAutopilot for FirmwareAutopilot {
    fn on_fix(&mut self, t_s: f64, fix: &GpsFix) {
        match self.feed {
            FixFeed::Nmea => self.feed_nmea(t_s, fix),
            FixFeed::Direct => self.feed_direct(t_s, fix),
            FixFeed::NmeaWhilePacked if self.firmware.phase() < Phase::Deploy => {
                self.feed_nmea(t_s, fix)
            }
            FixFeed::NmeaWhilePacked => self.feed_direct(t_s, fix),
        }
        self.drain_events();
    }

    fn outputs(&mut self, t_s: f64) -> Outputs {
        let out = self.firmware.tick(ms(t_s), &mut self.eeprom);
        self.drain_events();
        out
    }
}

/// The firmware's millisecond clock (it wraps, and so does this).
fn ms(t_s: f64) -> u32 {
    round_half_away(t_s * 1000.0) as u32
}

/// `x.round() as i64`, inline: `f64::round` is a libm call on baseline x86-64, and this
/// runs every model step. Truncate, then step away from zero when the dropped fraction
/// (exact in f64) is at least a half.
fn round_half_away(x: f64) -> i64 {
    let i = x as i64;
    let frac = x - i as f64;
    if frac >= 0.5 {
        i.saturating_add(1)
    } else if frac <= -0.5 {
        i.saturating_sub(1)
    } else {
        i
    }
}

/// `ddmm.mmmmm` / `dddmm.mmmmm` and the hemisphere letter.
fn nmea_coord(deg: f64, width: usize, pos: char, neg: char) -> (String, char) {
    let a = deg.abs();
    let mut d = a.trunc();
    let mut minutes = (a - d) * 60.0;
    if (minutes * 1e5).round() >= 60.0 * 1e5 {
        d += 1.0;
        minutes = 0.0;
    }
    (
        format!("{:0w$}{:08.5}", d as u32, minutes, w = width),
        if deg < 0.0 { neg } else { pos },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inline_rounding_is_f64_round() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            2.5,
            0.499_999_999_999_999_94,
            -0.499_999_999_999_999_94,
            4_503_599_627_370_495.5,
            4_503_599_627_370_497.0,
            9.3e18,
            -9.3e18,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE,
        ];
        // Model-step times in ms (steps of 0.25 s and 1/60 s) and their neighbours.
        for k in 0..200_000u32 {
            let t = f64::from(k);
            for x in [t * 250.0, t * 1000.0 / 60.0, t * 0.1 * 1000.0] {
                xs.extend([x, f64::from_bits(x.to_bits() + 1), -x]);
                if x > 0.0 {
                    xs.push(f64::from_bits(x.to_bits() - 1));
                }
            }
            xs.push(f64::from(k) + 0.5);
            xs.push(f64::from(k) - 0.5);
        }
        for x in xs {
            assert_eq!(round_half_away(x), x.round() as i64, "{x:e}");
        }
    }

    #[test]
    fn nmea_coordinates_are_degrees_and_decimal_minutes() {
        assert_eq!(
            nmea_coord(36.132332, 2, 'N', 'S'),
            ("3607.93992".to_string(), 'N')
        );
        assert_eq!(
            nmea_coord(-97.081171, 3, 'E', 'W'),
            ("09704.87026".to_string(), 'W')
        );
    }
}
