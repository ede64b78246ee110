//! Recorded flights in and out: `homeward import` of real logs, the export files read back by
//! an XML parser and by the importer itself, and replay of an imported flight over the live
//! WebSocket of a real server process.

mod support;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use futures_util::StreamExt;
use homeward_wire::{ApiError, Fix, ImportSummary, LiveMessage, ReplayState};
use quick_xml::events::Event;
use support::{import, shared_data, track, Server};

/// 2023-04-22 13:13:37 UTC, the first sentence of EOSS-340-23.
const EOSS_340_FIRST_MS: i64 = 1_682_169_217_000;

fn eoss_340() -> PathBuf {
    shared_data().join("flights/EOSS-340-23.nmea")
}

fn token(server: &Server) -> String {
    std::fs::read_to_string(server.data_dir.join("token"))
        .unwrap()
        .trim()
        .to_string()
}

#[test]
fn a_balloon_nmea_log_imports_every_line_dated_by_its_own_sentences() {
    let dir = tempfile::tempdir().unwrap();
    let s = import(dir.path(), &eoss_340(), &["--name", "EOSS 340"]).unwrap();
    // 14,980 lines, one record each; 7,490 GGA+RMC epochs, all with a fix.
    assert_eq!(s["records"], 14_980);
    assert_eq!(s["fixes"], 7_490);
    assert_eq!(s["first_ms"], EOSS_340_FIRST_MS);
    // Last sentence: 15:26:33 the same day.
    assert_eq!(
        s["last_ms"],
        EOSS_340_FIRST_MS + (2 * 3600 + 12 * 60 + 56) * 1000
    );
}

#[test]
fn a_skydive_log_with_proprietary_sentences_imports_its_gnss_fixes() {
    let dir = tempfile::tempdir().unwrap();
    let file = shared_data().join("flights/skydive-canopy/TESTLOG-01.TXT");
    let s = import(dir.path(), &file, &[]).unwrap();
    assert_eq!(
        s["records"], 20_373,
        "every line kept, $PIMU/$PENV/$PTH included"
    );
    // The first GNSS sentence is an RMC at 15:55:04 on 2022-08-07; the 23 lines before it
    // ($PVER, $PIMU, $PENV) carry no time and take that one.
    assert_eq!(s["first_ms"], 1_659_887_704_000_i64);
    assert!(s["fixes"].as_i64().unwrap() > 1000, "{s}");
}

#[test]
fn a_file_that_is_not_a_flight_log_is_refused_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("notes.txt");
    std::fs::write(
        &file,
        "$GPRMC,131337.00,A,3936.4723,N,10402.4822,W,0.00,233.0,220423,,,A*79\r\nhello world\r\n",
    )
    .unwrap();
    let err = import(dir.path(), &file, &[]).unwrap_err();
    assert!(err.contains("line 2"), "{err}");
    assert!(err.contains("NMEA"), "{err}");
    assert!(
        !dir.path().join("homeward.sqlite").exists(),
        "a refused file leaves no store (and no empty flight) behind"
    );
}

