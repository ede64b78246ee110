//! Importing a recorded flight: raw NMEA logs, MAVLink telemetry logs (tlogs), tracker logs
//! (aprs.fi raw exports, UKHAS sentence logs, auto_rx telemetry logs) and our own CSV /
//! GeoJSON exports become a new flight. Every line or record is kept raw, dated by its
//! own time rather than the time of the import, so that a replay paces it as it was flown.

use std::path::Path;

use homeward_wire::ImportSummary;

mod exports;
mod nmea;
mod tlog;
mod trackers;

pub use exports::{csv_row, geojson_feature, parse_csv, parse_geojson, ExportCodec};
pub use nmea::parse_nmea;
pub use tlog::parse_tlog;
pub use trackers::{parse_aprs, parse_auto_rx, parse_date, parse_ukhas};

use crate::decode::codec::link;
use crate::decode::Ingested;
use crate::export::CSV_HEADER;
use crate::store::{now_ms, NewFlight, Store};

/// Records per store transaction during an import.
const BATCH: usize = 2000;

/// What kind of file an import reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Nmea,
    Tlog,
    Csv,
    GeoJson,
    Aprs,
    Ukhas,
    AutoRx,
}

/// What an import needs beyond the file for some formats.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    /// UTC date of the last UKHAS sentence (the sentences state only a time of day).
    pub date: Option<chrono::NaiveDate>,
    /// Payload callsigns whose positions become fixes; empty: every one in the file.
    pub callsigns: Vec<String>,
    /// Field layouts of UKHAS payloads, by callsign.
    pub ukhas_layouts: std::collections::BTreeMap<String, crate::decode::ukhas::Layout>,
}

impl Kind {
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Nmea => "nmea",
            Kind::Tlog => "tlog",
            Kind::Csv => "csv",
            Kind::GeoJson => "geojson",
            Kind::Aprs => "aprs",
            Kind::Ukhas => "ukhas",
            Kind::AutoRx => "auto-rx",
        }
    }

    /// Every kind (an unknown `kind=` is answered with their names in this order).
    pub const ALL: [Kind; 7] = [
        Kind::Nmea,
        Kind::Tlog,
        Kind::Csv,
        Kind::GeoJson,
        Kind::Aprs,
        Kind::Ukhas,
        Kind::AutoRx,
    ];

    /// The kind named `word` (as [`Kind::as_str`] spells it).
    pub fn from_word(word: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.as_str() == word)
    }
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

/// Picks the reader: tracker logs by their content (whatever their extension), then by
/// extension, then by content for files without a telling one.
pub fn detect(path: &Path, bytes: &[u8]) -> Kind {
    if let Some(kind) = detect_tracker_log(bytes) {
        return kind;
    }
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

/// aprs.fi exports, UKHAS logs and auto_rx logs, told by their first lines.
fn detect_tracker_log(bytes: &[u8]) -> Option<Kind> {
    let head = strip_bom(&bytes[..bytes.len().min(64 * 1024)]);
    let head = String::from_utf8_lossy(head);
    let mut lines = head.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines.next()?;
    if first.starts_with(crate::decode::json_sources::AUTO_RX_HEADER) {
        return Some(Kind::AutoRx);
    }
    if crate::decode::aprs_codec::aprs_fi_prefix(first.as_bytes())
        .is_some_and(|(_, rest)| crate::decode::aprs::parse_tnc2(rest).is_ok())
    {
        return Some(Kind::Aprs);
    }
    // A header line (habitat's CSV export) may come before the first sentence.
    std::iter::once(first)
        .chain(lines.take(4))
        .any(|l| l.contains("$$") && l.contains('*'))
        .then_some(Kind::Ukhas)
}

pub(crate) fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)
}

/// Parses a whole file into raw records and their observations, per link.
pub fn parse(kind: Kind, bytes: &[u8]) -> Result<Vec<LinkRecords>, ImportError> {
    parse_with(kind, bytes, &ImportOptions::default())
}

/// [`parse`] with the options some tracker logs need.
pub fn parse_with(
    kind: Kind,
    bytes: &[u8],
    options: &ImportOptions,
) -> Result<Vec<LinkRecords>, ImportError> {
    let one = |link: &str, records| -> Result<Vec<LinkRecords>, ImportError> {
        Ok(vec![LinkRecords {
            link: link.into(),
            records,
        }])
    };
    match kind {
        Kind::Aprs => one(link::APRS, parse_aprs(bytes, options)?),
        Kind::Ukhas => one(link::UKHAS, parse_ukhas(bytes, options)?),
        Kind::AutoRx => one(link::AUTO_RX, parse_auto_rx(bytes, options)?),
        Kind::Nmea => Ok(vec![LinkRecords {
            link: link::TRACKER.into(),
            records: parse_nmea(bytes)?,
        }]),
        Kind::Tlog => Ok(vec![LinkRecords {
            link: link::AUTOPILOT.into(),
            records: parse_tlog(bytes)?,
        }]),
        Kind::Csv => parse_csv(bytes),
        Kind::GeoJson => parse_geojson(bytes),
    }
}

/// A file read and parsed, not yet stored.
#[derive(Debug)]
pub struct Parsed {
    pub kind: Kind,
    /// The file's stem, the flight's name unless one is given.
    pub stem: String,
    pub links: Vec<LinkRecords>,
}

/// Reads and parses `path`: nothing is stored unless the whole file is good.
pub fn read_file(path: &Path) -> anyhow::Result<Parsed> {
    read_file_with(path, &ImportOptions::default())
}

/// [`read_file`] with the options some tracker logs need.
pub fn read_file_with(path: &Path, options: &ImportOptions) -> anyhow::Result<Parsed> {
    let bytes =
        std::fs::read(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let kind = detect(path, &bytes);
    let links = parse_with(kind, &bytes, options)
        .map_err(|e| anyhow::anyhow!("{} ({} file): {e}", path.display(), kind.as_str()))?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "Imported flight".into());
    Ok(Parsed { kind, stem, links })
}

/// Creates the flight (launch site = first fix) and stores every record.
pub async fn store_flight(
    store: &Store,
    name: String,
    kind: Kind,
    links: Vec<LinkRecords>,
) -> anyhow::Result<ImportSummary> {
    let first_fix = links
        .iter()
        .flat_map(|l| &l.records)
        .flat_map(|r| &r.observations)
        .find_map(|o| o.fix().cloned());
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
    let mut summary = ImportSummary {
        flight_id,
        kind: kind.as_str().into(),
        records: 0,
        fixes: 0,
        first_ms: None,
        last_ms: None,
        max_alt_m: None,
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
            summary.records += batch.len() as u64;
            let stored = store.ingest(flight_id, &link, batch).await?;
            summary.fixes += stored.fixes.len() as u64;
            for alt in stored.fixes.iter().filter_map(|(_, f)| f.alt_m) {
                summary.max_alt_m = Some(summary.max_alt_m.map_or(alt, |m: f64| m.max(alt)));
            }
        }
    }
    Ok(summary)
}

#[cfg(test)]
pub(crate) mod tests {
    use homeward_wire::Fix;

    use crate::decode::Ingested;

    pub(crate) fn fixes(records: &[Ingested]) -> Vec<Fix> {
        records
            .iter()
            .flat_map(|r| &r.observations)
            .filter_map(|o| o.fix().cloned())
            .collect()
    }
}
