//! UKHAS telemetry sentences (`$$CALL,id,time,lat,lon,alt,...*CRC16`) as LoRa, RTTY and FSK
//! gateways print them. The checksum is CRC16-CCITT (poly 0x1021, init 0xFFFF) over the text
//! between `$$` and `*` in four hex digits, or the older NMEA-style XOR in two.

use std::collections::BTreeMap;
use std::str::FromStr;

use chrono::{NaiveTime, TimeZone, Utc};
use homeward_wire::Fix;

use super::aprs::nearest_time_of_day;
use super::codec::{CodecCounters, Lines, Payloads, RecordDecoder, Tally};
use super::range::{self, Reasons, Rejected};
use super::Observation;

const CRC16_CCITT: crc::Crc<u16> = crc::Crc::<u16>::new(&crc::CRC_16_IBM_3740);

/// Longest line kept whole; a UKHAS sentence is well under this.
pub const MAX_LINE_BYTES: usize = 1024;

/// One field of a payload's sentence after its callsign.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// Sentence counter.
    Id,
    /// `HH:MM:SS` or `HHMMSS`, UTC.
    Time,
    /// Decimal degrees, or NMEA-style `DDMM.mmmm` when the whole part has over two digits.
    Lat,
    /// Decimal degrees, or `DDDMM.mmmm` when the whole part has over three digits.
    Lon,
    /// Metres.
    Alt,
    /// Any other field (satellites, temperatures, voltages...): kept in the raw record only.
    Other,
}

/// The fields of a payload's sentence after the callsign, in order. Written as words:
/// `id,time,lat,lon,alt,sats,temp` (names other than id/time/lat/lon/alt are other fields).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout(pub Vec<Field>);

impl FromStr for Layout {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let fields: Vec<Field> = s
            .split(',')
            .map(|w| match w.trim().to_ascii_lowercase().as_str() {
                "id" | "sentence_id" => Field::Id,
                "time" => Field::Time,
                "lat" | "latitude" => Field::Lat,
                "lon" | "longitude" => Field::Lon,
                "alt" | "altitude" => Field::Alt,
                _ => Field::Other,
            })
            .collect();
        for (need, name) in [(Field::Lat, "lat"), (Field::Lon, "lon")] {
            if fields.iter().filter(|f| **f == need).count() != 1 {
                return Err(format!(
                    "layout {s:?} must name {name} exactly once (fields after the callsign, e.g. id,time,lat,lon,alt)"
                ));
            }
        }
        Ok(Self(fields))
    }
}

impl Layout {
    /// The standard UKHAS layout, or the common one without a sentence id, told apart by
    /// where the time is.
    fn guess(fields: &[&str]) -> Option<Self> {
        use Field::*;
        if fields.first().is_some_and(|f| time_of_day(f).is_some()) {
            Some(Self(vec![Time, Lat, Lon, Alt]))
        } else if fields.get(1).is_some_and(|f| time_of_day(f).is_some()) {
            Some(Self(vec![Id, Time, Lat, Lon, Alt]))
        } else {
            None
        }
    }
}

/// Why a line gave no fix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum UkhasError {
    #[error("not a UKHAS sentence ($$CALL,...*CRC)")]
    NotSentence,
    #[error("checksum does not match")]
    BadChecksum,
    #[error("a field of the layout is missing or not a number")]
    BadField,
    #[error(transparent)]
    OutOfRange(#[from] Rejected),
}

impl UkhasError {
    pub fn reason(self) -> &'static str {
        match self {
            UkhasError::NotSentence => "not_ukhas",
            UkhasError::BadChecksum => "bad_checksum",
            UkhasError::BadField => "bad_field",
            UkhasError::OutOfRange(r) => r.reason(),
        }
    }
}

/// A checked sentence: the callsign and the fields after it.
#[derive(Debug, Clone, PartialEq)]
pub struct Sentence<'a> {
    pub callsign: &'a str,
    pub fields: Vec<&'a str>,
}

/// Finds the sentence in `line` (gateways may prefix it) and checks its checksum.
pub fn parse_sentence(line: &str) -> Result<Sentence<'_>, UkhasError> {
    let at = line.find("$$").ok_or(UkhasError::NotSentence)?;
    let body = line[at..].trim_start_matches('$');
    // The checksum's hex digits follow the '*'; a log may carry more after them (habitat's
    // CSV columns).
    let (text, rest) = body.split_once('*').ok_or(UkhasError::NotSentence)?;
    let sum = rest
        .split(|c: char| !c.is_ascii_hexdigit())
        .next()
        .unwrap_or_default();
    let ok = match sum.len() {
        4 => u16::from_str_radix(sum, 16).ok() == Some(CRC16_CCITT.checksum(text.as_bytes())),
        2 => u8::from_str_radix(sum, 16).ok() == Some(text.bytes().fold(0, |a, b| a ^ b)),
        _ => return Err(UkhasError::NotSentence),
    };
    if !ok {
        return Err(UkhasError::BadChecksum);
    }
    let mut parts = text.split(',');
    let callsign = parts
        .next()
        .filter(|c| !c.is_empty())
        .ok_or(UkhasError::NotSentence)?;
    Ok(Sentence {
        callsign,
        fields: parts.collect(),
    })
}

