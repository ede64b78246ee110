//! NMEA 0183 sentence parser for the GPS on USART1: GGA, RMC and VTG from any talker
//! (GP, GN, GL, ...). Every sentence must carry a valid `*hh` checksum; others are ignored.
//! Coordinates are decoded with integer arithmetic straight to degrees × 1e7.

use thiserror::Error;

/// Longest sentence we keep: NMEA allows 82 characters; some receivers exceed it slightly.
pub const MAX_LINE: usize = 96;

/// A decoded sentence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sentence {
    Gga(Gga),
    Rmc(Rmc),
    Vtg(Vtg),
}

/// GGA: position fix with altitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gga {
    /// UTC time of day, ms (None: empty, as before the receiver knows the time).
    pub utc_ms: Option<u32>,
    pub lat_deg_e7: i32,
    pub lon_deg_e7: i32,
    /// Fix quality (0 = none, 1 = GPS, 2 = DGPS, ...).
    pub quality: u8,
    pub satellites: u8,
    /// Altitude above mean sea level, m.
    pub alt_m: f32,
}

/// RMC: recommended minimum: validity, speed and course.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rmc {
    pub utc_ms: Option<u32>,
    /// Status 'A' (valid) rather than 'V'.
    pub valid: bool,
    pub lat_deg_e7: i32,
    pub lon_deg_e7: i32,
    pub ground_speed_mps: f32,
    /// Course over ground, degrees true (None when the receiver leaves it empty).
    pub course_deg: Option<f32>,
}

/// VTG: course and speed over ground (receivers send empty fields without a fix).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vtg {
    pub course_deg: Option<f32>,
    pub ground_speed_mps: Option<f32>,
}

/// Why a line was not turned into a sentence.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
pub enum NmeaError {
    #[error("checksum mismatch")]
    BadChecksum,
    #[error("no *hh checksum")]
    MissingChecksum,
    #[error("line longer than {MAX_LINE} bytes")]
    TooLong,
    #[error("field {field} malformed")]
    BadField { field: u8 },
    #[error("sentence type not used")]
    Unsupported,
}

/// Knots to m/s, the same exact value as `homeward_planner::units::MPS_PER_KNOT`: kept here
/// because the planner depends on this `no_std` crate (not the reverse) and the AVR wants `f32`.
const KNOT_MPS: f32 = 1852.0 / 3600.0;

/// Collects bytes into lines; yields the parse result of each complete line starting with '$'.
#[derive(Debug)]
pub struct LineReader {
    buf: [u8; MAX_LINE],
    len: usize,
    active: bool,
    overflow: bool,
}

impl Default for LineReader {
    fn default() -> Self {
        Self::new()
    }
}

impl LineReader {
    pub const fn new() -> Self {
        LineReader {
            buf: [0; MAX_LINE],
            len: 0,
            active: false,
            overflow: false,
        }
    }

    pub fn push(&mut self, b: u8) -> Option<Result<Sentence, NmeaError>> {
        match b {
            b'$' => {
                self.active = true;
                self.overflow = false;
                self.len = 0;
                None
            }
            b'\r' | b'\n' => {
                if !self.active {
                    return None;
                }
                self.active = false;
                if self.overflow {
                    return Some(Err(NmeaError::TooLong));
                }
                Some(parse(&self.buf[..self.len]))
            }
            _ if self.active => {
                if self.len < MAX_LINE {
                    self.buf[self.len] = b;
                    self.len += 1;
                } else {
                    self.overflow = true;
                }
                None
            }
            _ => None,
        }
    }
}

fn hex(c: u8) -> Option<u8> {
    match c {
        b'0'..=b'9' => Some(c - b'0'),
        b'A'..=b'F' => Some(c - b'A' + 10),
        b'a'..=b'f' => Some(c - b'a' + 10),
        _ => None,
    }
}

