//! JSON sources: chasemapper's payload summary (what radiosonde_auto_rx and horusdemodlib
//! send over UDP, port 55672 by default), gpsd's TPV reports (the chase car), and
//! radiosonde_auto_rx's CSV telemetry logs, each decoded to fixes.

use chrono::{DateTime, NaiveTime, TimeZone, Utc};
use homeward_planner::units::MPS_PER_KMH as KPH_TO_MPS;
use homeward_wire::{Fix, Source};
use serde_json::Value;

use super::aprs::nearest_time_of_day;
use super::codec::{Codec, CodecCounters, Datagrams, Lines, Payloads, RecordDecoder, Tally};
use super::range::{self, Reasons, Rejected};
use super::Observation;

/// chasemapper's UDP port for payload summaries.
pub const PAYLOAD_SUMMARY_PORT: u16 = 55672;
/// Longest JSON line (gpsd) or CSV row kept whole.
pub const MAX_LINE_BYTES: usize = 8192;

/// Why a record gave no fix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum JsonError {
    #[error("not JSON")]
    NotJson,
    #[error("a required field is missing or not a number")]
    BadField,
    #[error(transparent)]
    OutOfRange(#[from] Rejected),
}

impl JsonError {
    pub fn reason(self) -> &'static str {
        match self {
            JsonError::NotJson => "not_json",
            JsonError::BadField => "bad_field",
            JsonError::OutOfRange(r) => r.reason(),
        }
    }
}

fn number(v: &Value, key: &str) -> Option<f64> {
    match &v[key] {
        Value::Number(n) => n.as_f64(),
        // Some senders quote their numbers.
        Value::String(s) => s.trim().parse().ok(),
        _ => None,
    }
}

/// A time as `HH:MM:SS` (placed nearest to arrival) or RFC 3339.
fn time_ms(v: &Value, received_at_ms: i64) -> Option<i64> {
    let s = v.as_str()?;
    if let Ok(t) = DateTime::parse_from_rfc3339(s) {
        return Some(t.timestamp_millis());
    }
    let tod = NaiveTime::parse_from_str(s, "%H:%M:%S%.f").ok()?;
    let at = Utc.timestamp_millis_opt(received_at_ms).single()?;
    Some(nearest_time_of_day(at, tod))
}

fn checked(fix: Fix) -> Result<Fix, JsonError> {
    range::check_position(fix.lat_deg, fix.lon_deg, fix.alt_m)?;
    Ok(fix)
}

/// One payload summary: `Ok(None)` for other message types chasemapper's bus carries.
pub fn payload_summary(
    datagram: &[u8],
    received_at_ms: i64,
) -> Result<Option<(Source, Fix)>, JsonError> {
    let v: Value = serde_json::from_slice(datagram).map_err(|_| JsonError::NotJson)?;
    if v["type"].as_str() != Some("PAYLOAD_SUMMARY") {
        return Ok(None);
    }
    let callsign = v["callsign"]
        .as_str()
        .map(str::to_string)
        .or_else(|| v["callsign"].as_i64().map(|n| n.to_string()))
        .ok_or(JsonError::BadField)?;
    let source = range::payload_source(&callsign)?;
    // -1 means "not provided" for speed and heading.
    let known = |x: Option<f64>| x.filter(|x| *x >= 0.0);
    let fix = Fix {
        time_ms: time_ms(&v["time"], received_at_ms).unwrap_or(received_at_ms),
        lat_deg: number(&v, "latitude").ok_or(JsonError::BadField)?,
        lon_deg: number(&v, "longitude").ok_or(JsonError::BadField)?,
        alt_m: number(&v, "altitude"),
        course_deg: known(number(&v, "heading")).map(|h| h % 360.0),
        speed_mps: known(number(&v, "speed")).map(|s| s * KPH_TO_MPS),
    };
    Ok(Some((source, checked(fix)?)))
}

