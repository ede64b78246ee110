//! Importing a recorded flight: raw NMEA logs, MAVLink telemetry logs (tlogs) and our own
//! CSV / GeoJSON exports become a new flight. Every line or record is kept raw, dated by its
//! own time rather than the time of the import, so that a replay paces it as it was flown.

use std::path::Path;

use chrono::{Duration, NaiveDate, NaiveTime};
use homeward_wire::Fix;

use crate::decode::mavlink::MavlinkDecoder;
use crate::export::CSV_HEADER;
use crate::links::codec::{Codec, CodecCounters};
use crate::links::tracker::NmeaCodec;
use crate::links::{autopilot, tracker};
use crate::store::{now_ms, Ingested, NewFlight, Observation, Store};

/// Records per store transaction during an import.
const BATCH: usize = 2000;
/// Plausible tlog timestamps (2000-01-01 .. 2100-01-01, Unix ms): anything else means the
/// file is not a tlog, or the reader lost its place in it.
const TLOG_TIME_MS: std::ops::RangeInclusive<i64> = 946_684_800_000..=4_102_444_800_000;

/// What kind of file an import reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    Nmea,
    Tlog,
    Csv,
    GeoJson,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ImportError {
    #[error("line {line}: {what}")]
    Line { line: usize, what: String },
    #[error("record {record} at byte {offset}: {what}")]
    TlogRecord {
        record: usize,
        offset: usize,
        what: String,
    },
    #[error("feature {index}: {what}")]
    Feature { index: usize, what: String },
    #[error("{0}")]
    File(String),
}

/// The records of one link, ready for the store.
#[derive(Debug)]
pub struct LinkRecords {
    pub link: String,
    pub records: Vec<Ingested>,
}

/// What an import put in the store.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Summary {
    pub flight_id: i64,
    pub kind: Kind,
    pub records: usize,
    pub fixes: usize,
    pub first_ms: Option<i64>,
    pub last_ms: Option<i64>,
}

/// Picks the reader by extension, then by content for files without a telling one.
pub fn detect(path: &Path, bytes: &[u8]) -> Kind {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "tlog" => return Kind::Tlog,
        "csv" => return Kind::Csv,
        "geojson" | "json" => return Kind::GeoJson,
        _ => {}
    }
    let head = strip_bom(bytes);
    let first = head.iter().find(|b| !b.is_ascii_whitespace());
    match first {
        Some(b'{') => Kind::GeoJson,
        Some(b'$') | Some(b'!') => Kind::Nmea,
        _ if head.starts_with(CSV_HEADER[0].as_bytes()) => Kind::Csv,
        // A tlog starts with a big-endian µs timestamp: its first byte is 0 for any year
        // before 2540.
        Some(0) if bytes.len() > 8 => Kind::Tlog,
        _ => Kind::Nmea,
    }
}

fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)
}

/// Parses a whole file into raw records and their observations, per link.
pub fn parse(kind: Kind, bytes: &[u8]) -> Result<Vec<LinkRecords>, ImportError> {
    match kind {
        Kind::Nmea => Ok(vec![LinkRecords {
            link: tracker::LINK.into(),
            records: parse_nmea(bytes)?,
        }]),
        Kind::Tlog => Ok(vec![LinkRecords {
            link: autopilot::LINK.into(),
            records: parse_tlog(bytes)?,
        }]),
        Kind::Csv => parse_csv(bytes),
        Kind::GeoJson => parse_geojson(bytes),
    }
}

/// Reads, parses and stores `path` as a new flight named `name` (default: the file's stem).
pub async fn import_file(
    store: &Store,
    path: &Path,
    name: Option<String>,
) -> anyhow::Result<Summary> {
    let bytes =
        std::fs::read(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let kind = detect(path, &bytes);
    let links = parse(kind, &bytes).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let name = name.unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "Imported flight".into())
    });
    store_flight(store, name, kind, links).await
}