/// Parses one sentence body: the text between '$' and the line end, e.g. `GPGGA,...*47`.
pub fn parse(body: &[u8]) -> Result<Sentence, NmeaError> {
    let star = body
        .iter()
        .position(|&c| c == b'*')
        .ok_or(NmeaError::MissingChecksum)?;
    let (data, tail) = (&body[..star], &body[star + 1..]);
    if tail.len() < 2 {
        return Err(NmeaError::MissingChecksum);
    }
    let want = match (hex(tail[0]), hex(tail[1])) {
        (Some(h), Some(l)) => h << 4 | l,
        _ => return Err(NmeaError::MissingChecksum),
    };
    if data.iter().fold(0u8, |a, &c| a ^ c) != want {
        return Err(NmeaError::BadChecksum);
    }
    let mut fields = Fields::new(data);
    let tag = fields.next_field();
    if tag.len() != 5 {
        return Err(NmeaError::Unsupported);
    }
    match &tag[2..] {
        b"GGA" => parse_gga(&mut fields).map(Sentence::Gga),
        b"RMC" => parse_rmc(&mut fields).map(Sentence::Rmc),
        b"VTG" => parse_vtg(&mut fields).map(Sentence::Vtg),
        _ => Err(NmeaError::Unsupported),
    }
}

/// Comma-separated fields, numbered from 1 after the sentence tag (for error messages).
struct Fields<'a> {
    rest: Option<&'a [u8]>,
    index: u8,
}

impl<'a> Fields<'a> {
    fn new(data: &'a [u8]) -> Self {
        Fields {
            rest: Some(data),
            index: 0,
        }
    }

    #[inline(never)] // one copy: the AVR's flash (issue 11)
    fn next_field(&mut self) -> &'a [u8] {
        self.index = self.index.saturating_add(1);
        match self.rest {
            None => &[],
            Some(r) => match r.iter().position(|&c| c == b',') {
                Some(i) => {
                    self.rest = Some(&r[i + 1..]);
                    &r[..i]
                }
                None => {
                    self.rest = None;
                    r
                }
            },
        }
    }

    fn err(&self) -> NmeaError {
        NmeaError::BadField {
            field: self.index.saturating_sub(1),
        }
    }

    fn skip(&mut self, n: usize) {
        for _ in 0..n {
            self.next_field();
        }
    }

    /// A time field; empty is allowed (receivers leave it empty until they know the time).
    fn time(&mut self) -> Result<Option<u32>, NmeaError> {
        let f = self.next_field();
        if f.is_empty() {
            return Ok(None);
        }
        parse_time(f).map(Some).ok_or_else(|| self.err())
    }

    /// Latitude or longitude plus hemisphere, as degE7.
    fn coord(&mut self, deg_digits: usize, pos: u8, neg: u8) -> Result<i32, NmeaError> {
        let v = self.next_field();
        let v = parse_coord(v, deg_digits).ok_or_else(|| self.err())?;
        let h = self.next_field();
        match h {
            [c] if *c == pos => Ok(v),
            [c] if *c == neg => Ok(-v),
            _ => Err(self.err()),
        }
    }

    fn number(&mut self) -> Result<f32, NmeaError> {
        let f = self.next_field();
        parse_decimal(f).ok_or_else(|| self.err())
    }

    fn optional_number(&mut self) -> Result<Option<f32>, NmeaError> {
        let f = self.next_field();
        if f.is_empty() {
            return Ok(None);
        }
        parse_decimal(f).map(Some).ok_or_else(|| self.err())
    }

    fn small_int(&mut self) -> Result<u8, NmeaError> {
        let f = self.next_field();
        if f.is_empty() {
            return Ok(0);
        }
        let v = parse_decimal(f).ok_or_else(|| self.err())?;
        Ok(v as u8)
    }
}

