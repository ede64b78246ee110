//! A recorded flight track: GPS fixes read from an NMEA 0183 log.
//!
//! `$..GGA` gives position, altitude (metres above mean sea level) and time of day;
//! `$..RMC` is used only to confirm the fix is valid. Other sentences and non-NMEA
//! lines are ignored. A GGA or RMC sentence that fails its checksum or does not parse
//! is skipped and reported by line, because real telemetry logs carry some radio noise;
//! a log with no usable fix at all is an error.

use crate::line_error::LineError;

/// One GPS fix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fix {
    /// Seconds since the first fix of the log (midnight rollovers unwrapped).
    pub t_s: f64,
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_m: f64,
}

/// The fixes of a log plus the lines that were skipped and why.
#[derive(Debug, Clone, Default)]
pub struct Track {
    pub fixes: Vec<Fix>,
    pub skipped: Vec<LineError>,
    /// Time of day of the first fix, seconds after midnight UTC.
    pub start_time_of_day_s: f64,
    /// Unix time of the first fix, when an RMC sentence gives the date.
    pub start_unix_s: Option<f64>,
}

impl Track {
    /// Index of the highest fix: the burst (or cut-down) of a balloon flight.
    pub fn burst_index(&self) -> Option<usize> {
        highest_index(&self.fixes)
    }
}

/// Fastest a balloon payload climbs or falls, m/s (a packed free fall high up): a fix further
/// from the median of its neighbours than this allows over their time span is a glitch.
const MAX_VERTICAL_MPS: f64 = 150.0;

/// Index of the highest of `fixes` (the last of equals) that agrees with its neighbours,
/// `None` when there are none: one corrupted altitude (a radio error that still passed the
/// checksum, a receiver glitch) is not read as the burst.
pub fn highest_index(fixes: &[Fix]) -> Option<usize> {
    let plausible = |i: usize| {
        let (lo, hi) = (i.saturating_sub(2), (i + 3).min(fixes.len()));
        let n = hi - lo;
        if n < 3 {
            return true;
        }
        let mut alts = [0.0; 5];
        for (a, f) in alts.iter_mut().zip(&fixes[lo..hi]) {
            *a = f.alt_m;
        }
        let alts = &mut alts[..n];
        alts.sort_by(f64::total_cmp);
        let span_s = (fixes[hi - 1].t_s - fixes[lo].t_s).max(1.0);
        (fixes[i].alt_m - alts[n / 2]).abs() <= MAX_VERTICAL_MPS * span_s
    };
    let highest = |keep: &dyn Fn(usize) -> bool| {
        fixes
            .iter()
            .enumerate()
            .filter(|(i, _)| keep(*i))
            .max_by(|a, b| a.1.alt_m.total_cmp(&b.1.alt_m))
            .map(|(i, _)| i)
    };
    highest(&plausible).or_else(|| highest(&|_| true))
}