/// Appends `*CRC16` and a line break to a sentence body such as `$$CALL,...`: for tests and
/// generators that stand in for a payload.
pub fn with_crc(body: &str) -> String {
    let text = body.trim_start_matches('$');
    format!("{body}*{:04X}\n", CRC16_CCITT.checksum(text.as_bytes()))
}

fn time_of_day(s: &str) -> Option<NaiveTime> {
    NaiveTime::parse_from_str(s, "%H:%M:%S")
        .or_else(|_| NaiveTime::parse_from_str(s, "%H%M%S"))
        .ok()
}

/// A coordinate in decimal degrees, or in degrees and minutes when its whole part has more
/// digits than decimal degrees can (`deg_digits`: 2 for latitude, 3 for longitude), padded
/// (`01427.648`) or not (`1405.877`) as payloads send them.
fn coordinate(s: &str, deg_digits: usize) -> Result<f64, UkhasError> {
    let value: f64 = s.trim().parse().map_err(|_| UkhasError::BadField)?;
    let whole = s
        .trim()
        .trim_start_matches(['-', '+'])
        .split('.')
        .next()
        .unwrap_or("");
    if whole.len() > deg_digits {
        let a = value.abs();
        let deg = (a / 100.0).trunc();
        let sign = value.signum();
        Ok(sign * range::degrees_minutes(deg, a - deg * 100.0)?)
    } else {
        Ok(value)
    }
}

/// What a sentence reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub callsign: String,
    pub time: Option<NaiveTime>,
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_m: Option<f64>,
}

/// Decodes a checked sentence with the payload's layout (or the guessed standard one).
pub fn report(s: &Sentence<'_>, layout: Option<&Layout>) -> Result<Report, UkhasError> {
    let guessed;
    let layout = match layout {
        Some(l) => l,
        None => {
            guessed = Layout::guess(&s.fields).ok_or(UkhasError::BadField)?;
            &guessed
        }
    };
    let get = |want: Field| {
        layout
            .0
            .iter()
            .position(|f| *f == want)
            .map(|i| s.fields.get(i).copied().ok_or(UkhasError::BadField))
            .transpose()
    };
    let lat_deg = coordinate(get(Field::Lat)?.ok_or(UkhasError::BadField)?, 2)?;
    let lon_deg = coordinate(get(Field::Lon)?.ok_or(UkhasError::BadField)?, 3)?;
    let time = get(Field::Time)?
        .map(|t| time_of_day(t).ok_or(Rejected::Time))
        .transpose()?;
    let alt_m = get(Field::Alt)?
        .map(|a| a.trim().parse::<f64>().map_err(|_| UkhasError::BadField))
        .transpose()?;
    range::check_position(lat_deg, lon_deg, alt_m)?;
    Ok(Report {
        callsign: s.callsign.to_string(),
        time,
        lat_deg,
        lon_deg,
        alt_m,
    })
}

/// A whole line: the report it gives, or why none. A layout is found by the payload's
/// callsign in any case, as callsigns are matched everywhere.
pub fn decode_line(line: &str, layouts: &BTreeMap<String, Layout>) -> Result<Report, UkhasError> {
    let s = parse_sentence(line)?;
    let layout = layouts
        .iter()
        .find(|(call, _)| call.eq_ignore_ascii_case(s.callsign))
        .map(|(_, l)| l);
    report(&s, layout)
}

/// UKHAS sentence lines from a gateway (serial or UDP) or a log: one raw record per line.
pub type UkhasCodec = Lines<UkhasLines>;

impl UkhasCodec {
    pub fn new(payloads: Payloads, layouts: BTreeMap<String, Layout>) -> Self {
        Lines::with(UkhasLines {
            payloads,
            layouts,
            ..UkhasLines::default()
        })
    }
}

/// The decoder of one UKHAS line.
#[derive(Debug, Default)]
pub struct UkhasLines {
    payloads: Payloads,
    layouts: BTreeMap<String, Layout>,
    /// Its `others` are sentences of payloads that are not ours.
    pub tally: Tally,
}

impl RecordDecoder for UkhasLines {
    const MAX_BYTES: usize = MAX_LINE_BYTES;