fn parse_gga(f: &mut Fields) -> Result<Gga, NmeaError> {
    let utc_ms = f.time()?;
    // With no fix, receivers leave the position empty: report quality 0 rather than an error.
    let lat = f.next_field();
    let ns = f.next_field();
    let lon = f.next_field();
    let ew = f.next_field();
    let quality = f.small_int()?;
    let satellites = f.small_int()?;
    f.skip(1); // HDOP
    let alt = f.next_field();
    if quality == 0 {
        return Ok(Gga {
            utc_ms,
            lat_deg_e7: 0,
            lon_deg_e7: 0,
            quality,
            satellites,
            alt_m: 0.0,
        });
    }
    let bad = |field| NmeaError::BadField { field };
    let lat_v = parse_coord(lat, 2).ok_or(bad(2))?;
    let lon_v = parse_coord(lon, 3).ok_or(bad(4))?;
    let lat_deg_e7 = match ns {
        b"N" => lat_v,
        b"S" => -lat_v,
        _ => return Err(bad(3)),
    };
    let lon_deg_e7 = match ew {
        b"E" => lon_v,
        b"W" => -lon_v,
        _ => return Err(bad(5)),
    };
    let alt_m = parse_decimal(alt).ok_or(bad(9))?;
    Ok(Gga {
        utc_ms,
        lat_deg_e7,
        lon_deg_e7,
        quality,
        satellites,
        alt_m,
    })
}

fn parse_rmc(f: &mut Fields) -> Result<Rmc, NmeaError> {
    let utc_ms = f.time()?;
    let valid = f.next_field() == b"A";
    if !valid {
        return Ok(Rmc {
            utc_ms,
            valid,
            lat_deg_e7: 0,
            lon_deg_e7: 0,
            ground_speed_mps: 0.0,
            course_deg: None,
        });
    }
    let lat_deg_e7 = f.coord(2, b'N', b'S')?;
    let lon_deg_e7 = f.coord(3, b'E', b'W')?;
    let knots = f.number()?;
    let course_deg = f.optional_number()?;
    Ok(Rmc {
        utc_ms,
        valid,
        lat_deg_e7,
        lon_deg_e7,
        ground_speed_mps: knots * KNOT_MPS,
        course_deg,
    })
}

fn parse_vtg(f: &mut Fields) -> Result<Vtg, NmeaError> {
    let course_deg = f.optional_number()?;
    f.skip(3); // T, magnetic course, M
    let knots = f.optional_number()?;
    f.skip(1); // N
    let kmh = f.optional_number()?;
    let ground_speed_mps = match (knots, kmh) {
        (Some(k), _) => Some(k * KNOT_MPS),
        (None, Some(k)) => Some(k / 3.6),
        (None, None) => None,
    };
    Ok(Vtg {
        course_deg,
        ground_speed_mps,
    })
}

/// Unsigned decimal digits to (integer value, digit count); None on any non-digit or above
/// 9 digits (u32 arithmetic only: 64-bit division costs ~3 KiB of AVR flash).
fn digits(s: &[u8]) -> Option<(u32, u32)> {
    if s.len() > 9 {
        return None;
    }
    let mut v: u32 = 0;
    for &c in s {
        if !c.is_ascii_digit() {
            return None;
        }
        v = v * 10 + (c - b'0') as u32;
    }
    Some((v, s.len() as u32))
}

/// Splits "int.frac" (either part may be empty, not both).
fn split_decimal(s: &[u8]) -> Option<(&[u8], &[u8])> {
    if s.is_empty() {
        return None;
    }
    Some(match s.iter().position(|&c| c == b'.') {
        Some(i) => (&s[..i], &s[i + 1..]),
        None => (s, &[]),
    })
}

const POW10: [u32; 10] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
    1_000_000_000,
];

/// A signed decimal number as f32.
#[inline(never)] // one copy: the AVR's flash (issue 11)
fn parse_decimal(s: &[u8]) -> Option<f32> {
    let (neg, s) = match s.first() {
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        _ => (false, s),
    };
    let (ip, fp) = split_decimal(s)?;
    let fp = &fp[..fp.len().min(6)];
    let (i, _) = digits(ip)?;
    let (f, n) = digits(fp)?;
    if ip.is_empty() && fp.is_empty() {
        return None;
    }
    let v = i as f32 + f as f32 / POW10[n as usize] as f32;
    Some(if neg { -v } else { v })
}