/// One gpsd JSON report: a fix for a TPV with a 2D or 3D fix, `Ok(None)` for the rest
/// (VERSION, DEVICES, WATCH, SKY, TPV without a fix).
pub fn gpsd_report(line: &[u8], received_at_ms: i64) -> Result<Option<Fix>, JsonError> {
    let v: Value = serde_json::from_slice(line).map_err(|_| JsonError::NotJson)?;
    if v["class"].as_str() != Some("TPV") || v["mode"].as_i64().unwrap_or(0) < 2 {
        return Ok(None);
    }
    let fix = Fix {
        time_ms: time_ms(&v["time"], received_at_ms).unwrap_or(received_at_ms),
        lat_deg: number(&v, "lat").ok_or(JsonError::BadField)?,
        lon_deg: number(&v, "lon").ok_or(JsonError::BadField)?,
        // gpsd 3.20+ reports altMSL/altHAE; older ones only alt (MSL).
        alt_m: number(&v, "altMSL").or(number(&v, "alt")),
        course_deg: number(&v, "track"),
        speed_mps: number(&v, "speed"),
    };
    Ok(Some(checked(fix)?))
}

/// The header of radiosonde_auto_rx's telemetry log (`*_sonde.log`).
pub const AUTO_RX_HEADER: &str = "timestamp,serial,frame,lat,lon,alt,vel_v,vel_h,heading";

/// One auto_rx log row as (serial, fix); `Ok(None)` for the header.
pub fn auto_rx_row(line: &str) -> Result<Option<(Source, Fix)>, JsonError> {
    let line = line.trim();
    if line.starts_with("timestamp,") {
        return Ok(None);
    }
    let f: Vec<&str> = line.split(',').collect();
    let num = |i: usize| f.get(i).and_then(|s| s.trim().parse::<f64>().ok());
    let time = f
        .first()
        .and_then(|t| DateTime::parse_from_rfc3339(t).ok())
        .ok_or(JsonError::BadField)?;
    let serial = f
        .get(1)
        .filter(|s| !s.is_empty())
        .ok_or(JsonError::BadField)?;
    let serial = range::payload_source(serial)?;
    let fix = Fix {
        time_ms: time.timestamp_millis(),
        lat_deg: num(3).ok_or(JsonError::BadField)?,
        lon_deg: num(4).ok_or(JsonError::BadField)?,
        alt_m: num(5),
        course_deg: num(8).filter(|h| (0.0..=360.0).contains(h)),
        speed_mps: num(7).filter(|v| *v >= 0.0),
    };
    Ok(Some((serial, checked(fix)?)))
}

/// Which of the formats a [`codec`] reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// One payload summary per datagram (a feed call).
    PayloadSummary,
    /// gpsd's newline-delimited JSON.
    Gpsd,
    /// auto_rx CSV rows, one per line.
    AutoRx,
}

/// The codec of a JSON (or auto_rx CSV) source: one raw record per datagram (payload
/// summaries) or per line (gpsd, auto_rx).
pub fn codec(format: Format, payloads: Payloads) -> Box<dyn Codec> {
    let decoder = JsonDecoder {
        format,
        payloads,
        ..JsonDecoder::default()
    };
    match format {
        Format::PayloadSummary => Box::new(Datagrams(decoder)),
        Format::Gpsd | Format::AutoRx => Box::new(Lines::with(decoder)),
    }
}

/// The decoder of one JSON message or auto_rx row.
#[derive(Debug)]
pub struct JsonDecoder {
    format: Format,
    payloads: Payloads,
    pub tally: Tally,
}

impl Default for JsonDecoder {
    fn default() -> Self {
        Self {
            format: Format::PayloadSummary,
            payloads: Payloads::all(),
            tally: Tally::default(),
        }
    }
}

impl RecordDecoder for JsonDecoder {
    const MAX_BYTES: usize = MAX_LINE_BYTES;

