//! Our own CSV and GeoJSON exports read back, at import and again at replay.

use geojson::{Feature, FeatureCollection, GeometryValue};
use homeward_wire::{Fix, Source, UnknownWord};

use super::{strip_bom, ImportError, LinkRecords};
use crate::decode::{Codec, CodecCounters, Ingested, Observation};
use crate::export::CSV_HEADER;

/// Why one CSV row or GeoJSON feature of our export is not a fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordError {
    #[error("expected a CSV row, found an empty line")]
    EmptyLine,
    #[error("not a CSV row: {0}")]
    NotCsv(String),
    #[error("expected {} columns ({}), found {found}", CSV_HEADER.len(), CSV_HEADER.join(","))]
    Columns { found: usize },
    #[error("{column} {value:?} is not a number")]
    NotANumber { column: &'static str, value: String },
    #[error("{0} is empty")]
    Empty(&'static str),
    #[error("time_ms {0:?} is not a whole number")]
    Time(String),
    #[error(transparent)]
    Source(#[from] UnknownWord),
    #[error("lat_deg {0} is outside -90..90")]
    Latitude(f64),
    #[error("lon_deg {0} is outside -180..180")]
    Longitude(f64),
    #[error("not a GeoJSON Feature: {0}")]
    NotAFeature(String),
    #[error("geometry.coordinates must be [lon, lat] or [lon, lat, alt]")]
    Coordinates,
    #[error("properties.time_ms is missing or not a whole number")]
    FeatureTime,
    #[error("properties.{0} is not a number")]
    Property(&'static str),
    #[error("not UTF-8 text: {0}")]
    Utf8(#[from] std::str::Utf8Error),
}

/// One row of our CSV export as (source, fix); `Ok(None)` for the header row.
pub fn csv_row(line: &str) -> Result<Option<(Source, Fix)>, RecordError> {
    let line = line.trim_start_matches('\u{feff}').trim_end();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(line.as_bytes());
    let Some(record) = reader.records().next() else {
        return Err(RecordError::EmptyLine);
    };
    let record = record.map_err(|e| RecordError::NotCsv(e.to_string()))?;
    if record.iter().eq(CSV_HEADER) {
        return Ok(None);
    }
    if record.len() != CSV_HEADER.len() {
        return Err(RecordError::Columns {
            found: record.len(),
        });
    }
    let cell = |i: usize| record.get(i).unwrap_or_default();
    let number = |i: usize| -> Result<Option<f64>, RecordError> {
        let s = cell(i);
        if s.is_empty() {
            return Ok(None);
        }
        s.parse::<f64>()
            .map(Some)
            .map_err(|_| RecordError::NotANumber {
                column: CSV_HEADER[i],
                value: s.into(),
            })
    };
    let required = |i: usize| number(i)?.ok_or(RecordError::Empty(CSV_HEADER[i]));
    let time_ms = cell(1)
        .parse::<i64>()
        .map_err(|_| RecordError::Time(cell(1).into()))?;
    let source: Source = cell(2).parse()?;
    let fix = Fix {
        time_ms,
        lat_deg: required(3)?,
        lon_deg: required(4)?,
        alt_m: number(5)?,
        course_deg: number(6)?,
        speed_mps: number(7)?,
    };
    check_fix(&fix)?;
    Ok(Some((source, fix)))
}

fn check_fix(fix: &Fix) -> Result<(), RecordError> {
    if !(-90.0..=90.0).contains(&fix.lat_deg) {
        return Err(RecordError::Latitude(fix.lat_deg));
    }
    if !(-180.0..=180.0).contains(&fix.lon_deg) {
        return Err(RecordError::Longitude(fix.lon_deg));
    }
    Ok(())
}

/// Adds a record to its link's list, starting the list at the link's first record.
fn push_record(links: &mut Vec<LinkRecords>, source: Source, record: Ingested) {
    match links.iter_mut().find(|l| l.link == source.as_str()) {
        Some(l) => l.records.push(record),
        None => links.push(LinkRecords {
            link: source.to_string(),
            records: vec![record],
        }),
    }
}

/// Our CSV export: one record per line (the header too), each row one fix.
pub fn parse_csv(bytes: &[u8]) -> Result<Vec<LinkRecords>, ImportError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| ImportError::File(RecordError::from(e).to_string()))?;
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
        match csv_row(line).map_err(|e| at(e.to_string()))? {
            Some((source, fix)) => rows.push((line, source, fix)),
            None => return Err(at("a second header row".into())),
        }
    }
    let mut links: Vec<LinkRecords> = Vec::new();
    for (line, source, fix) in rows {
        let record = Ingested {
            received_at_ms: fix.time_ms,
            data: line.as_bytes().to_vec(),
            observations: vec![Observation::Fix(fix)],
        };
        push_record(&mut links, source, record);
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
pub fn geojson_feature(feature: &Feature) -> Result<Option<(Source, Fix)>, RecordError> {
    let Some(GeometryValue::Point { coordinates: c }) = feature.geometry.as_ref().map(|g| &g.value)
    else {
        return Ok(None);
    };
    if !(2..=3).contains(&c.len()) {
        return Err(RecordError::Coordinates);
    }
    let time_ms = feature
        .property("time_ms")
        .and_then(|t| t.as_i64())
        .ok_or(RecordError::FeatureTime)?;
    let source = match feature.property("source").and_then(|s| s.as_str()) {
        Some(s) => s.parse()?,
        None => Source::Tracker,
    };
    let optional = |key: &'static str| -> Result<Option<f64>, RecordError> {
        match feature.property(key) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(v) => v.as_f64().map(Some).ok_or(RecordError::Property(key)),
        }
    };
    let fix = Fix {
        time_ms,
        lon_deg: c[0],
        lat_deg: c[1],
        alt_m: c.as_slice().get(2).copied(),
        course_deg: optional("course_deg")?,
        speed_mps: optional("speed_mps")?,
    };
    check_fix(&fix)?;
    Ok(Some((source, fix)))
}

/// One feature's raw text back into a feature (a replayed record).
fn feature_from_bytes(bytes: &[u8]) -> Result<Feature, RecordError> {
    serde_json::from_slice(strip_bom(bytes)).map_err(|e| RecordError::NotAFeature(e.to_string()))
}

/// Our GeoJSON export: every feature kept raw as its JSON text; `Point` features are fixes.
pub fn parse_geojson(bytes: &[u8]) -> Result<Vec<LinkRecords>, ImportError> {
    let text = std::str::from_utf8(strip_bom(bytes))
        .map_err(|e| ImportError::File(RecordError::from(e).to_string()))?;
    let doc: FeatureCollection = text
        .parse()
        .map_err(|e| ImportError::File(format!("not a GeoJSON FeatureCollection: {e}")))?;
    let mut parsed = Vec::with_capacity(doc.features.len());
    for (i, f) in doc.features.into_iter().enumerate() {
        let decoded = geojson_feature(&f).map_err(|e| ImportError::Feature {
            index: i,
            what: e.to_string(),
        })?;
        parsed.push((f, decoded));
    }
    let Some(first_time) = parsed
        .iter()
        .find_map(|(_, d)| d.as_ref().map(|(_, f)| f.time_ms))
    else {
        return Err(ImportError::File("no Point feature with a time".into()));
    };
    let mut links: Vec<LinkRecords> = Vec::new();
    let mut last = (Source::Tracker, first_time);
    for (feature, decoded) in parsed {
        let data = feature.to_string().into_bytes();
        let (source, record) = match decoded {
            Some((source, fix)) => {
                last = (source.clone(), fix.time_ms);
                let record = Ingested {
                    received_at_ms: fix.time_ms,
                    data,
                    observations: vec![Observation::Fix(fix)],
                };
                (source, record)
            }
            // Non-fix features take the time and link of the fix before them.
            None => {
                let record = Ingested {
                    received_at_ms: last.1,
                    data,
                    observations: Vec::new(),
                };
                (last.0.clone(), record)
            }
        };
        push_record(&mut links, source, record);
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
    /// True when a link's first raw record shows that it was imported from our export: the
    /// CSV header, a CSV row (a second source's rows start without the header, which is
    /// kept with the first) or a GeoJSON feature.
    pub fn recognises(first_record: &[u8]) -> bool {
        let head = strip_bom(first_record);
        head.starts_with(CSV_HEADER[0].as_bytes())
            || head.starts_with(b"{\"")
            || std::str::from_utf8(head).is_ok_and(|l| matches!(csv_row(l), Ok(Some(_))))
    }
}

impl Codec for ExportCodec {
    fn feed(&mut self, bytes: &[u8], received_at_ms: i64, out: &mut Vec<Ingested>) {
        self.counters.records += 1;
        let decoded = match strip_bom(bytes).first() {
            Some(b'{') => feature_from_bytes(bytes).and_then(|f| geojson_feature(&f)),
            _ => std::str::from_utf8(bytes)
                .map_err(RecordError::from)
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
    use crate::export;
    use crate::import::tests::fixes;
    use crate::import::{parse, Kind};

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
    fn a_second_sources_rows_are_recognised_as_our_export_and_link_protocols_are_not() {
        let text = export::csv("W3EAX-11", &sample_fixes());
        let row = text.lines().nth(1).unwrap();
        assert!(ExportCodec::recognises(row.as_bytes()), "{row}");
        for other in [
            "$GPRMC,131337.00,A,3936.4723,N,10402.4822,W,0.00,233.0,220423,,,A*79\r\n",
            "W3EAX-10>APLIGA,WIDE2,qAR,KC3BHK-1:/144645h3941.48N/07718.32WO280/007/A=018692 056TxC",
            "$$LetFik2,1,12:00:00,50.1,14.4,10230,7,8*3F4A",
        ] {
            assert!(!ExportCodec::recognises(other.as_bytes()), "{other}");
        }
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
