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
    line: Vec<u8>,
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
            line: Vec::with_capacity(96),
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
        let knots = fix.ground_speed_mps * 3600.0 / 1852.0;
        // The two sentences are written by hand (a fixed layout; the same text as
        // `format!` would give): formatting was most of the packed fall's cost.
        let mut line = std::mem::take(&mut self.line);
        for rmc in [true, false] {
            line.clear();
            line.extend_from_slice(if rmc { b"$GPRMC," } else { b"$GPGGA," });
            for (v, width) in [
                ((utc / 360_000) % 24, 2),
                ((utc / 6000) % 60, 2),
                ((utc / 100) % 60, 2),
            ] {
                push_uint(&mut line, v, width);
            }
            line.push(b'.');
            push_uint(&mut line, utc % 100, 2);
            line.extend_from_slice(if rmc { &b",A,"[..] } else { b"," });
            push_nmea_coord(&mut line, lat, 2, b'N', b'S');
            line.push(b',');
            push_nmea_coord(&mut line, lon, 3, b'E', b'W');
            if rmc {
                line.push(b',');
                push_fixed(&mut line, knots, 2, 0);
                line.push(b',');
                push_fixed(&mut line, fix.course_deg, 1, 0);
                line.extend_from_slice(b",141226,,,A");
            } else {
                line.extend_from_slice(b",1,08,0.9,");
                push_fixed(&mut line, fix.alt_m, 1, 0);
                line.extend_from_slice(b",M,0.0,M,,");
            }
            let sum = line.iter().skip(1).fold(0u8, |a, b| a ^ b);
            line.push(b'*');
            for nibble in [sum >> 4, sum & 0xf] {
                line.push(b"0123456789ABCDEF"[usize::from(nibble)]);
            }
            line.extend_from_slice(b"\r\n");
            for &b in &line {
                if let Some(ev) = self.firmware.gps_byte(b, now) {
                    self.firmware.on_gps_event(ev);
                }
            }
        }
        self.line = line;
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

/// `ddmm.mmmmm` / `dddmm.mmmmm`, a comma and the hemisphere letter.
fn push_nmea_coord(out: &mut Vec<u8>, deg: f64, width: usize, pos: u8, neg: u8) {
    let a = deg.abs();
    let mut d = a.trunc();
    let mut minutes = (a - d) * 60.0;
    if (minutes * 1e5).round() >= 60.0 * 1e5 {
        d += 1.0;
        minutes = 0.0;
    }
    push_uint(out, u64::from(d as u32), width);
    push_fixed(out, minutes, 5, 8);
    out.push(b',');
    out.push(if deg < 0.0 { neg } else { pos });
}

/// `v` in decimal, zero-padded to `width` digits.
fn push_uint(out: &mut Vec<u8>, v: u64, width: usize) {
    let mut digits = [0u8; 20];
    let (mut n, mut i) = (v, digits.len());
    loop {
        i -= 1;
        digits[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    for _ in digits.len() - i..width {
        out.push(b'0');
    }
    out.extend_from_slice(&digits[i..]);
}

/// `x` as `{x:0width$.prec$}` formats it (`prec` ≤ 9). Rust rounds the exact binary
/// value, halves to even; `x`·10^prec in f64 is within half an ulp of that value, so
/// when it is not within a few ulps of a half the rounding is decided here, and
/// otherwise (and for negative or huge values) the formatter does it.
fn push_fixed(out: &mut Vec<u8>, x: f64, prec: u32, width: usize) {
    let scale = 10u64.pow(prec);
    let y = x * scale as f64;
    let whole = y.floor();
    let d = y - whole;
    let doubt = y * f64::EPSILON * 4.0 + f64::MIN_POSITIVE;
    if !(x.is_sign_positive() && y < 1e15 && (d - 0.5).abs() > doubt) {
        out.extend_from_slice(format!("{x:0width$.p$}", p = prec as usize).as_bytes());
        return;
    }
    let n = whole as u64 + u64::from(d > 0.5);
    let int_digits = (n / scale).checked_ilog10().unwrap_or(0) as usize + 1;
    let len = int_digits + 1 + prec as usize;
    push_uint(
        out,
        n / scale,
        (width.saturating_sub(len) + int_digits).max(1),
    );
    out.push(b'.');
    push_uint(out, n % scale, prec as usize);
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
        let coord = |deg, width, pos, neg| {
            let mut s = Vec::new();
            push_nmea_coord(&mut s, deg, width, pos, neg);
            String::from_utf8(s).unwrap()
        };
        assert_eq!(coord(36.132332, 2, b'N', b'S'), "3607.93992,N");
        assert_eq!(coord(-97.081171, 3, b'E', b'W'), "09704.87026,W");
        assert_eq!(coord(39.999_999_999, 2, b'N', b'S'), "4000.00000,N");
    }

    #[test]
    fn fixed_decimals_are_the_formatters() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.25,
            0.35,
            2.5,
            0.125,
            1.005,
            59.999_995,
            9.999_95,
            0.05,
            1e15,
            1e20,
            -3.25,
            f64::NAN,
            f64::INFINITY,
            7.0,
        ];
        // Knots, courses, altitudes and minutes as the feed meets them, and the
        // neighbours of every tie at each precision.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..100_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            xs.extend([u * 60.0, u * 360.0, u * 400.0, u * 35_000.0 - 100.0]);
        }
        for k in 0..20_000u32 {
            for p in [10.0, 100.0, 100_000.0] {
                let tie = (f64::from(k) + 0.5) / p;
                xs.extend([tie, f64::from_bits(tie.to_bits() + 1)]);
                if tie > 0.0 {
                    xs.push(f64::from_bits(tie.to_bits() - 1));
                }
            }
        }
        for x in xs {
            for (prec, width) in [(1, 0), (2, 0), (5, 8), (5, 0), (1, 12)] {
                let mut s = Vec::new();
                push_fixed(&mut s, x, prec, width);
                let want = format!("{x:0width$.p$}", p = prec as usize);
                assert_eq!(s, want.as_bytes(), "{x:e}");
            }
        }
        for (v, width) in [(0, 2), (7, 2), (12, 2), (123, 2), (5, 3), (u64::MAX, 0)] {
            let mut s = Vec::new();
            push_uint(&mut s, v, width);
            assert_eq!(s, format!("{v:0width$}").as_bytes());
        }
    }
}