    fn record(&mut self, data: &[u8], received_at_ms: i64) -> Vec<Observation> {
        self.tally.records += 1;
        let text = String::from_utf8_lossy(data);
        let decoded = decode_line(text.trim(), &self.layouts).and_then(|r| {
            let source = super::range::payload_source(&r.callsign)?;
            Ok((source, r))
        });
        match decoded {
            Ok((_, r)) if !self.payloads.contains(&r.callsign) => self.tally.other(),
            Ok((source, r)) => {
                let time_ms = match r.time {
                    Some(tod) => Utc
                        .timestamp_millis_opt(received_at_ms)
                        .single()
                        .map_or(received_at_ms, |at| nearest_time_of_day(at, tod)),
                    None => received_at_ms,
                };
                let fix = Fix {
                    time_ms,
                    lat_deg: r.lat_deg,
                    lon_deg: r.lon_deg,
                    alt_m: r.alt_m,
                    course_deg: None,
                    speed_mps: None,
                };
                self.tally.fix(source, fix)
            }
            Err(e) => self.tally.reject(e.reason()),
        }
    }

    fn counters(&self) -> CodecCounters {
        let bad = self.tally.rejected.get(UkhasError::BadChecksum.reason());
        CodecCounters {
            records: self.tally.records,
            bad_checksum: bad,
            malformed: self.tally.rejected.total() - bad,
        }
    }

    fn rejected(&self) -> Reasons {
        self.tally.rejected.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LETFIK: &str = "$$LetFik2,16:04:16,5006.98682,01427.64807,204.5,05,16,0*295F";

    #[test]
    fn a_published_sentence_passes_its_crc_and_reads_degrees_and_minutes() {
        let r = decode_line(LETFIK, &BTreeMap::new()).unwrap();
        assert_eq!(r.callsign, "LetFik2");
        assert!((r.lat_deg - (50.0 + 6.98682 / 60.0)).abs() < 1e-9);
        assert!((r.lon_deg - (14.0 + 27.64807 / 60.0)).abs() < 1e-9);
        assert_eq!(r.alt_m, Some(204.5));
        assert_eq!(r.time, NaiveTime::from_hms_opt(16, 4, 16));
    }

    #[test]
    fn an_unpadded_longitude_in_degrees_and_minutes_is_read_as_such() {
        // LetFik2 drops the leading zero of its longitude on the launch pad.
        let line = "$$LetFik2,09:25:58,4943.04248,1405.87744,453.5,010,19,1*F68D";
        let r = decode_line(line, &BTreeMap::new()).unwrap();
        assert!(
            (r.lon_deg - (14.0 + 5.87744 / 60.0)).abs() < 1e-9,
            "{}",
            r.lon_deg
        );
    }

    #[test]
    fn a_changed_character_fails_the_crc() {
        let bad = LETFIK.replace("204.5", "294.5");
        assert_eq!(
            decode_line(&bad, &BTreeMap::new()),
            Err(UkhasError::BadChecksum)
        );
    }

    #[test]
    fn the_standard_layout_with_a_sentence_id_and_decimal_degrees() {
        let line = with_crc("$$HORUS,123,12:34:56,-34.95245,138.52045,10231");
        let r = decode_line(&line, &BTreeMap::new()).unwrap();
        assert_eq!(
            (r.lat_deg, r.lon_deg, r.alt_m),
            (-34.95245, 138.52045, Some(10231.0))
        );
    }

    #[test]
    fn a_configured_layout_reads_fields_in_its_own_order() {
        let layouts = BTreeMap::from([("X1".to_string(), "id,alt,lat,lon".parse().unwrap())]);
        let line = with_crc("$$X1,7,1500,51.5,-0.12");
        let r = decode_line(&line, &layouts).unwrap();
        assert_eq!((r.alt_m, r.lat_deg, r.time), (Some(1500.0), 51.5, None));
        // Configured as x1, heard as X1.
        let lower = BTreeMap::from([("x1".to_string(), "id,alt,lat,lon".parse().unwrap())]);
        assert_eq!(decode_line(&line, &lower).unwrap().alt_m, Some(1500.0));
    }

    #[test]
    fn impossible_values_are_rejected_by_name() {
        let deep = with_crc("$$LetFik2,00:00:00,5006.98682,01427.64807,-5952.1,00,0,0");
        assert_eq!(
            decode_line(&deep, &BTreeMap::new()),
            Err(UkhasError::OutOfRange(Rejected::Altitude))
        );
        let minutes = with_crc("$$LetFik2,10:00:00,5075.00000,01427.64807,300.0");
        assert_eq!(
            decode_line(&minutes, &BTreeMap::new()),
            Err(UkhasError::OutOfRange(Rejected::Minutes))
        );
    }
}