#[tokio::test(flavor = "multi_thread")]
async fn a_tlog_imports_as_autopilot_fixes_at_their_logged_times() {
    use homeward_firmware::mavlink::msg::GlobalPositionInt;
    use homeward_firmware::mavlink::{FrameWriter, MAX_FRAME};
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("flight.tlog");
    let mut w = FrameWriter::new(1, 1);
    let mut log = Vec::new();
    for i in 0..10i32 {
        let mut buf = [0u8; MAX_FRAME];
        let n = w.write(
            &GlobalPositionInt {
                lat_e7: 396_000_000 + 1000 * i,
                lon_e7: -1_040_000_000,
                alt_mm: 1_600_000 + 5000 * i,
                ..Default::default()
            },
            &mut buf,
        );
        log.extend((1_700_000_000_000_000u64 + 200_000 * i as u64).to_be_bytes());
        log.extend(&buf[..n]);
    }
    std::fs::write(&file, &log).unwrap();
    let s = import(dir.path(), &file, &[]).unwrap();
    assert_eq!(
        (s["records"].as_i64(), s["fixes"].as_i64()),
        (Some(10), Some(10))
    );
    let server = Server::start(dir.path(), &[]);
    let fixes = track(&server, s["flight_id"].as_i64().unwrap(), "autopilot").await;
    assert_eq!(fixes.len(), 10);
    assert_eq!(fixes[9].time_ms, 1_700_000_000_000 + 9 * 200);
    assert!((fixes[9].lat_deg - 39.6009).abs() < 1e-9);
    assert!((fixes[9].alt_m.unwrap() - 1645.0).abs() < 1e-9);
    let id = s["flight_id"].as_i64().unwrap();
    let (_, cd, gpx) = download(
        &server,
        &format!("/api/flights/{id}/export.gpx?source=autopilot"),
    )
    .await;
    assert!(cd.ends_with("-autopilot.gpx\""), "{cd}");
    let points = gpx_points(&gpx);
    assert_eq!(points.len(), 10);
    assert!((points[9].0 - 39.6009).abs() < 1e-9);
    let (_, _, tracker_gpx) = download(&server, &format!("/api/flights/{id}/export.gpx")).await;
    assert!(
        gpx_points(&tracker_gpx).is_empty(),
        "the tracker had no fixes"
    );
}

/// `(lat, lon)` of every `trkpt` of a GPX document.
fn gpx_points(doc: &str) -> Vec<(f64, f64)> {
    let mut reader = quick_xml::Reader::from_str(doc);
    let mut points = Vec::new();
    loop {
        match reader.read_event().expect("well-formed GPX") {
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == "trkpt" => {
                let attr = |name: &str| -> f64 {
                    let a = e.try_get_attribute(name).unwrap().expect("lat and lon");
                    a.value.parse().unwrap()
                };
                points.push((attr("lat"), attr("lon")));
            }
            Event::Eof => return points,
            _ => {}
        }
    }
}

/// `(lon, lat, alt)` of every coordinate tuple of a KML document's `coordinates`.
fn kml_coordinates(doc: &str) -> Vec<(f64, f64, f64)> {
    let mut reader = quick_xml::Reader::from_str(doc);
    let mut inside = false;
    let mut text = String::new();
    loop {
        match reader.read_event().expect("well-formed KML") {
            Event::Start(e) if e.name().as_ref() == "coordinates" => inside = true,
            Event::End(e) if e.name().as_ref() == "coordinates" => inside = false,
            Event::Text(t) if inside => text.push_str(&t.xml10_content()),
            Event::Eof => break,
            _ => {}
        }
    }
    text.split_whitespace()
        .map(|tuple| {
            let v: Vec<f64> = tuple.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[1], v[2])
        })
        .collect()
}

async fn download(server: &Server, path: &str) -> (String, String, String) {
    let r = reqwest::get(server.url(path)).await.unwrap();
    assert_eq!(r.status(), 200, "{path}");
    let header = |name: &str| {
        r.headers()
            .get(name)
            .map(|v| v.to_str().unwrap().to_string())
            .unwrap_or_default()
    };
    let (ct, cd) = (header("content-type"), header("content-disposition"));
    (ct, cd, r.text().await.unwrap())
}

