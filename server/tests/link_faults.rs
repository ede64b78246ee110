//! The links under the faults of a real flight: cable pulled and plugged back, line noise,
//! a server killed mid-ingest. Real processes, real pseudo-terminals, real SQLite files.

mod support;

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use futures_util::StreamExt;
use homeward_wire::{Fix, Flight, FlightEvent, LinkHealth, LiveMessage, Track};
use support::{epoch, wait_for, FakeSerial, Server};

async fn get<T: serde::de::DeserializeOwned>(server: &Server, path: &str) -> Option<T> {
    reqwest::get(server.url(path)).await.ok()?.json().await.ok()
}

async fn track(server: &Server, id: i64) -> Vec<Fix> {
    get::<Track>(server, &format!("/api/flights/{id}/track"))
        .await
        .map(|t| t.fixes)
        .unwrap_or_default()
}

fn hhmmss(i: u32) -> String {
    format!("{:02}{:02}{:02}", 10 + i / 3600, (i / 60) % 60, i % 60)
}

#[tokio::test(flavor = "multi_thread")]
async fn unplugging_and_replugging_the_tracker_resumes_the_same_flight_and_records_the_gap() {
    let dir = tempfile::tempdir().unwrap();
    // The server opens a fixed path, as it would /dev/ttyUSB0; each "plug" points it at a new PTY.
    let device = dir.path().join("ttyTRACKER");
    let plug = |serial: &FakeSerial| {
        let _ = std::fs::remove_file(&device);
        std::os::unix::fs::symlink(&serial.path, &device).unwrap();
    };
    let mut first = FakeSerial::new();
    plug(&first);
    let server = Server::start(dir.path(), &["--tracker", device.to_str().unwrap()]);
    for i in 0..3 {
        first.write(epoch(&hhmmss(i), 39.6, -104.0 + 0.001 * f64::from(i), 1600.0).as_bytes());
    }
    let id = wait_for(Duration::from_secs(10), "3 fixes", || async {
        let f: Vec<Flight> = get(&server, "/api/flights").await?;
        let f = f.last()?.clone();
        (f.fix_count == 3).then_some(f.id)
    })
    .await;

    // Unplug: the device disappears.
    drop(first);
    let _ = std::fs::remove_file(&device);
    wait_for(
        Duration::from_secs(10),
        "the link to be seen down",
        || async {
            let links: Vec<LinkHealth> = get(&server, "/api/links").await?;
            links
                .iter()
                .any(|l| l.link == "tracker" && !l.connected)
                .then_some(())
        },
    )
    .await;
    tokio::time::sleep(Duration::from_millis(700)).await;

    // Replug: the same path comes back.
    let mut second = FakeSerial::new();
    plug(&second);
    wait_for(Duration::from_secs(15), "reconnect", || async {
        let links: Vec<LinkHealth> = get(&server, "/api/links").await?;
        links
            .iter()
            .any(|l| l.link == "tracker" && l.connected && l.reconnects >= 1)
            .then_some(())
    })
    .await;
    for i in 3..6 {
        second.write(epoch(&hhmmss(i), 39.6, -104.0 + 0.001 * f64::from(i), 1600.0).as_bytes());
    }
    let fixes = wait_for(
        Duration::from_secs(10),
        "6 fixes in the same flight",
        || async {
            let t = track(&server, id).await;
            (t.len() == 6).then_some(t)
        },
    )
    .await;
    assert!(fixes.windows(2).all(|w| w[0].time_ms < w[1].time_ms));
    let events: Vec<FlightEvent> = get(&server, &format!("/api/flights/{id}/events"))
        .await
        .unwrap();
    let gap = events
        .iter()
        .find(|e| e.kind == "link_gap")
        .expect("the gap is an event");
    assert!(
        gap.message.starts_with("tracker link back after"),
        "{}",
        gap.message
    );
}