/// Creates the flight (launch site = first fix) and stores every record.
pub async fn store_flight(
    store: &Store,
    name: String,
    kind: Kind,
    links: Vec<LinkRecords>,
) -> anyhow::Result<Summary> {
    let first_fix = links
        .iter()
        .flat_map(|l| &l.records)
        .flat_map(|r| &r.observations)
        .find_map(|o| match o {
            Observation::Fix(f) => Some(f.clone()),
            _ => None,
        });
    let flight_id = store
        .create_flight(
            &NewFlight {
                name,
                launch_lat_deg: first_fix.as_ref().map(|f| f.lat_deg),
                launch_lon_deg: first_fix.as_ref().map(|f| f.lon_deg),
            },
            now_ms(),
        )
        .await?;
    let mut summary = Summary {
        flight_id,
        kind,
        records: 0,
        fixes: 0,
        first_ms: None,
        last_ms: None,
    };
    for LinkRecords { link, records } in links {
        for r in &records {
            summary.first_ms = Some(
                summary
                    .first_ms
                    .map_or(r.received_at_ms, |t| t.min(r.received_at_ms)),
            );
            summary.last_ms = Some(
                summary
                    .last_ms
                    .map_or(r.received_at_ms, |t| t.max(r.received_at_ms)),
            );
        }
        let mut records = records.into_iter().peekable();
        while records.peek().is_some() {
            let batch: Vec<Ingested> = records.by_ref().take(BATCH).collect();
            summary.records += batch.len();
            let stored = store.ingest(flight_id, &link, batch).await?;
            summary.fixes += stored.fixes.len();
        }
    }
    Ok(summary)
}

// ---------------------------------------------------------------- NMEA

/// Splits `bytes` into lines, each keeping its line break, exactly covering the input.
fn lines(bytes: &[u8]) -> Vec<&[u8]> {
    bytes.split_inclusive(|&b| b == b'\n').collect()
}

/// Time of day and (RMC only) date that a well-formed, checksummed sentence states.
fn sentence_time(line: &str) -> Option<(NaiveTime, Option<NaiveDate>)> {
    let body = line.trim_end().strip_prefix('$')?;
    let (body, sum) = body.rsplit_once('*')?;
    let want = u8::from_str_radix(sum.get(..2)?, 16).ok()?;
    if body.bytes().fold(0u8, |a, b| a ^ b) != want {
        return None;
    }
    let fields: Vec<&str> = body.split(',').collect();
    let kind = fields.first()?.get(2..)?;
    let (time, date) = match kind {
        "GGA" => (fields.get(1)?, None),
        "RMC" => (fields.get(1)?, fields.get(9)),
        "GLL" => (fields.get(5)?, None),
        _ => return None,
    };
    let time = NaiveTime::parse_from_str(time, "%H%M%S%.f").ok()?;
    let date = date.and_then(|d| NaiveDate::parse_from_str(d, "%d%m%y").ok());
    Some((time, date))
}

/// The Unix-ms time of every line: its own GGA/RMC/GLL time on the latest RMC date, the
/// previous line's for lines that state none (the first line's for those before it).
fn nmea_times(lines: &[&[u8]]) -> Result<Vec<i64>, ImportError> {
    let mut stated = Vec::with_capacity(lines.len());
    for (i, raw) in lines.iter().enumerate() {
        let text = std::str::from_utf8(raw).map_err(|_| ImportError::Line {
            line: i + 1,
            what: "expected an NMEA sentence (text), found binary bytes".into(),
        })?;
        let trimmed = text.trim();
        if !trimmed.is_empty() && !trimmed.contains(['$', '!']) {
            return Err(ImportError::Line {
                line: i + 1,
                what: format!(
                    "expected an NMEA sentence starting with '$', found {:?}",
                    trimmed.chars().take(40).collect::<String>()
                ),
            });
        }
        stated.push(
            trimmed
                .find('$')
                .and_then(|at| sentence_time(&trimmed[at..])),
        );
    }
    let mut date = stated
        .iter()
        .find_map(|s| s.and_then(|(_, d)| d))
        .ok_or_else(|| {
            ImportError::File("no RMC sentence with a date: the records cannot be dated".into())
        })?;
    let mut prev: Option<(NaiveTime, i64)> = None;
    let mut times: Vec<Option<i64>> = Vec::with_capacity(lines.len());
    for s in &stated {
        let t = match *s {
            Some((tod, d)) => {
                match d {
                    Some(d) => date = d,
                    // Past midnight before the next RMC has told us the new date.
                    None if prev.is_some_and(|(p, _)| {
                        p.signed_duration_since(tod) > Duration::hours(12)
                    }) =>
                    {
                        date = date.succ_opt().unwrap_or(date)
                    }
                    None => {}
                }
                let ms = date.and_time(tod).and_utc().timestamp_millis();
                prev = Some((tod, ms));
                Some(ms)
            }
            None => prev.map(|(_, ms)| ms),
        };
        times.push(t);
    }
    let first = times
        .iter()
        .flatten()
        .next()
        .copied()
        .ok_or_else(|| ImportError::File("no GGA, RMC or GLL sentence with a time".into()))?;
    Ok(times.into_iter().map(|t| t.unwrap_or(first)).collect())
}