#[tokio::test(flavor = "multi_thread")]
async fn exports_hold_every_fix_and_read_back_as_the_same_track() {
    let dir = tempfile::tempdir().unwrap();
    let id = import(dir.path(), &eoss_340(), &["--name", "EOSS 340"]).unwrap()["flight_id"]
        .as_i64()
        .unwrap();
    let server = Server::start(dir.path(), &[]);
    let fixes = track(&server, id, "tracker").await;
    assert_eq!(fixes.len(), 7_490);

    let (ct, cd, gpx) = download(&server, &format!("/api/flights/{id}/export.gpx")).await;
    assert_eq!(ct, "application/gpx+xml");
    assert_eq!(cd, "attachment; filename=\"EOSS_340-tracker.gpx\"");
    let points = gpx_points(&gpx);
    assert_eq!(points.len(), fixes.len());
    // First sentence: 3936.4723 N, 10402.4822 W.
    assert!((points[0].0 - (39.0 + 36.4723 / 60.0)).abs() < 1e-9);
    assert!((points[0].1 + (104.0 + 2.4822 / 60.0)).abs() < 1e-9);

    let (ct, _, kml) = download(&server, &format!("/api/flights/{id}/export.kml")).await;
    assert_eq!(ct, "application/vnd.google-earth.kml+xml");
    let coords = kml_coordinates(&kml);
    assert_eq!(coords.len(), fixes.len());
    let last = fixes.last().unwrap();
    let (lon, lat, alt) = *coords.last().unwrap();
    assert!((lon - last.lon_deg).abs() < 1e-9 && (lat - last.lat_deg).abs() < 1e-9);
    assert_eq!(Some(alt), last.alt_m);

    // The CSV and GeoJSON exports import back to the same fixes.
    for ext in ["csv", "geojson"] {
        let (ct, cd, body) = download(&server, &format!("/api/flights/{id}/export.{ext}")).await;
        assert!(cd.ends_with(&format!("-tracker.{ext}\"")), "{cd}");
        assert!(ct.starts_with(if ext == "csv" {
            "text/csv"
        } else {
            "application/geo+json"
        }));
        let file = dir.path().join(format!("export.{ext}"));
        std::fs::write(&file, body).unwrap();
        let again = import(dir.path(), &file, &[]).unwrap();
        let back = track(&server, again["flight_id"].as_i64().unwrap(), "tracker").await;
        assert_eq!(back.len(), fixes.len(), "{ext}");
        for (a, b) in back.iter().zip(&fixes) {
            assert_eq!(a.time_ms, b.time_ms, "{ext}");
            assert!((a.lat_deg - b.lat_deg).abs() < 1e-12 && (a.lon_deg - b.lon_deg).abs() < 1e-12);
            assert_eq!(a.alt_m.is_some(), b.alt_m.is_some());
        }
    }

    let r = reqwest::get(server.url(&format!("/api/flights/{id}/export.gpx?source=radio")))
        .await
        .unwrap();
    assert_eq!(r.status(), 400);
    assert!(r
        .json::<ApiError>()
        .await
        .unwrap()
        .message
        .contains("source"));
    let r = reqwest::get(server.url("/api/flights/999/export.kml"))
        .await
        .unwrap();
    assert_eq!(r.status(), 404);
}

type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// The next fix of `flight_id` on the live stream, or `None` if none comes within `wait`.
async fn next_fix(ws: &mut Ws, flight_id: i64, wait: Duration) -> Option<Fix> {
    let deadline = Instant::now() + wait;
    loop {
        let left = deadline.checked_duration_since(Instant::now())?;
        let msg = tokio::time::timeout(left, ws.next()).await.ok()??.ok()?;
        let Ok(text) = msg.into_text() else { continue };
        if let Ok(LiveMessage::Fix {
            flight_id: f, fix, ..
        }) = serde_json::from_str(&text)
        {
            if f == flight_id {
                return Some(fix);
            }
        }
    }
}

async fn control(server: &Server, id: i64, body: serde_json::Value) -> reqwest::Response {
    reqwest::Client::new()
        .post(server.url(&format!("/api/flights/{id}/replay")))
        .bearer_auth(token(server))
        .json(&body)
        .send()
        .await
        .unwrap()
}

