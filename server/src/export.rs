//! Track exports as other tools read them: GPX, KML, CSV and GeoJSON. Pure formatters: a
//! flight's name and fixes in, the file's text out. The CSV and GeoJSON shapes are also what
//! `homeward import` reads back (see [`crate::import`]).

use std::fmt::Write as _;

use chrono::{DateTime, SecondsFormat};
use homeward_wire::Fix;
use quick_xml::escape::escape;

/// The export formats, by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Gpx,
    Kml,
    Csv,
    GeoJson,
}

/// Column header of the CSV export; `homeward import` recognises a CSV file by it.
pub const CSV_HEADER: [&str; 8] = [
    "time_utc",
    "time_ms",
    "source",
    "lat_deg",
    "lon_deg",
    "alt_m",
    "course_deg",
    "speed_mps",
];

impl Format {
    pub const ALL: [Format; 4] = [Format::Gpx, Format::Kml, Format::Csv, Format::GeoJson];

    pub fn extension(self) -> &'static str {
        match self {
            Format::Gpx => "gpx",
            Format::Kml => "kml",
            Format::Csv => "csv",
            Format::GeoJson => "geojson",
        }
    }

    /// The registered media type, so that browsers and GIS tools open the file right.
    pub fn content_type(self) -> &'static str {
        match self {
            Format::Gpx => "application/gpx+xml",
            Format::Kml => "application/vnd.google-earth.kml+xml",
            Format::Csv => "text/csv; charset=utf-8",
            Format::GeoJson => "application/geo+json",
        }
    }

    /// Formats a flight's track from one source (`tracker` or `autopilot`).
    pub fn render(self, name: &str, source: &str, fixes: &[Fix]) -> String {
        match self {
            Format::Gpx => gpx(name, fixes),
            Format::Kml => kml(name, fixes),
            Format::Csv => csv(source, fixes),
            Format::GeoJson => geojson(name, source, fixes).to_string(),
        }
    }
}

/// A file name for the download: the flight's name reduced to characters safe in any file
/// system and in a `Content-Disposition` header.
pub fn file_name(flight_id: i64, name: &str, source: &str, format: Format) -> String {
    let mut stem: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    stem = stem.trim_matches('_').to_string();
    if stem.is_empty() {
        stem = format!("flight-{flight_id}");
    }
    format!("{stem}-{source}.{}", format.extension())
}

fn iso_time(time_ms: i64) -> String {
    DateTime::from_timestamp_millis(time_ms)
        .unwrap_or_default()
        .to_rfc3339_opts(SecondsFormat::Millis, true)
}

/// GPX 1.1: one track, one segment, a `trkpt` per fix with elevation and time.
pub fn gpx(name: &str, fixes: &[Fix]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <gpx version=\"1.1\" creator=\"Homeward\" xmlns=\"http://www.topografix.com/GPX/1/1\">\n",
    );
    let _ = writeln!(
        s,
        "  <trk>\n    <name>{}</name>\n    <trkseg>",
        escape(name)
    );
    for f in fixes {
        let _ = write!(
            s,
            "      <trkpt lat=\"{}\" lon=\"{}\">",
            f.lat_deg, f.lon_deg
        );
        if let Some(alt_m) = f.alt_m {
            let _ = write!(s, "<ele>{alt_m}</ele>");
        }
        let _ = writeln!(s, "<time>{}</time></trkpt>", iso_time(f.time_ms));
    }
    s.push_str("    </trkseg>\n  </trk>\n</gpx>\n");
    s
}