/// A raw NMEA log: one record per line, decoded exactly as the live tracker link decodes.
pub fn parse_nmea(bytes: &[u8]) -> Result<Vec<Ingested>, ImportError> {
    let lines = lines(bytes);
    let times = nmea_times(&lines)?;
    let mut codec = NmeaCodec::new();
    let mut out = Vec::with_capacity(lines.len());
    for (line, t) in lines.iter().zip(&times) {
        codec.feed(line, *t, &mut out);
    }
    codec.flush(times.last().copied().unwrap_or_default(), &mut out);
    Ok(out)
}

// ---------------------------------------------------------------- tlog

/// A MAVLink tlog: each frame prefixed by its arrival time, a big-endian u64 of Unix µs.
pub fn parse_tlog(bytes: &[u8]) -> Result<Vec<Ingested>, ImportError> {
    let mut decoder = MavlinkDecoder::new();
    let mut out = Vec::new();
    let mut offset = 0;
    while offset < bytes.len() {
        let record = out.len() + 1;
        let err = |what: String| ImportError::TlogRecord {
            record,
            offset,
            what,
        };
        let rest = &bytes[offset..];
        let Some((stamp, frame_part)) = rest.split_first_chunk::<8>() else {
            return Err(err(format!(
                "expected an 8-byte timestamp, found only {} bytes",
                rest.len()
            )));
        };
        let time_ms = i64::try_from(u64::from_be_bytes(*stamp) / 1000).unwrap_or(i64::MAX);
        if !TLOG_TIME_MS.contains(&time_ms) {
            return Err(err(format!(
                "timestamp {} µs is not a Unix time between 2000 and 2100 (not a tlog?)",
                u64::from_be_bytes(*stamp)
            )));
        }
        let len = frame_len(frame_part).map_err(err)?;
        let frame = &frame_part[..len];
        let (mut observations, mut frames) = (Vec::new(), Vec::new());
        decoder.push(frame, time_ms, &mut observations, &mut frames);
        out.push(Ingested {
            received_at_ms: time_ms,
            data: frame.to_vec(),
            observations,
        });
        offset += 8 + len;
    }
    Ok(out)
}

/// Length of the MAVLink 1 or 2 frame at the start of `bytes`, signature included.
fn frame_len(bytes: &[u8]) -> Result<usize, String> {
    let len = match bytes {
        [0xFD, payload, incompat, ..] => {
            let signed = incompat & 0x01 != 0;
            10 + usize::from(*payload) + 2 + if signed { 13 } else { 0 }
        }
        [0xFE, payload, ..] => 6 + usize::from(*payload) + 2,
        [b, _, ..] => {
            return Err(format!(
                "expected a MAVLink frame start (0xFD or 0xFE), found 0x{b:02X}"
            ))
        }
        _ => return Err("expected a MAVLink frame, found the end of the file".into()),
    };
    if len > bytes.len() {
        return Err(format!(
            "the frame needs {len} bytes but the file has {} left",
            bytes.len()
        ));
    }
    Ok(len)
}

// ---------------------------------------------------------------- our exports