#[tokio::test(flavor = "multi_thread")]
async fn a_replay_streams_the_flight_in_order_and_obeys_pause_and_seek() {
    let dir = tempfile::tempdir().unwrap();
    let id = import(dir.path(), &eoss_340(), &[]).unwrap()["flight_id"]
        .as_i64()
        .unwrap();
    let server = Server::start(dir.path(), &[]);
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();

    let r = control(
        &server,
        id,
        serde_json::json!({"action": "play", "speed": 100}),
    )
    .await;
    assert_eq!(r.status(), 200);
    let state: ReplayState = r.json().await.unwrap();
    assert!(state.playing);
    assert_eq!(state.duration_ms, (2 * 3600 + 12 * 60 + 56) * 1000);

    let started = Instant::now();
    let mut fixes = Vec::new();
    while fixes.len() < 40 {
        fixes.push(
            next_fix(&mut ws, id, Duration::from_secs(10))
                .await
                .expect("replayed fix"),
        );
    }
    let elapsed = started.elapsed();
    assert_eq!(fixes[0].time_ms, EOSS_340_FIRST_MS);
    assert!(
        fixes.windows(2).all(|w| w[0].time_ms < w[1].time_ms),
        "in order"
    );
    // 39+ s of flight at 100× take at least 0.39 s of wall time (paced, not dumped).
    let flown_s = (fixes[39].time_ms - fixes[0].time_ms) as f64 / 1000.0;
    assert!(
        elapsed.as_secs_f64() >= flown_s / 100.0 * 0.8,
        "{flown_s} s of flight in {elapsed:?}"
    );

    let r = control(&server, id, serde_json::json!({"action": "pause"})).await;
    assert!(!r.json::<ReplayState>().await.unwrap().playing);
    // Whatever was already on its way arrives at once; after that, silence.
    while next_fix(&mut ws, id, Duration::from_millis(300))
        .await
        .is_some()
    {}
    assert_eq!(next_fix(&mut ws, id, Duration::from_secs(1)).await, None);

    let hour_ms = 3_600_000;
    let r = control(
        &server,
        id,
        serde_json::json!({"action": "seek", "position_ms": hour_ms}),
    )
    .await;
    assert_eq!(r.json::<ReplayState>().await.unwrap().position_ms, hour_ms);
    control(
        &server,
        id,
        serde_json::json!({"action": "play", "speed": 100}),
    )
    .await;
    let after = next_fix(&mut ws, id, Duration::from_secs(10))
        .await
        .expect("fix after seek");
    let offset_ms = after.time_ms - EOSS_340_FIRST_MS;
    assert!(
        (hour_ms..hour_ms + 10_000).contains(&offset_ms),
        "first fix after the seek is {offset_ms} ms into the flight"
    );

    let r = control(&server, id, serde_json::json!({"action": "stop"})).await;
    assert_eq!(r.status(), 200);
    // Consoles hear of it on the live stream.
    let stopped = tokio::time::timeout(Duration::from_secs(5), async {
        loop {
            let text = ws.next().await.unwrap().unwrap().into_text().unwrap();
            if let Ok(LiveMessage::Replay { state, replay }) = serde_json::from_str(&text) {
                if state == "cancelled" {
                    return replay;
                }
            }
        }
    })
    .await
    .expect("replay state on the live stream");
    assert_eq!((stopped.flight_id, stopped.playing), (id, false));
    let r = control(&server, id, serde_json::json!({"action": "stop"})).await;
    assert_eq!(r.status(), 409);
}