/// KML 2.2: the track as an absolute-altitude `LineString`, so that Google Earth draws it
/// in the air where it flew rather than clamped to the ground.
pub fn kml(name: &str, fixes: &[Fix]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <kml xmlns=\"http://www.opengis.net/kml/2.2\">\n  <Document>\n",
    );
    let name = escape(name);
    let _ = writeln!(
        s,
        "    <name>{name}</name>\n    <Placemark>\n      <name>{name}</name>\n      <LineString>\n        \
         <altitudeMode>absolute</altitudeMode>\n        <coordinates>"
    );
    for f in fixes {
        let _ = writeln!(
            s,
            "          {},{},{}",
            f.lon_deg,
            f.lat_deg,
            f.alt_m.unwrap_or(0.0)
        );
    }
    s.push_str(
        "        </coordinates>\n      </LineString>\n    </Placemark>\n  </Document>\n</kml>\n",
    );
    s
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// CSV with [`CSV_HEADER`]: one row per fix, empty cells for values the fix lacks.
pub fn csv(source: &str, fixes: &[Fix]) -> String {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    // Writing to a Vec cannot fail.
    let _ = w.write_record(CSV_HEADER);
    for f in fixes {
        let _ = w.write_record([
            iso_time(f.time_ms),
            f.time_ms.to_string(),
            source.to_string(),
            f.lat_deg.to_string(),
            f.lon_deg.to_string(),
            opt(f.alt_m),
            opt(f.course_deg),
            opt(f.speed_mps),
        ]);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// GeoJSON (RFC 7946): the track as a `LineString` feature, then one `Point` feature per fix
/// carrying its time, course and speed, which is what a re-import reads.
pub fn geojson(name: &str, source: &str, fixes: &[Fix]) -> serde_json::Value {
    let position = |f: &Fix| match f.alt_m {
        Some(alt_m) => serde_json::json!([f.lon_deg, f.lat_deg, alt_m]),
        None => serde_json::json!([f.lon_deg, f.lat_deg]),
    };
    let mut features = vec![serde_json::json!({
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": fixes.iter().map(position).collect::<Vec<_>>()},
        "properties": {"name": name, "source": source},
    })];
    features.extend(fixes.iter().map(|f| point_feature(source, f)));
    serde_json::json!({"type": "FeatureCollection", "features": features})
}

/// One fix as a GeoJSON `Point` feature.
pub fn point_feature(source: &str, f: &Fix) -> serde_json::Value {
    let coordinates = match f.alt_m {
        Some(alt_m) => serde_json::json!([f.lon_deg, f.lat_deg, alt_m]),
        None => serde_json::json!([f.lon_deg, f.lat_deg]),
    };
    serde_json::json!({
        "type": "Feature",
        "geometry": {"type": "Point", "coordinates": coordinates},
        "properties": {
            "source": source,
            "time_ms": f.time_ms,
            "time_utc": iso_time(f.time_ms),
            "course_deg": f.course_deg,
            "speed_mps": f.speed_mps,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fix(time_ms: i64, alt_m: Option<f64>) -> Fix {
        Fix {
            time_ms,
            lat_deg: 39.6,
            lon_deg: -104.05,
            alt_m,
            course_deg: Some(90.0),
            speed_mps: None,
        }
    }

    #[test]
    fn gpx_escapes_the_flight_name() {
        let doc = gpx("A & B <test>", &[]);
        assert!(doc.contains("<name>A &amp; B &lt;test&gt;</name>"), "{doc}");
    }

    #[test]
    fn gpx_times_are_iso_8601_utc() {
        // 2023-04-22 13:13:37 UTC
        let doc = gpx("x", &[fix(1_682_169_217_000, Some(1595.3))]);
        assert!(
            doc.contains("<ele>1595.3</ele><time>2023-04-22T13:13:37.000Z</time>"),
            "{doc}"
        );
    }

    #[test]
    fn csv_leaves_missing_values_empty() {
        let text = csv("tracker", &[fix(0, None)]);
        let row = text.lines().nth(1).unwrap();
        assert_eq!(row, "1970-01-01T00:00:00.000Z,0,tracker,39.6,-104.05,,90,");
    }

    #[test]
    fn file_names_keep_only_safe_characters() {
        assert_eq!(
            file_name(3, "EOSS 340/23 \"x\"", "tracker", Format::Kml),
            "EOSS_340_23__x-tracker.kml"
        );
        assert_eq!(
            file_name(3, "???", "autopilot", Format::Gpx),
            "flight-3-autopilot.gpx"
        );
    }
}