/// One row of our CSV export as (source, fix); `Ok(None)` for the header row.
pub fn csv_row(line: &str) -> Result<Option<(String, Fix)>, String> {
    let line = line.trim_start_matches('\u{feff}').trim_end();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(line.as_bytes());
    let Some(record) = reader.records().next() else {
        return Err("expected a CSV row, found an empty line".into());
    };
    let record = record.map_err(|e| format!("not a CSV row: {e}"))?;
    if record.iter().eq(CSV_HEADER) {
        return Ok(None);
    }
    if record.len() != CSV_HEADER.len() {
        return Err(format!(
            "expected {} columns ({}), found {}",
            CSV_HEADER.len(),
            CSV_HEADER.join(","),
            record.len()
        ));
    }
    let cell = |i: usize| record.get(i).unwrap_or_default();
    let number = |i: usize| -> Result<Option<f64>, String> {
        let s = cell(i);
        if s.is_empty() {
            return Ok(None);
        }
        s.parse::<f64>()
            .map(Some)
            .map_err(|_| format!("{} {s:?} is not a number", CSV_HEADER[i]))
    };
    let required = |i: usize| -> Result<f64, String> {
        number(i)?.ok_or_else(|| format!("{} is empty", CSV_HEADER[i]))
    };
    let time_ms = cell(1)
        .parse::<i64>()
        .map_err(|_| format!("time_ms {:?} is not a whole number", cell(1)))?;
    let source = cell(2).to_string();
    let fix = Fix {
        time_ms,
        lat_deg: required(3)?,
        lon_deg: required(4)?,
        alt_m: number(5)?,
        course_deg: number(6)?,
        speed_mps: number(7)?,
    };
    check_fix(&source, &fix)?;
    Ok(Some((source, fix)))
}

fn check_fix(source: &str, fix: &Fix) -> Result<(), String> {
    if !matches!(source, "tracker" | "autopilot") {
        return Err(format!(
            "source {source:?} is not one of tracker, autopilot"
        ));
    }
    if !(-90.0..=90.0).contains(&fix.lat_deg) {
        return Err(format!("lat_deg {} is outside -90..90", fix.lat_deg));
    }
    if !(-180.0..=180.0).contains(&fix.lon_deg) {
        return Err(format!("lon_deg {} is outside -180..180", fix.lon_deg));
    }
    Ok(())
}

/// Our CSV export: one record per line (the header too), each row one fix.
pub fn parse_csv(bytes: &[u8]) -> Result<Vec<LinkRecords>, ImportError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| ImportError::File(format!("not UTF-8 text: {e}")))?;
    let mut rows = Vec::new();
    let mut header = None;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let at = |what: String| ImportError::Line { line: i + 1, what };
        if i == 0 {
            match csv_row(line) {
                Ok(None) => {
                    header = Some(line);
                    continue;
                }
                _ => {
                    return Err(at(format!(
                        "expected the Homeward CSV header {}",
                        CSV_HEADER.join(",")
                    )))
                }
            }
        }
        if line.trim().is_empty() {
            continue;
        }
        match csv_row(line).map_err(at)? {
            Some((source, fix)) => rows.push((line, source, fix)),
            None => return Err(at("a second header row".into())),
        }
    }
    let mut links: Vec<LinkRecords> = Vec::new();
    for (line, source, fix) in rows {
        let i = match links.iter().position(|l| l.link == source) {
            Some(i) => i,
            None => {
                links.push(LinkRecords {
                    link: source.clone(),
                    records: Vec::new(),
                });
                links.len() - 1
            }
        };
        links[i].records.push(Ingested {
            received_at_ms: fix.time_ms,
            data: line.as_bytes().to_vec(),
            observations: vec![Observation::Fix(fix)],
        });
    }
    // The header is a line of the file too: kept raw with the first link, at its first time.
    if let (Some(header), Some(first)) = (header, links.first_mut()) {
        let t = first
            .records
            .first()
            .map(|r| r.received_at_ms)
            .unwrap_or_default();
        first.records.insert(
            0,
            Ingested {
                received_at_ms: t,
                data: header.as_bytes().to_vec(),
                observations: Vec::new(),
            },
        );
    }
    if links.is_empty() {
        return Err(ImportError::File("the CSV file has no rows".into()));
    }
    Ok(links)
}

