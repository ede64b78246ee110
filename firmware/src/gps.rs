//! GPS front end: turns NMEA sentences into fixes and decides which fixes may be acted on.
//! A fix is refused (and counted) when the receiver has no fix, the altitude is impossible,
//! jumps faster than anything can climb or fall, or stays frozen while we move (the EM-406A
//! repeated 23 735 m above its ceiling, thesis §5.4). Staleness is judged by the caller's clock.

use crate::geo::GeoPoint;
use crate::nmea::{Gga, LineReader, NmeaError, Sentence};
use crate::params::{Param, Params};

/// An accepted fix: the only kind of position guidance and the phase logic ever see.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fix {
    /// Local clock at reception, ms.
    pub time_ms: u32,
    /// UTC time of day of the fix, ms (0 if the receiver sent none).
    pub utc_ms: u32,
    pub pos: GeoPoint,
    pub alt_m: f32,
    pub course_deg: f32,
    pub ground_speed_mps: f32,
    pub satellites: u8,
    /// Vertical speed from the previous accepted fix, m/s (positive up; 0 for the first).
    pub climb_mps: f32,
}

/// Why a GGA was not accepted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FixFault {
    NoFix,
    ImpossibleAltitude,
    AltitudeJump,
    FrozenAltitude,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GpsEvent {
    Accepted(Fix),
    Rejected(FixFault),
}

/// Error counters reported in SYS_STATUS.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GpsCounters {
    pub bad_checksum: u16,
    pub malformed: u16,
    pub no_fix: u16,
    /// Impossible, jumping or frozen altitudes.
    pub rejected: u16,
}

/// Course/speed older than this (relative to the GGA) are not attached to it.
const VELOCITY_MAX_AGE_MS: u32 = 2500;

#[derive(Debug, Default)]
pub struct Gps {
    reader: LineReader,
    velocity: Option<(u32, f32, f32)>, // (time_ms, course_deg, speed_mps)
    last_utc_ms: Option<u32>,
    last_good: Option<Fix>,
    /// A fix refused as a jump: if the next one agrees with it, the jump was real.
    jump_candidate: Option<(u32, f32)>,
    /// Raw altitude of the previous GGA and since when it has not changed.
    same_alt: Option<(f32, u32)>,
    pub counters: GpsCounters,
    /// Last GGA as received, accepted or not (for GPS_RAW_INT).
    pub last_raw: Option<Gga>,
}

impl Gps {
    pub const fn new() -> Self {
        Gps {
            reader: LineReader::new(),
            velocity: None,
            last_utc_ms: None,
            last_good: None,
            jump_candidate: None,
            same_alt: None,
            counters: GpsCounters {
                bad_checksum: 0,
                malformed: 0,
                no_fix: 0,
                rejected: 0,
            },
            last_raw: None,
        }
    }

    /// The last accepted fix.
    pub fn last_fix(&self) -> Option<&Fix> {
        self.last_good.as_ref()
    }

    /// True when no fix was accepted within GPS_STALE_S (or never).
    pub fn is_stale(&self, now_ms: u32, p: &Params) -> bool {
        match &self.last_good {
            Some(f) => now_ms.wrapping_sub(f.time_ms) as f32 > p.get(Param::GpsStaleS) * 1000.0,
            None => true,
        }
    }

    /// Feeds one byte from the receiver.
    pub fn push(&mut self, byte: u8, now_ms: u32, p: &Params) -> Option<GpsEvent> {
        match self.reader.push(byte)? {
            Ok(Sentence::Gga(g)) => self.on_gga(g, now_ms, p),
            Ok(Sentence::Rmc(r)) => {
                if r.valid {
                    self.velocity = Some((now_ms, r.course_deg.unwrap_or(0.0), r.ground_speed_mps));
                }
                None
            }
            Ok(Sentence::Vtg(v)) => {
                if let Some(speed) = v.ground_speed_mps {
                    self.velocity = Some((now_ms, v.course_deg.unwrap_or(0.0), speed));
                }
                None
            }
            Err(NmeaError::BadChecksum) | Err(NmeaError::MissingChecksum) => {
                self.counters.bad_checksum = self.counters.bad_checksum.saturating_add(1);
                None
            }
            Err(NmeaError::Unsupported) => None,
            Err(NmeaError::BadField { .. }) | Err(NmeaError::TooLong) => {
                self.counters.malformed = self.counters.malformed.saturating_add(1);
                None
            }
        }
    }