#[tokio::test(flavor = "multi_thread")]
async fn a_megabyte_of_noise_on_each_link_is_stored_counted_and_survived() {
    let dir = tempfile::tempdir().unwrap();
    let mut tracker = FakeSerial::new();
    let mut autopilot = FakeSerial::new();
    let server = Server::start(
        dir.path(),
        &["--tracker", &tracker.path, "--autopilot", &autopilot.path],
    );
    // Deterministic noise (xorshift): 1 MiB per link, written in serial-sized pieces.
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut noise = vec![0u8; 1 << 20];
    for b in noise.iter_mut() {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        *b = x as u8;
    }
    let (n1, n2) = (noise.clone(), noise.clone());
    let mut t_writer = std::fs::File::from(tracker_master(&mut tracker));
    let mut a_writer = std::fs::File::from(tracker_master(&mut autopilot));
    let h1 =
        std::thread::spawn(move || n1.chunks(4096).for_each(|c| t_writer.write_all(c).unwrap()));
    let h2 =
        std::thread::spawn(move || n2.chunks(4096).for_each(|c| a_writer.write_all(c).unwrap()));
    h1.join().unwrap();
    h2.join().unwrap();
    // Good data after the noise still decodes.
    tracker.write(b"\r\n");
    tracker.write(epoch("120000", 39.6, -104.0, 1600.0).as_bytes());
    let id = wait_for(
        Duration::from_secs(30),
        "the fix after the noise",
        || async {
            let f: Vec<Flight> = get(&server, "/api/flights").await?;
            let f = f.last()?.clone();
            (f.fix_count >= 1).then_some(f.id)
        },
    )
    .await;
    let db = sqlx::SqlitePool::connect(&format!(
        "sqlite://{}",
        dir.path().join("homeward.sqlite").display()
    ))
    .await
    .unwrap();
    for link in ["tracker", "autopilot"] {
        let bytes: i64 = wait_for(
            Duration::from_secs(30),
            "every noise byte stored",
            || async {
                let n: i64 = sqlx::query_scalar(
                    "SELECT COALESCE(SUM(length(data)), 0) FROM raw_records WHERE link = ?",
                )
                .bind(link)
                .fetch_one(&db)
                .await
                .unwrap();
                (n >= 1 << 20).then_some(n)
            },
        )
        .await;
        assert!(bytes >= 1 << 20, "{link}: {bytes} bytes stored");
    }
    let links: Vec<LinkHealth> = get(&server, "/api/links").await.unwrap();
    let t = links.iter().find(|l| l.link == "tracker").unwrap();
    assert!(t.malformed + t.bad_checksum > 100, "{t:?}");
    assert!(track(&server, id)
        .await
        .iter()
        .any(|f| (f.lat_deg - 39.6).abs() < 1e-6));
}

/// A second handle on the PTY master for bulk writes from another thread.
fn tracker_master(s: &mut FakeSerial) -> std::os::fd::OwnedFd {
    s.master_clone()
}

#[tokio::test(flavor = "multi_thread")]
async fn after_kill_9_mid_ingest_every_fix_the_server_had_acknowledged_is_there_and_the_flight_resumes(
) {
    let dir = tempfile::tempdir().unwrap();
    let tracker = Arc::new(std::sync::Mutex::new(FakeSerial::new()));
    let path = tracker.lock().unwrap().path.clone();
    let mut server = Server::start(dir.path(), &["--tracker", &path]);
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();

    // A writer streams epochs as fast as the link takes them, never blocking, so that it can
    // stop while the server is dead.
    let stop = Arc::new(AtomicBool::new(false));
    let writer = {
        let mut master = std::fs::File::from(tracker.lock().unwrap().master_clone());
        nix::fcntl::fcntl(
            &master,
            nix::fcntl::FcntlArg::F_SETFL(
                nix::fcntl::OFlag::O_NONBLOCK | nix::fcntl::OFlag::O_RDWR,
            ),
        )
        .unwrap();
        let stop = stop.clone();
        std::thread::spawn(move || {
            let mut i = 0;
            while !stop.load(Ordering::Relaxed) && i < 20_000 {
                let line = epoch(&hhmmss(i), 39.6 + 1e-5 * f64::from(i), -104.0, 1600.0);
                let mut rest = line.as_bytes();
                while !rest.is_empty() && !stop.load(Ordering::Relaxed) {
                    match master.write(rest) {
                        Ok(n) => rest = &rest[n..],
                        Err(_) => std::thread::sleep(Duration::from_millis(1)),
                    }
                }
                i += 1;
            }
        })
    };
    // Fixes pushed live were stored first: they are the acknowledged ones.
    let mut acknowledged = Vec::new();
    while acknowledged.len() < 300 {
        let text = ws.next().await.unwrap().unwrap().into_text().unwrap();
        if let LiveMessage::Fix { fix, .. } = serde_json::from_str(&text).unwrap() {
            acknowledged.push(fix);
        }
    }
    server.child.kill().unwrap(); // SIGKILL: no shutdown code runs
    server.child.wait().unwrap();
    stop.store(true, Ordering::Relaxed);
    writer.join().unwrap();

    let server = Server::start(dir.path(), &["--tracker", &path]);
    let flights: Vec<Flight> = get(&server, "/api/flights").await.unwrap();
    assert_eq!(flights.len(), 1);
    let stored = track(&server, flights[0].id).await;
    let missing: Vec<_> = acknowledged
        .iter()
        .filter(|f| !stored.contains(f))
        .collect();
    assert!(
        missing.is_empty(),
        "{} acknowledged fixes lost, e.g. {:?}",
        missing.len(),
        missing.first()
    );

    // New data after the restart continues the same flight.
    // The writer may have stopped mid-sentence: end that line first.
    tracker.lock().unwrap().write(b"\r\n");
    tracker
        .lock()
        .unwrap()
        .write(epoch("235959", 40.0, -104.0, 1700.0).as_bytes());
    wait_for(
        Duration::from_secs(10),
        "the post-restart fix in the same flight",
        || async {
            let f: Vec<Flight> = get(&server, "/api/flights").await?;
            (f.len() == 1
                && track(&server, f[0].id)
                    .await
                    .iter()
                    .any(|x| (x.lat_deg - 40.0).abs() < 1e-9))
            .then_some(())
        },
    )
    .await;
}