/// One feature of our GeoJSON export as (source, fix); `Ok(None)` for features that are
/// not fixes (the track's `LineString`).
pub fn geojson_feature(feature: &serde_json::Value) -> Result<Option<(String, Fix)>, String> {
    if feature["type"] != "Feature" {
        return Err("expected \"type\": \"Feature\"".into());
    }
    let geometry = &feature["geometry"];
    if geometry["type"] != "Point" {
        return Ok(None);
    }
    let c = geometry["coordinates"]
        .as_array()
        .filter(|c| (2..=3).contains(&c.len()))
        .ok_or("geometry.coordinates must be [lon, lat] or [lon, lat, alt]")?;
    let coord = |i: usize, what: &str| {
        c[i].as_f64()
            .ok_or_else(|| format!("geometry.coordinates[{i}] ({what}) is not a number"))
    };
    let props = &feature["properties"];
    let time_ms = props["time_ms"]
        .as_i64()
        .ok_or("properties.time_ms is missing or not a whole number")?;
    let source = props["source"]
        .as_str()
        .unwrap_or(tracker::LINK)
        .to_string();
    let optional = |key: &str| -> Result<Option<f64>, String> {
        match &props[key] {
            serde_json::Value::Null => Ok(None),
            v => v
                .as_f64()
                .map(Some)
                .ok_or_else(|| format!("properties.{key} is not a number")),
        }
    };
    let fix = Fix {
        time_ms,
        lon_deg: coord(0, "longitude")?,
        lat_deg: coord(1, "latitude")?,
        alt_m: if c.len() == 3 {
            Some(coord(2, "altitude")?)
        } else {
            None
        },
        course_deg: optional("course_deg")?,
        speed_mps: optional("speed_mps")?,
    };
    check_fix(&source, &fix)?;
    Ok(Some((source, fix)))
}

/// Our GeoJSON export: every feature kept raw as its JSON text; `Point` features are fixes.
pub fn parse_geojson(bytes: &[u8]) -> Result<Vec<LinkRecords>, ImportError> {
    let doc: serde_json::Value = serde_json::from_slice(strip_bom(bytes))
        .map_err(|e| ImportError::File(format!("not JSON: {e}")))?;
    if doc["type"] != "FeatureCollection" {
        return Err(ImportError::File(
            "expected a GeoJSON FeatureCollection (\"type\": \"FeatureCollection\")".into(),
        ));
    }
    let features = doc["features"]
        .as_array()
        .ok_or_else(|| ImportError::File("\"features\" is not an array".into()))?;
    let mut parsed = Vec::with_capacity(features.len());
    for (i, f) in features.iter().enumerate() {
        let decoded = geojson_feature(f).map_err(|what| ImportError::Feature { index: i, what })?;
        parsed.push((f, decoded));
    }
    let Some(first_time) = parsed
        .iter()
        .find_map(|(_, d)| d.as_ref().map(|(_, f)| f.time_ms))
    else {
        return Err(ImportError::File("no Point feature with a time".into()));
    };
    let mut links: Vec<LinkRecords> = Vec::new();
    let mut last = (tracker::LINK.to_string(), first_time);
    for (feature, decoded) in parsed {
        let (link, record) = match decoded {
            Some((source, fix)) => {
                last = (source.clone(), fix.time_ms);
                (
                    source,
                    Ingested {
                        received_at_ms: fix.time_ms,
                        data: feature.to_string().into_bytes(),
                        observations: vec![Observation::Fix(fix)],
                    },
                )
            }
            // Non-fix features take the time and link of the fix before them.
            None => (
                last.0.clone(),
                Ingested {
                    received_at_ms: last.1,
                    data: feature.to_string().into_bytes(),
                    observations: Vec::new(),
                },
            ),
        };
        match links.iter_mut().find(|l| l.link == link) {
            Some(l) => l.records.push(record),
            None => links.push(LinkRecords {
                link,
                records: vec![record],
            }),
        }
    }
    Ok(links)
}