    fn reject(&mut self, fault: FixFault) -> Option<GpsEvent> {
        let c = &mut self.counters;
        match fault {
            FixFault::NoFix => c.no_fix = c.no_fix.saturating_add(1),
            _ => c.rejected = c.rejected.saturating_add(1),
        }
        Some(GpsEvent::Rejected(fault))
    }

    fn on_gga(&mut self, g: Gga, now_ms: u32, p: &Params) -> Option<GpsEvent> {
        self.last_raw = Some(g);
        if g.utc_ms.is_some() && self.last_utc_ms == g.utc_ms {
            return None; // a repeated sentence is not a new fix
        }
        self.last_utc_ms = g.utc_ms;
        if g.quality == 0 {
            return self.reject(FixFault::NoFix);
        }
        if !(g.alt_m >= p.get(Param::GpsAltMinM) && g.alt_m <= p.get(Param::GpsAltMaxM)) {
            return self.reject(FixFault::ImpossibleAltitude);
        }
        let (course_deg, ground_speed_mps) = match self.velocity {
            Some((t, c, s)) if now_ms.wrapping_sub(t) <= VELOCITY_MAX_AGE_MS => (c, s),
            _ => (0.0, 0.0),
        };
        // Frozen altitude: the same value for GPS_FROZEN_S while moving over the ground.
        let since = match self.same_alt {
            Some((a, t)) if a == g.alt_m => t,
            _ => now_ms,
        };
        self.same_alt = Some((g.alt_m, since));
        let moving = ground_speed_mps >= p.get(Param::MinGsMps);
        if moving && now_ms.wrapping_sub(since) as f32 >= p.get(Param::GpsFrozenS) * 1000.0 {
            return self.reject(FixFault::FrozenAltitude);
        }
        let vz_max = p.get(Param::GpsVzMaxMps);
        let plausible_from = |t: u32, alt: f32| {
            let dt_s = (now_ms.wrapping_sub(t) as f32 * 1e-3).max(1.0);
            (g.alt_m - alt).abs() <= vz_max * dt_s
        };
        let climb_mps = match self.last_good {
            Some(prev) if !plausible_from(prev.time_ms, prev.alt_m) => {
                let confirmed = matches!(self.jump_candidate, Some((t, a)) if plausible_from(t, a));
                if !confirmed {
                    self.jump_candidate = Some((now_ms, g.alt_m));
                    return self.reject(FixFault::AltitudeJump);
                }
                0.0
            }
            Some(prev) => {
                let dt_s = now_ms.wrapping_sub(prev.time_ms) as f32 * 1e-3;
                if dt_s > 0.0 {
                    (g.alt_m - prev.alt_m) / dt_s
                } else {
                    0.0
                }
            }
            None => 0.0,
        };
        self.jump_candidate = None;
        let fix = Fix {
            time_ms: now_ms,
            utc_ms: g.utc_ms.unwrap_or(0),
            pos: GeoPoint::new(g.lat_deg_e7, g.lon_deg_e7),
            alt_m: g.alt_m,
            course_deg,
            ground_speed_mps,
            satellites: g.satellites,
            climb_mps,
        };
        self.last_good = Some(fix);
        Some(GpsEvent::Accepted(fix))
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::format;
    use std::string::String;

    fn sentence(body: &str) -> String {
        let cs = body.bytes().fold(0u8, |a, c| a ^ c);
        format!("${body}*{cs:02X}\r\n")
    }

    fn gga(t_s: u32, alt_m: f32, quality: u8) -> String {
        sentence(&format!(
            "GPGGA,{:02}{:02}{:02}.00,3607.93992,N,09704.87026,W,{quality},08,1.0,{alt_m:.1},M,,M,,",
            t_s / 3600 % 24,
            t_s / 60 % 60,
            t_s % 60
        ))
    }

    fn vtg(course: f32, knots: f32) -> String {
        sentence(&format!("GPVTG,{course:.1},T,,M,{knots:.1},N,,K"))
    }

    fn feed(gps: &mut Gps, text: &str, now_ms: u32) -> Option<GpsEvent> {
        let p = Params::defaults();
        let mut last = None;
        for &b in text.as_bytes() {
            if let Some(e) = gps.push(b, now_ms, &p) {
                last = Some(e);
            }
        }
        last
    }

    #[test]
    fn accepts_a_good_fix_with_course_and_speed_from_vtg() {
        let mut g = Gps::new();
        feed(&mut g, &vtg(270.0, 10.0), 0);
        let Some(GpsEvent::Accepted(f)) = feed(&mut g, &gga(100, 1234.5, 1), 100) else {
            panic!()
        };
        assert_eq!(f.pos.lat_deg_e7, 361_323_320);
        assert_eq!(f.alt_m, 1234.5);
        assert_eq!(f.course_deg, 270.0);
        assert!((f.ground_speed_mps - 10.0 * 0.514_444).abs() < 1e-3);
    }

    #[test]
    fn no_fix_is_refused_and_counted() {
        let mut g = Gps::new();
        let e = feed(&mut g, &gga(1, 0.0, 0), 0);
        assert_eq!(e, Some(GpsEvent::Rejected(FixFault::NoFix)));
        assert_eq!(g.counters.no_fix, 1);
        assert!(g.last_fix().is_none());
    }

    #[test]
    fn bad_checksums_are_counted_and_never_become_fixes() {
        let mut g = Gps::new();
        let mut bad = gga(1, 500.0, 1);
        bad.replace_range(20..21, "9");
        assert_eq!(feed(&mut g, &bad, 0), None);
        assert_eq!(g.counters.bad_checksum, 1);
        assert!(g.last_fix().is_none());
    }

    #[test]
    fn altitude_above_the_ceiling_is_impossible() {
        let mut g = Gps::new();
        let e = feed(&mut g, &gga(1, 99_999.0, 1), 0);
        assert_eq!(e, Some(GpsEvent::Rejected(FixFault::ImpossibleAltitude)));
        assert_eq!(g.counters.rejected, 1);
    }

    #[test]
    fn a_single_altitude_spike_is_refused_but_a_confirmed_change_is_accepted() {
        let mut g = Gps::new();
        assert!(matches!(
            feed(&mut g, &gga(1, 1000.0, 1), 0),
            Some(GpsEvent::Accepted(_))
        ));
        let e = feed(&mut g, &gga(2, 9000.0, 1), 1000);
        assert_eq!(e, Some(GpsEvent::Rejected(FixFault::AltitudeJump)));
        assert!(matches!(
            feed(&mut g, &gga(3, 1005.0, 1), 2000),
            Some(GpsEvent::Accepted(_))
        ));
        // Two consistent fixes far from the old reference: the new altitude was real.
        assert!(matches!(
            feed(&mut g, &gga(4, 9000.0, 1), 3000),
            Some(GpsEvent::Rejected(_))
        ));
        let Some(GpsEvent::Accepted(f)) = feed(&mut g, &gga(5, 9004.0, 1), 4000) else {
            panic!()
        };
        assert_eq!(f.alt_m, 9004.0);
    }

    #[test]
    fn an_altitude_frozen_while_moving_is_refused_like_the_em406a_at_23_7_km() {
        let mut g = Gps::new();
        let mut last = None;
        for k in 0..15u32 {
            feed(&mut g, &vtg(90.0, 20.0), k * 1000);
            last = feed(&mut g, &gga(k, 23735.0, 1), k * 1000 + 10);
            if k < 10 {
                assert!(matches!(last, Some(GpsEvent::Accepted(_))), "fix {k}");
            }
        }
        assert_eq!(last, Some(GpsEvent::Rejected(FixFault::FrozenAltitude)));
    }

    #[test]
    fn a_constant_altitude_while_standing_still_is_fine() {
        let mut g = Gps::new();
        for k in 0..20u32 {
            feed(&mut g, &vtg(0.0, 0.0), k * 1000);
            let e = feed(&mut g, &gga(k, 300.0, 1), k * 1000 + 10);
            assert!(matches!(e, Some(GpsEvent::Accepted(_))), "fix {k}");
        }
    }

    #[test]
    fn a_repeated_sentence_is_not_a_new_fix_and_the_fix_goes_stale() {
        let p = Params::defaults();
        let mut g = Gps::new();
        feed(&mut g, &gga(7, 300.0, 1), 0);
        assert_eq!(feed(&mut g, &gga(7, 300.0, 1), 1000), None);
        assert!(!g.is_stale(3000, &p));
        assert!(g.is_stale(3001, &p));
    }

    #[test]
    fn climb_rate_comes_from_consecutive_fixes() {
        let mut g = Gps::new();
        feed(&mut g, &gga(1, 1000.0, 1), 0);
        let Some(GpsEvent::Accepted(f)) = feed(&mut g, &gga(3, 990.0, 1), 2000) else {
            panic!()
        };
        assert!((f.climb_mps + 5.0).abs() < 1e-4);
    }
}
