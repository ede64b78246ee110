//! A flight store on a disk that fills up mid-flight (issue 16 item 3): a real server on a
//! real tmpfs, filled to the last byte while the tracker sends. Nothing received is lost:
//! the link says the store refuses writes (on `/api/links` and the live stream), its fixes
//! still reach the consoles, the records wait in the spool (memory, then its side file) and
//! are all stored once there is room again. A store on a read-only file system is refused
//! at start, by name.

mod support;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use futures_util::StreamExt;
use homeward_wire::{Flight, FlightEvent, LinkHealth, LiveMessage, StoreState};
use support::{epoch, wait_for, wait_until, FakeSerial, Server};

/// A tmpfs of `size` mounted on a fresh folder, unmounted on drop; `None` where mounting is
/// not allowed (not root).
struct Tmpfs {
    dir: tempfile::TempDir,
}

impl Tmpfs {
    fn mount(size: &str) -> Option<Tmpfs> {
        let dir = tempfile::tempdir().unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir.path())
            .status()
            .is_ok_and(|s| s.success());
        ok.then_some(Tmpfs { dir })
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn remount_read_only(&self) {
        let status = Command::new("mount")
            .args(["-o", "remount,ro"])
            .arg(self.path())
            .status()
            .unwrap();
        assert!(status.success(), "remount read-only");
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

/// Writes a file until the file system has no byte left.
fn fill(path: &Path) -> u64 {
    let mut f = std::fs::File::create(path).unwrap();
    let chunk = vec![0xa5u8; 64 * 1024];
    let mut written = 0u64;
    loop {
        match f.write(&chunk) {
            Ok(0) => break,
            Ok(n) => written += n as u64,
            Err(e) => {
                assert_eq!(e.raw_os_error(), Some(nix::libc::ENOSPC), "{e}");
                break;
            }
        }
    }
    // The last partial block, byte by byte.
    while f.write(&[0]).is_ok_and(|n| n == 1) {
        written += 1;
    }
    written
}

fn hhmmss(i: u32) -> String {
    format!("{:02}{:02}{:02}", 10 + i / 3600, (i / 60) % 60, i % 60)
}

async fn tracker_health(server: &Server) -> Option<LinkHealth> {
    let links: Vec<LinkHealth> = server.get_json("/api/links").await?;
    links.into_iter().find(|l| l.link == "tracker")
}

async fn fix_count(server: &Server) -> Option<u64> {
    let flights: Vec<Flight> = server.get_json("/api/flights").await?;
    flights.first().map(|f| f.fix_count as u64)
}

#[tokio::test(flavor = "multi_thread")]
async fn a_disk_that_fills_up_mid_flight_loses_no_record_and_says_so_until_it_has_room() {
    let Some(disk) = Tmpfs::mount("48m") else {
        eprintln!("SKIPPED: mounting a tmpfs needs root; this test fills a real file system");
        return;
    };
    let data: PathBuf = disk.path().join("data");
    let mut tracker = FakeSerial::new();
    let server = Server::start(&data, &["--tracker", &tracker.path]);
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();
    let live: Arc<Mutex<Vec<LiveMessage>>> = Arc::default();
    let sink = live.clone();
    tokio::spawn(async move {
        while let Some(Ok(msg)) = ws.next().await {
            if let Ok(text) = msg.into_text() {
                if let Ok(m) = serde_json::from_str(&text) {
                    sink.lock().unwrap().push(m);
                }
            }
        }
    });

    let send = |tracker: &mut FakeSerial, range: std::ops::Range<u32>| {
        for i in range {
            let lon = -104.0 + 1e-5 * f64::from(i);
            tracker.write(epoch(&hhmmss(i), 39.6, lon, 1600.0 + f64::from(i)).as_bytes());
        }
    };
    const BEFORE: u32 = 20;
    send(&mut tracker, 0..BEFORE);
    wait_for(
        Duration::from_secs(20),
        "the first fixes stored",
        || async { (fix_count(&server).await? == u64::from(BEFORE)).then_some(()) },
    )
    .await;

    // The disk fills up (another program's file), then the flight goes on.
    let filler = disk.path().join("filler");
    let filled = fill(&filler);
    assert!(filled > 0);
    // Enough epochs to overflow the spool's memory into its side file.
    const DURING: u32 = 3000;
    let during = BEFORE..BEFORE + DURING;
    send(&mut tracker, during.clone());
    let full = wait_until(
        Duration::from_secs(60),
        "the tracker to report its records spooled, some in the side file",
        || tracker_health(&server),
        |h| {
            h.as_ref().is_some_and(|h| {
                h.store == StoreState::Spooling
                    && h.spool_file_bytes > 0
                    && h.records >= 2 * u64::from(BEFORE + DURING)
            })
        },
    )
    .await
    .unwrap();
    assert!(full.spooled_records > 0, "{full:?}");
    assert_eq!(full.dropped_records, 0, "{full:?}");
    assert!(full.store_error.is_some(), "{full:?}");
    assert_eq!(
        fix_count(&server).await,
        Some(u64::from(BEFORE)),
        "the store really was full"
    );
    {
        let live = live.lock().unwrap();
        assert!(
            live.iter().any(|m| matches!(m, LiveMessage::Link { health }
                if health.link == "tracker" && health.store == StoreState::Spooling)),
            "the live stream says the store refuses writes"
        );
        let last_alt = 1600.0 + f64::from(during.end - 1);
        assert!(
            live.iter().any(|m| matches!(m, LiveMessage::Fix { fix, .. }
                if (fix.alt_m.unwrap_or(0.0) - last_alt).abs() < 0.01)),
            "the last fix sent while the disk was full reached the consoles"
        );
    }

    // Room again: every record goes in, the link says so, the outage is a flight event.
    std::fs::remove_file(&filler).unwrap();
    let total = u64::from(BEFORE + DURING);
    wait_until(
        Duration::from_secs(120),
        "every fix stored once the disk has room",
        || fix_count(&server),
        |n| *n == Some(total),
    )
    .await;
    let h = wait_until(
        Duration::from_secs(20),
        "the store state back to ok",
        || tracker_health(&server),
        |h| h.as_ref().is_some_and(|h| h.store == StoreState::Ok),
    )
    .await
    .unwrap();
    assert_eq!(h.spooled_records, 0, "{h:?}");
    assert_eq!(h.dropped_records, 0, "{h:?}");
    let flights: Vec<Flight> = server.get_json("/api/flights").await.unwrap();
    let events: Vec<FlightEvent> = server
        .get_json(&format!("/api/flights/{}/events", flights[0].id))
        .await
        .unwrap();
    assert!(
        events.iter().any(|e| e.kind == "store_recovered"),
        "{events:?}"
    );
    drop(server);

    // The same store on a file system that cannot be written: refused at start, by name.
    disk.remount_read_only();
    let out = Command::new(env!("CARGO_BIN_EXE_homeward"))
        .args(["--bind", "127.0.0.1:0", "--data-dir"])
        .arg(&data)
        .args(["--tracker", &tracker.path])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "a read-only store is refused");
    assert!(
        stderr.contains("flight store") && stderr.contains(&*data.to_string_lossy()),
        "the message names the store: {stderr}"
    );
}