/// Decodes records of an imported CSV or GeoJSON export again (for replay): each record is
/// one CSV row or one GeoJSON feature; anything else is counted as malformed.
#[derive(Debug, Default)]
pub struct ExportCodec {
    counters: CodecCounters,
}

impl ExportCodec {
    /// True when a flight's first raw record shows that it was imported from our export.
    pub fn recognises(first_record: &[u8]) -> bool {
        let head = strip_bom(first_record);
        head.starts_with(CSV_HEADER[0].as_bytes()) || head.starts_with(b"{\"")
    }
}

impl Codec for ExportCodec {
    fn feed(&mut self, bytes: &[u8], received_at_ms: i64, out: &mut Vec<Ingested>) {
        self.counters.records += 1;
        let decoded = match strip_bom(bytes).first() {
            Some(b'{') => serde_json::from_slice(bytes)
                .map_err(|e| e.to_string())
                .and_then(|v| geojson_feature(&v)),
            _ => std::str::from_utf8(bytes)
                .map_err(|e| e.to_string())
                .and_then(csv_row),
        };
        let observations = match decoded {
            Ok(Some((_, fix))) => vec![Observation::Fix(fix)],
            Ok(None) => Vec::new(),
            Err(_) => {
                self.counters.malformed += 1;
                Vec::new()
            }
        };
        out.push(Ingested {
            received_at_ms,
            data: bytes.to_vec(),
            observations,
        });
    }

    fn flush(&mut self, _received_at_ms: i64, _out: &mut Vec<Ingested>) {}

