//! Importing a recorded flight: raw NMEA logs, MAVLink telemetry logs (tlogs) and our own
//! CSV / GeoJSON exports become a new flight. Every line or record is kept raw, dated by its
//! own time rather than the time of the import, so that a replay paces it as it was flown.

use std::path::Path;

use homeward_wire::ImportSummary;

mod exports;
mod nmea;
mod tlog;

pub use exports::{csv_row, geojson_feature, parse_csv, parse_geojson, ExportCodec};
pub use nmea::parse_nmea;
pub use tlog::parse_tlog;

use crate::export::CSV_HEADER;
use crate::links::{autopilot, tracker};
use crate::store::{now_ms, Ingested, NewFlight, Observation, Store};

/// Records per store transaction during an import.
const BATCH: usize = 2000;

/// What kind of file an import reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Nmea,
    Tlog,
    Csv,
    GeoJson,
}

impl Kind {
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Nmea => "nmea",
            Kind::Tlog => "tlog",
            Kind::Csv => "csv",
            Kind::GeoJson => "geojson",
        }
    }

    /// The kind named `word` (as [`Kind::as_str`] spells it).
    pub fn from_word(word: &str) -> Option<Kind> {
        [Kind::Nmea, Kind::Tlog, Kind::Csv, Kind::GeoJson]
            .into_iter()
            .find(|k| k.as_str() == word)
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

pub(crate) fn strip_bom(bytes: &[u8]) -> &[u8] {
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
    let bytes =
        std::fs::read(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let kind = detect(path, &bytes);
    let links = parse(kind, &bytes).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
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
    let mut summary = ImportSummary {
        flight_id,
        kind: kind.as_str().into(),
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
            summary.records += batch.len() as u64;
            let stored = store.ingest(flight_id, &link, batch).await?;
            summary.fixes += stored.fixes.len() as u64;
        }
    }
    Ok(summary)
}

#[cfg(test)]
pub(crate) mod tests {
    use homeward_wire::Fix;

    use crate::store::{Ingested, Observation};

    pub(crate) fn fixes(records: &[Ingested]) -> Vec<Fix> {
        records
            .iter()
            .flat_map(|r| &r.observations)
            .filter_map(|o| match o {
                Observation::Fix(f) => Some(f.clone()),
                _ => None,
            })
            .collect()
    }
}