    fn record(&mut self, data: &[u8], received_at_ms: i64) -> Vec<Observation> {
        self.tally.records += 1;
        let decoded = match self.format {
            Format::PayloadSummary => payload_summary(data, received_at_ms),
            Format::Gpsd => gpsd_report(data.trim_ascii(), received_at_ms)
                .map(|f| f.map(|f| (Source::Chase, f))),
            Format::AutoRx => std::str::from_utf8(data)
                .map_err(|_| JsonError::BadField)
                .and_then(auto_rx_row),
        };
        match decoded {
            // The chase car is ours whatever the payloads are.
            Ok(Some((source, fix)))
                if self.format == Format::Gpsd || self.payloads.contains(source.as_str()) =>
            {
                self.tally.fix(source, fix)
            }
            Ok(_) => self.tally.other(),
            Err(e) => self.tally.reject(e.reason()),
        }
    }

    fn counters(&self) -> CodecCounters {
        self.tally.counters()
    }

    fn rejected(&self) -> Reasons {
        self.tally.rejected.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 2021-11-12 22:53:40 UTC.
    const AT: i64 = 1_636_757_620_000;

    #[test]
    fn a_horusdemodlib_payload_summary_is_a_fix_of_its_callsign() {
        let msg = br#"{"type": "PAYLOAD_SUMMARY", "callsign": "HORUS-V2", "latitude": -34.95245, "longitude": 138.52045, "altitude": 10231, "speed": 36.0, "heading": -1, "time": "22:53:38", "comment": "Horus Binary", "sats": 9}"#;
        let (call, fix) = payload_summary(msg, AT).unwrap().unwrap();
        assert_eq!(call.as_str(), "HORUS-V2");
        assert_eq!(fix.time_ms, AT - 2000);
        assert_eq!(fix.alt_m, Some(10231.0));
        assert_eq!(fix.course_deg, None);
        assert!((fix.speed_mps.unwrap() - 10.0).abs() < 1e-9);
        assert_eq!(
            payload_summary(br#"{"type": "CHASE_POSITION"}"#, AT),
            Ok(None)
        );
        assert_eq!(payload_summary(b"{\"type\"", AT), Err(JsonError::NotJson));
    }

    #[test]
    fn a_gpsd_tpv_with_a_fix_is_a_chase_fix_and_one_without_is_not() {
        let tpv = br#"{"class":"TPV","device":"/dev/ttyUSB0","mode":3,"time":"2021-11-12T22:53:38.000Z","lat":-34.9,"lon":138.5,"altMSL":30.5,"track":90.0,"speed":12.5}"#;
        let fix = gpsd_report(tpv, AT).unwrap().unwrap();
        assert_eq!(fix.time_ms, AT - 2000);
        assert_eq!(
            (fix.alt_m, fix.course_deg, fix.speed_mps),
            (Some(30.5), Some(90.0), Some(12.5))
        );
        let nofix = br#"{"class":"TPV","device":"/dev/ttyUSB0","mode":1}"#;
        assert_eq!(gpsd_report(nofix, AT), Ok(None));
    }

    #[test]
    fn an_auto_rx_log_row_is_a_fix_of_the_sonde_serial() {
        let row = "2021-11-12T22:53:38.000Z,S4610487,313,-34.95245,138.52045,10.5,-0.3,0.3,180.9,-273.0,-1.0,-1.0,RS41,401.500,13.5,937,6,2.9,-1,-1";
        let (serial, fix) = auto_rx_row(row).unwrap().unwrap();
        assert_eq!(serial.as_str(), "S4610487");
        assert_eq!(fix.time_ms, AT - 2000);
        assert_eq!(
            (fix.alt_m, fix.speed_mps, fix.course_deg),
            (Some(10.5), Some(0.3), Some(180.9))
        );
        let bad = row.replace("-34.95245", "-94.95245");
        assert_eq!(
            auto_rx_row(&bad),
            Err(JsonError::OutOfRange(Rejected::Latitude))
        );
    }
}