#[tokio::test(flavor = "multi_thread")]
async fn replay_control_refuses_bad_speeds_and_requests_without_the_token() {
    let dir = tempfile::tempdir().unwrap();
    let id = import(dir.path(), &eoss_340(), &[]).unwrap()["flight_id"]
        .as_i64()
        .unwrap();
    let server = Server::start(dir.path(), &[]);
    for bad in [
        serde_json::json!(500),
        serde_json::json!(0.5),
        serde_json::json!("fast"),
    ] {
        let r = control(
            &server,
            id,
            serde_json::json!({"action": "play", "speed": bad}),
        )
        .await;
        // Out of range: 400 from the replay; not a number: serde's rejection, also a 4xx.
        assert!(r.status().is_client_error(), "speed {bad}: {}", r.status());
        if bad.is_number() {
            assert_eq!(r.status(), 400);
        }
        let e: ApiError = r.json().await.unwrap();
        assert!(e.message.contains("speed"), "{}", e.message);
    }
    let r = control(
        &server,
        id,
        serde_json::json!({"action": "seek", "position_ms": -5}),
    )
    .await;
    assert_eq!(r.status(), 400);
    assert!(r
        .json::<ApiError>()
        .await
        .unwrap()
        .message
        .contains("position_ms"));

    let r = reqwest::Client::new()
        .post(server.url(&format!("/api/flights/{id}/replay")))
        .json(&serde_json::json!({"action": "play", "speed": 10}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 401);
}

#[tokio::test(flavor = "multi_thread")]
async fn an_uploaded_log_becomes_a_flight_and_needs_the_token() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(dir.path(), &[]);
    let log = std::fs::read(eoss_340()).unwrap();
    let url = server.url("/api/imports?name=EOSS%20340");
    // No kept connections: the server answers the 401 without reading the 1.4 MB body and
    // closes that connection, and a request sent on it meanwhile fails (IncompleteMessage).
    let client = reqwest::Client::builder()
        .pool_max_idle_per_host(0)
        .build()
        .unwrap();
    let r = client.post(&url).body(log.clone()).send().await.unwrap();
    assert_eq!(r.status(), 401);

    let r = client
        .post(&url)
        .bearer_auth(token(&server))
        .body(log)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    let s: ImportSummary = r.json().await.unwrap();
    assert_eq!(
        (s.kind.as_str(), s.records, s.fixes),
        ("nmea", 14_980, 7_490)
    );
    assert_eq!(track(&server, s.flight_id, "tracker").await.len(), 7_490);

    let r = client
        .post(server.url("/api/imports?format=csv"))
        .bearer_auth(token(&server))
        .body("time_utc,time_ms\n")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 400);
    let e: ApiError = r.json().await.unwrap();
    assert!(e.message.contains("line 1"), "{}", e.message);
}

#[tokio::test(flavor = "multi_thread")]
async fn an_export_naming_two_payloads_replays_each_as_its_own_source() {
    let dir = tempfile::tempdir().unwrap();
    let mut flights = Vec::new();
    for call in ["W3EAX-10", "W3EAX-11"] {
        let log = support::shared_data().join(format!("aprs/{call}_raw_NS95.txt"));
        flights.push(
            import(dir.path(), &log, &[]).unwrap()["flight_id"]
                .as_i64()
                .unwrap(),
        );
    }
    let server = Server::start(dir.path(), &[]);
    // Both trackers' CSV exports made one file, rows in time order: a source per link.
    let mut header = String::new();
    let mut rows = Vec::new();
    for (id, call) in flights.iter().zip(["W3EAX-10", "W3EAX-11"]) {
        let (_, _, csv) = download(
            &server,
            &format!("/api/flights/{id}/export.csv?source={call}"),
        )
        .await;
        let mut lines = csv.lines();
        header = lines.next().unwrap().to_string();
        rows.extend(lines.map(str::to_string));
    }
    let time = |row: &String| row.split(',').nth(1).unwrap().parse::<i64>().unwrap();
    rows.sort_by_key(time);
    let both = format!("{header}\n{}\n", rows.join("\n"));
    let r = reqwest::Client::new()
        .post(server.url("/api/imports?name=NS-95%20both"))
        .bearer_auth(token(&server))
        .body(both)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    let s: ImportSummary = r.json().await.unwrap();
    assert_eq!(s.fixes as usize, rows.len());
    let id = s.flight_id;

    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();
    let r = control(
        &server,
        id,
        serde_json::json!({"action": "play", "speed": 100}),
    )
    .await;
    assert_eq!(r.status(), 200, "{:?}", r.text().await);
    // The demo flies its own flight meanwhile.
    let (_, got) = support::live_fixes_until(&mut ws, Some(id), |got| {
        got.values().filter(|f| f.len() >= 3).count() == 2
    })
    .await;
    assert_eq!(
        got.keys().collect::<Vec<_>>(),
        ["W3EAX-10", "W3EAX-11"],
        "each payload replayed as itself"
    );
    // Each replayed as stored: the first fixes of each source, in order.
    for (call, fixes) in &got {
        let stored = track(&server, id, call).await;
        assert_eq!(fixes[..], stored[..fixes.len()], "{call}");
    }
    control(&server, id, serde_json::json!({"action": "stop"})).await;
}