    fn counters(&self) -> CodecCounters {
        self.counters
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decode::nmea::with_checksum;
    use crate::export;

    fn fixes(records: &[Ingested]) -> Vec<Fix> {
        records
            .iter()
            .flat_map(|r| &r.observations)
            .filter_map(|o| match o {
                Observation::Fix(f) => Some(f.clone()),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn nmea_lines_are_dated_by_their_own_sentence_time() {
        let log = format!(
            "$PVER,test\r\n{}{}$PTH,1\r\n{}",
            with_checksum("$GPRMC,235959,A,4807.038,N,01131.000,E,0,0,311223,,"),
            with_checksum("$GPGGA,235959,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            // Past midnight, before any RMC of the new day.
            with_checksum("$GPGGA,000001,4807.038,N,01131.000,E,1,08,0.9,546.4,M,46.9,M,,"),
        );
        let records = parse_nmea(log.as_bytes()).unwrap();
        let t = |r: &Ingested| r.received_at_ms;
        // 2023-12-31 23:59:59 UTC
        let last_second = 1_704_067_199_000;
        assert_eq!(
            t(&records[0]),
            last_second,
            "before the first time: the first time"
        );
        assert_eq!(t(&records[1]), last_second);
        assert_eq!(t(&records[3]), last_second, "no time: the previous line's");
        assert_eq!(t(&records[4]), last_second + 2000, "rolled into 2024-01-01");
        let all: Vec<u8> = records.iter().flat_map(|r| r.data.clone()).collect();
        assert_eq!(all, log.as_bytes());
    }

    #[test]
    fn a_text_line_that_is_not_nmea_is_rejected_by_line_number() {
        let log = format!(
            "{}time,lat,lon\n",
            with_checksum("$GPRMC,120000,A,4807.038,N,01131.000,E,0,0,311223,,")
        );
        let err = parse_nmea(log.as_bytes()).unwrap_err();
        assert!(matches!(err, ImportError::Line { line: 2, .. }), "{err}");
    }

    #[test]
    fn a_log_without_a_dated_rmc_cannot_be_imported() {
        let log = with_checksum("$GPGGA,120000,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
        assert!(matches!(
            parse_nmea(log.as_bytes()),
            Err(ImportError::File(_))
        ));
    }

    #[test]
    fn tlog_frames_are_dated_by_their_prefix_and_decoded() {
        use homeward_firmware::mavlink::msg::GlobalPositionInt;
        use homeward_firmware::mavlink::{FrameWriter, MAX_FRAME};
        let mut w = FrameWriter::new(1, 1);
        let mut log = Vec::new();
        for i in 0..3u8 {
            let mut buf = [0u8; MAX_FRAME];
            let n = w.write(
                &GlobalPositionInt {
                    lat_e7: 396_000_000 + i32::from(i),
                    lon_e7: -1_040_000_000,
                    alt_mm: 1_600_000,
                    ..Default::default()
                },
                &mut buf,
            );
            let us: u64 = 1_700_000_000_000_000 + u64::from(i) * 250_000;
            log.extend(us.to_be_bytes());
            log.extend(&buf[..n]);
        }
        let records = parse_tlog(&log).unwrap();
        assert_eq!(records.len(), 3);
        assert_eq!(records[2].received_at_ms, 1_700_000_000_500);
        let f = fixes(&records);
        assert_eq!(f.len(), 3);
        assert!((f[2].lat_deg - 39.600_000_2).abs() < 1e-9);
        assert_eq!(detect(Path::new("x.bin"), &log), Kind::Tlog);
    }

    #[test]
    fn a_truncated_tlog_names_the_record() {
        let mut log = 1_700_000_000_000_000u64.to_be_bytes().to_vec();
        log.extend([0xFD, 20, 0, 0, 0, 1, 1]);
        let err = parse_tlog(&log).unwrap_err();
        assert!(
            matches!(
                err,
                ImportError::TlogRecord {
                    record: 1,
                    offset: 0,
                    ..
                }
            ),
            "{err}"
        );
    }

    fn sample_fixes() -> Vec<Fix> {
        (0..5)
            .map(|i| Fix {
                time_ms: 1_682_169_217_000 + i * 1000,
                lat_deg: 39.6 + i as f64 * 1e-4,
                lon_deg: -104.04,
                alt_m: (i != 2).then_some(1595.3 + i as f64),
                course_deg: Some(233.0),
                speed_mps: (i != 3).then_some(1.5),
            })
            .collect()
    }

    #[test]
    fn our_csv_export_reads_back_to_the_same_fixes() {
        let text = export::csv("autopilot", &sample_fixes());
        let links = parse(Kind::Csv, text.as_bytes()).unwrap();
        assert_eq!(links.len(), 1);
        assert_eq!(links[0].link, "autopilot");
        assert_eq!(links[0].records.len(), 6, "header + five rows");
        assert_eq!(fixes(&links[0].records), sample_fixes());
    }

    #[test]
    fn our_geojson_export_reads_back_to_the_same_fixes() {
        let doc = export::geojson("x", "tracker", &sample_fixes()).to_string();
        let links = parse(Kind::GeoJson, doc.as_bytes()).unwrap();
        assert_eq!(links[0].records.len(), 6, "track line + five points");
        let back = fixes(&links[0].records);
        assert_eq!(back.len(), 5);
        for (a, b) in back.iter().zip(sample_fixes()) {
            assert_eq!(
                (a.time_ms, a.alt_m.is_some(), a.speed_mps.is_some()),
                (b.time_ms, b.alt_m.is_some(), b.speed_mps.is_some())
            );
            assert!((a.lat_deg - b.lat_deg).abs() < 1e-12 && (a.lon_deg - b.lon_deg).abs() < 1e-12);
        }
    }

    #[test]
    fn a_bad_csv_cell_is_named_with_its_line() {
        let text = export::csv("tracker", &sample_fixes());
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut cells: Vec<&str> = lines[2].split(',').collect();
        cells[3] = "north";
        lines[2] = cells.join(",");
        let text = lines.join("\n");
        let err = parse(Kind::Csv, text.as_bytes()).unwrap_err();
        assert_eq!(
            err,
            ImportError::Line {
                line: 3,
                what: "lat_deg \"north\" is not a number".into()
            }
        );
    }

    #[test]
    fn export_records_decode_again_for_replay() {
        let text = export::csv("tracker", &sample_fixes());
        let mut codec = ExportCodec::default();
        let mut out = Vec::new();
        for line in text.split_inclusive('\n') {
            codec.feed(line.as_bytes(), 0, &mut out);
        }
        assert!(ExportCodec::recognises(text.as_bytes()));
        assert_eq!(fixes(&out), sample_fixes());
        assert_eq!(codec.counters().malformed, 0);
    }
}