/// "ddmm.mmmm" (deg_digits = 2) or "dddmm.mmmm" (3) to degE7, exactly in integers.
#[inline(never)] // one copy: the AVR's flash (issue 11)
fn parse_coord(s: &[u8], deg_digits: usize) -> Option<i32> {
    let (ip, fp) = split_decimal(s)?;
    if ip.len() != deg_digits + 2 {
        return None;
    }
    let (deg, _) = digits(&ip[..deg_digits])?;
    let (min_int, _) = digits(&ip[deg_digits..])?;
    let fp = &fp[..fp.len().min(7)];
    let (frac, n) = digits(fp)?;
    if min_int >= 60 || deg > if deg_digits == 2 { 90 } else { 180 } {
        return None;
    }
    // minutes × 1e7, then / 60 → degE7 (rounded).
    let min_e7 = min_int * 10_000_000 + frac * POW10[7 - n as usize];
    let v = deg * 10_000_000 + (min_e7 + 30) / 60;
    Some(v as i32)
}

/// "hhmmss" or "hhmmss.sss" to milliseconds of the day.
fn parse_time(s: &[u8]) -> Option<u32> {
    let (ip, fp) = split_decimal(s)?;
    if ip.len() != 6 {
        return None;
    }
    let (hms, _) = digits(ip)?;
    let (h, m, sec) = (hms / 10_000, hms / 100 % 100, hms % 100);
    if h > 23 || m > 59 || sec > 60 {
        return None;
    }
    let fp = &fp[..fp.len().min(3)];
    let (frac, n) = digits(fp)?;
    let ms = frac * POW10[3 - n as usize];
    Some((h * 3600 + m * 60 + sec) * 1000 + ms)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::String;

    fn feed(line: &str) -> Option<Result<Sentence, NmeaError>> {
        let mut r = LineReader::new();
        let mut last = None;
        for &b in line.as_bytes() {
            if let Some(x) = r.push(b) {
                last = Some(x);
            }
        }
        last
    }

    /// Appends the checksum, as a receiver would.
    fn with_checksum(body: &str) -> String {
        let cs = body.bytes().fold(0u8, |a, c| a ^ c);
        std::format!("${body}*{cs:02X}\r\n")
    }

    #[test]
    fn decodes_the_textbook_gga_example() {
        // The widely published example sentence; its checksum is 47.
        let s = feed("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n");
        let Some(Ok(Sentence::Gga(g))) = s else {
            panic!("{s:?}")
        };
        assert_eq!(g.utc_ms, Some((12 * 3600 + 35 * 60 + 19) * 1000));
        // 48° 07.038' = 48.1173°, 11° 31.000' = 11.516666...°
        assert_eq!(g.lat_deg_e7, 481_173_000);
        assert_eq!(g.lon_deg_e7, 115_166_667);
        assert_eq!((g.quality, g.satellites), (1, 8));
        assert!((g.alt_m - 545.4).abs() < 1e-3);
    }

    #[test]
    fn decodes_the_textbook_rmc_example_in_metres_per_second() {
        let s = feed("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n");
        let Some(Ok(Sentence::Rmc(r))) = s else {
            panic!("{s:?}")
        };
        assert!(r.valid);
        assert!((r.ground_speed_mps - 22.4 * 1852.0 / 3600.0).abs() < 1e-4);
        assert_eq!(r.course_deg, Some(84.4));
    }

    #[test]
    fn decodes_vtg_with_knots_and_kmh() {
        let s = feed(&with_checksum("GPVTG,054.7,T,034.4,M,005.5,N,010.2,K"));
        let Some(Ok(Sentence::Vtg(v))) = s else {
            panic!("{s:?}")
        };
        assert_eq!(v.course_deg, Some(54.7));
        assert!((v.ground_speed_mps.unwrap() - 5.5 * 1852.0 / 3600.0).abs() < 1e-4);
    }

    #[test]
    fn vtg_without_a_fix_has_no_course_and_no_speed() {
        // As a receiver sends it before the first fix (mode N: not valid).
        let s = feed(&with_checksum("GPVTG,,T,,M,,N,,K,N"));
        let Some(Ok(Sentence::Vtg(v))) = s else {
            panic!("{s:?}")
        };
        assert_eq!((v.course_deg, v.ground_speed_mps), (None, None));
    }

    #[test]
    fn southern_and_western_hemispheres_are_negative() {
        let s = feed(&with_checksum(
            "GNGGA,000001.00,3607.93992,S,09704.87026,W,1,09,1.0,23735.0,M,,M,,",
        ));
        let Some(Ok(Sentence::Gga(g))) = s else {
            panic!("{s:?}")
        };
        // 36° 07.93992' = 36.132332°, 97° 04.87026' = 97.081171°
        assert_eq!(g.lat_deg_e7, -361_323_320);
        assert_eq!(g.lon_deg_e7, -970_811_710);
        assert_eq!(g.alt_m, 23735.0);
    }

    #[test]
    fn a_corrupted_character_fails_the_checksum() {
        let s = feed("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,546.4,M,46.9,M,,*47\r\n");
        assert_eq!(s, Some(Err(NmeaError::BadChecksum)));
    }

    #[test]
    fn a_sentence_without_checksum_is_refused() {
        let s = feed("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,\r\n");
        assert_eq!(s, Some(Err(NmeaError::MissingChecksum)));
    }

    #[test]
    fn rmc_and_gga_before_the_first_fix_are_empty_but_well_formed() {
        let s = feed(&with_checksum("GPRMC,,V,,,,,,,,,,N"));
        let Some(Ok(Sentence::Rmc(r))) = s else {
            panic!("{s:?}")
        };
        assert!(!r.valid);
        assert_eq!(r.utc_ms, None);
        let s = feed(&with_checksum("GPGGA,,,,,,0,00,99.99,,,,,,"));
        let Some(Ok(Sentence::Gga(g))) = s else {
            panic!("{s:?}")
        };
        assert_eq!((g.quality, g.utc_ms), (0, None));
    }

    #[test]
    fn gga_without_a_fix_reports_quality_zero() {
        let s = feed(&with_checksum("GPGGA,123520,,,,,0,00,99.9,,M,,M,,"));
        let Some(Ok(Sentence::Gga(g))) = s else {
            panic!("{s:?}")
        };
        assert_eq!(g.quality, 0);
    }

    #[test]
    fn a_malformed_latitude_names_its_field() {
        let s = feed(&with_checksum(
            "GPGGA,123519,48x7.038,N,01131.000,E,1,08,0.9,545.4,M,,M,,",
        ));
        assert_eq!(s, Some(Err(NmeaError::BadField { field: 2 })));
    }

    #[test]
    fn other_sentence_types_are_ignored() {
        let s = feed(&with_checksum(
            "GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.3,2.1",
        ));
        assert_eq!(s, Some(Err(NmeaError::Unsupported)));
    }

    #[test]
    fn an_overlong_line_is_dropped_and_the_next_one_parses() {
        let mut r = LineReader::new();
        let mut results = std::vec::Vec::new();
        let long = std::format!("$GPGGA,{}\r\n", "9".repeat(200));
        let good = "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n";
        for &b in long.as_bytes().iter().chain(good.as_bytes()) {
            if let Some(x) = r.push(b) {
                results.push(x);
            }
        }
        assert_eq!(results[0], Err(NmeaError::TooLong));
        assert!(matches!(results[1], Ok(Sentence::Rmc(_))));
    }
}