/// Reads the GGA fixes of an NMEA log.
pub fn parse_nmea(text: &str) -> Result<Track, LineError> {
    let mut track = Track::default();
    let mut first_tod: Option<f64> = None;
    let mut day_offset_s = 0.0;
    let mut last_tod = None;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let s = raw.trim();
        let Some(start) = s.find('$') else { continue };
        let s = &s[start..];
        let kind = s.get(3..6).unwrap_or("");
        if kind != "GGA" && kind != "RMC" {
            continue;
        }
        let parsed = match nmea::parse_str(s) {
            Ok(p) => p,
            Err(e) => {
                track.skipped.push(LineError::new(
                    line,
                    format!("unreadable {kind} sentence: {e:?}"),
                ));
                continue;
            }
        };
        let gga = match parsed {
            nmea::ParseResult::GGA(gga) => gga,
            nmea::ParseResult::RMC(rmc) => {
                // The date: the first RMC with date and time after the first fix dates it.
                if let (None, Some(t0), Some(date), Some(time)) =
                    (track.start_unix_s, first_tod, rmc.fix_date, rmc.fix_time)
                {
                    use chrono::Timelike;
                    let tod = f64::from(time.num_seconds_from_midnight())
                        + f64::from(time.nanosecond()) * 1e-9;
                    let midnight = date.and_hms_opt(0, 0, 0).map(|d| d.and_utc().timestamp());
                    // The RMC's time after the first fix, across midnight if it must be.
                    let after = (tod - t0).rem_euclid(86_400.0);
                    if let Some(m) = midnight {
                        track.start_unix_s = Some(m as f64 + tod - after);
                    }
                }
                continue;
            }
            _ => continue,
        };
        let (Some(lat), Some(lon), Some(alt), Some(time)) =
            (gga.latitude, gga.longitude, gga.altitude, gga.fix_time)
        else {
            // No fix yet: GGA with empty fields.
            continue;
        };
        if matches!(gga.fix_type, Some(nmea::sentences::FixType::Invalid) | None) {
            continue;
        }
        use chrono::Timelike;
        let tod = f64::from(time.num_seconds_from_midnight()) + f64::from(time.nanosecond()) * 1e-9;
        if let Some(prev) = last_tod {
            if tod + 43_200.0 < prev {
                day_offset_s += 86_400.0;
            }
        }
        last_tod = Some(tod);
        let t0 = *first_tod.get_or_insert(tod);
        track.fixes.push(Fix {
            t_s: tod + day_offset_s - t0,
            lat_deg: lat,
            lon_deg: lon,
            alt_m: f64::from(alt),
        });
    }
    track.start_time_of_day_s = first_tod.unwrap_or(0.0);
    if track.fixes.is_empty() {
        return Err(LineError::new(
            text.lines().count().max(1),
            "expected at least one $..GGA sentence with a valid fix",
        ));
    }
    Ok(track)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO: &str = "$GPGGA,122337.00,3936.4927,N,10402.4868,W,1,07,1.93,1592.3,M,,M,,*64\n\
        $GPRMC,122337.00,A,3936.4927,N,10402.4868,W,0.00,0.0,090422,,,A*75\n\
        $GPGGA,122338.00,3936.4928,N,10402.4868,W,1,07,1.93,1592.0,M,,M,,*67\n";

    #[test]
    fn reads_position_altitude_and_relative_time_from_gga() {
        let t = parse_nmea(TWO).unwrap();
        assert_eq!(t.fixes.len(), 2);
        let f = t.fixes[1];
        assert!((f.lat_deg - (39.0 + 36.4928 / 60.0)).abs() < 1e-9);
        assert!((f.lon_deg + (104.0 + 2.4868 / 60.0)).abs() < 1e-9);
        assert!((f.alt_m - 1592.0).abs() < 1e-3);
        assert!((f.t_s - 1.0).abs() < 1e-9);
        assert!((t.start_time_of_day_s - (12.0 * 3600.0 + 23.0 * 60.0 + 37.0)).abs() < 1e-9);
    }

    #[test]
    fn the_rmc_date_dates_the_first_fix() {
        // 2022-04-09 12:23:37 UTC.
        assert_eq!(parse_nmea(TWO).unwrap().start_unix_s, Some(1_649_507_017.0));
        let gga_only = TWO
            .lines()
            .filter(|l| l.contains("GGA"))
            .collect::<Vec<_>>()
            .join("\n");
        assert_eq!(parse_nmea(&gga_only).unwrap().start_unix_s, None);
    }

    #[test]
    fn a_corrupted_sentence_is_skipped_and_reported_by_line() {
        let bad = TWO.replace("1592.0,M,,M,,*67", "1599.0,M,,M,,*67");
        let t = parse_nmea(&bad).unwrap();
        assert_eq!(t.fixes.len(), 1);
        assert_eq!(t.skipped.len(), 1);
        assert_eq!(t.skipped[0].line, 3);
    }

    /// A 5 m/s climb at 1 Hz to its top (29,995 m, fix 5999), then a 20 m/s fall.
    fn flight() -> Vec<Fix> {
        let fix = |t: usize, alt_m: f64| Fix {
            t_s: t as f64,
            lat_deg: 40.0,
            lon_deg: -104.0,
            alt_m,
        };
        let up = (0..6000).map(|t| fix(t, 5.0 * t as f64));
        let down = (1..1000).map(|k| fix(6000 + k, 30_000.0 - 20.0 * k as f64));
        up.chain(down).collect()
    }

    #[test]
    fn the_burst_is_the_highest_fix_that_agrees_with_its_neighbours() {
        let mut fixes = flight();
        assert_eq!(highest_index(&fixes), Some(5999));
        // One altitude 8 km too high in the ascent, and one at the very start.
        fixes[3000].alt_m += 8000.0;
        fixes[0].alt_m = 40_000.0;
        assert_eq!(highest_index(&fixes), Some(5999));
        // Two glitches in a row are still outvoted by the three fixes around them.
        fixes[4000].alt_m = 45_000.0;
        fixes[4001].alt_m = 45_000.0;
        assert_eq!(highest_index(&fixes), Some(5999));
        // A track too short to judge keeps its highest fix.
        assert_eq!(highest_index(&fixes[..2]), Some(0));
        assert_eq!(highest_index(&[]), None);
    }

    #[test]
    fn a_log_without_fixes_is_an_error() {
        assert!(parse_nmea("hello\n$GPGSV,1,1,00*79\n").is_err());
    }
}
