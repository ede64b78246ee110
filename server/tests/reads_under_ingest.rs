//! Reads never starve ingest (issue 16 item 4): the real server with a real flight imported
//! into its SQLite file (EOSS-340-23, 7,490 fixes) answers 500 concurrent reads of that
//! track with no error while a tracker on a pseudo-terminal delivers a fix every 100 ms, and
//! each of those fixes reaches a console's WebSocket within a bound while the reads go on.

mod support;

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use futures_util::StreamExt;
use homeward_wire::{LiveMessage, Source, Track};
use support::{FakeSerial, Server};

const READERS: usize = 500;
const EPOCH_PERIOD: Duration = Duration::from_millis(100);
/// Longest PTY write -> WebSocket delay allowed for a fix sent during the reads (the
/// fan-out target is 50 ms at p99 on an idle machine; this is a debug build on 2 cores).
const MAX_FIX_DELAY: Duration = Duration::from_millis(1500);
/// All reads answered within this (before the read gate and shared bodies a debug server
/// took a minute, failing the last of them with 500 "pool timed out").
const MAX_READ_TIME: Duration = Duration::from_secs(30);

/// 2024-06-01 00:00:00 UTC, the day of `support::epoch`.
const DAY_MS: i64 = 1_717_200_000_000;

#[tokio::test(flavor = "multi_thread")]
async fn five_hundred_concurrent_track_reads_while_a_tracker_ingests() {
    let dir = tempfile::tempdir().unwrap();
    let summary = support::import(
        dir.path(),
        &support::shared_data().join("flights/EOSS-340-23.nmea"),
        &[],
    )
    .expect("import");
    let imported = summary["flight_id"].as_i64().expect("flight id");
    let fixes = summary["fixes"].as_u64().expect("fix count") as usize;
    assert!(fixes > 7000, "a long real flight: {fixes} fixes");

    let mut tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();

    // The tracker: epoch i at 00:00:i, written every 100 ms; when each was written.
    let sent: Arc<Mutex<Vec<Instant>>> = Arc::default();
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let feeder = {
        let (sent, stop) = (sent.clone(), stop.clone());
        let mut pty = std::fs::File::from(tracker.master_clone());
        std::thread::spawn(move || {
            use std::io::Write;
            let mut i = 0;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                let hhmmss = format!("{:02}{:02}{:02}", i / 3600, i / 60 % 60, i % 60);
                let e = support::epoch(&hhmmss, 39.6 + i as f64 * 1e-4, -104.0, 1600.0);
                sent.lock().unwrap().push(Instant::now());
                pty.write_all(e.as_bytes())
                    .expect("write to the tracker PTY");
                i += 1;
                std::thread::sleep(EPOCH_PERIOD);
            }
        })
    };
    // The console: when each tracker fix arrived (by its epoch index).
    let arrived: Arc<Mutex<Vec<(usize, Instant)>>> = Arc::default();
    let console = {
        let arrived = arrived.clone();
        tokio::spawn(async move {
            while let Ok(Some(Ok(msg))) =
                tokio::time::timeout(Duration::from_secs(10), ws.next()).await
            {
                let Ok(text) = msg.into_text() else { continue };
                if let Ok(LiveMessage::Fix {
                    source: Source::Tracker,
                    fix,
                    ..
                }) = serde_json::from_str(&text)
                {
                    let i = ((fix.time_ms - DAY_MS) / 1000) as usize;
                    arrived.lock().unwrap().push((i, Instant::now()));
                }
            }
        })
    };
    support::wait_for(Duration::from_secs(30), "the first live fix", || async {
        (!arrived.lock().unwrap().is_empty()).then_some(())
    })
    .await;

    let http = reqwest::Client::new();
    let url = server.url(&format!("/api/flights/{imported}/track"));
    let first_during = sent.lock().unwrap().len();
    let start = Instant::now();
    let reads: Vec<_> = (0..READERS)
        .map(|_| {
            let (http, url) = (http.clone(), url.clone());
            tokio::spawn(async move {
                let r = http.get(&url).send().await.map_err(|e| e.to_string())?;
                let status = r.status();
                let body = r.bytes().await.map_err(|e| e.to_string())?;
                if status.is_success() {
                    Ok(body)
                } else {
                    Err(format!("{status}: {}", String::from_utf8_lossy(&body)))
                }
            })
        })
        .collect();
    let mut bodies = Vec::new();
    let mut errors = Vec::new();
    for r in reads {
        match r.await.unwrap() {
            Ok(b) => bodies.push(b),
            Err(e) => errors.push(e),
        }
    }
    let read_time = start.elapsed();
    let last_during = sent.lock().unwrap().len();
    // Let the last fixes sent during the reads arrive, then stop.
    tokio::time::sleep(MAX_FIX_DELAY + Duration::from_millis(200)).await;
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    feeder.join().unwrap();
    drop(server);
    let _ = console.await;

    let failed = errors.len();
    errors.dedup();
    assert!(
        errors.is_empty(),
        "{failed} of {READERS} reads failed: {errors:?}"
    );
    let track: Track = serde_json::from_slice(&bodies[0]).expect("a track");
    assert_eq!(track.flight_id, imported);
    assert_eq!(track.fixes.len(), fixes, "the whole track");
    assert!(
        track.fixes.windows(2).all(|w| w[0].time_ms <= w[1].time_ms),
        "in time order"
    );
    assert!(
        bodies.iter().all(|b| *b == bodies[0]),
        "every read the same track"
    );
    assert!(
        read_time < MAX_READ_TIME,
        "{READERS} reads took {read_time:?}"
    );

    let sent = sent.lock().unwrap().clone();
    let arrived = arrived.lock().unwrap().clone();
    let mut delays = Vec::new();
    for (i, sent_at) in sent.iter().enumerate().take(last_during).skip(first_during) {
        let at = arrived.iter().find(|(j, _)| *j == i).unwrap_or_else(|| {
            panic!("the fix of epoch {i}, sent during the reads, never reached the console")
        });
        delays.push(at.1 - *sent_at);
    }
    delays.sort();
    let max = *delays.last().expect("fixes were sent during the reads");
    eprintln!(
        "{READERS} concurrent reads of {fixes} fixes in {read_time:?}; {} live fixes meanwhile, \
         PTY -> WebSocket median {:?}, max {max:?}",
        delays.len(),
        delays[delays.len() / 2]
    );
    assert!(
        max < MAX_FIX_DELAY,
        "a live fix took {max:?} to reach the console during the reads"
    );
}
