//! Flight hygiene (issue 14 item 9), on a real server process and its SQLite file: a landed
//! demo stops growing, a restart after the landing starts a new flight instead of drawing
//! the next demo into the landed one, and a flapping GPS's messages collapse into a
//! readable log.

mod support;

use std::time::{Duration, Instant};

use homeward_firmware::mavlink::msg::StatusText;
use homeward_firmware::mavlink::{FrameWriter, MAX_FRAME};
use homeward_server::decode::mavlink::REPEAT_WINDOW_MS;
use homeward_server::demo::LANDED_TAIL_S;
use homeward_wire::{Flight, FlightEvent, Track};
use support::{wait_for, FakeSerial, Server};

async fn flight(server: &Server, id: i64) -> Option<Flight> {
    server.get_json(&format!("/api/flights/{id}")).await
}

#[tokio::test(flavor = "multi_thread")]
async fn a_landed_demo_stops_growing_and_a_restart_starts_a_new_flight() {
    let dir = tempfile::tempdir().unwrap();
    // 300× (50× on a one-minute pad): landed within about 20 s.
    let args = ["--demo-speed", "300", "--demo-pad-s", "60"];
    let mut server = Server::start(dir.path(), &args);
    let id = server.wait_for_flight().await;
    let landed = wait_for(Duration::from_secs(120), "the demo's landing", || async {
        flight(&server, id).await?.landing
    })
    .await;
    // It stops: the fix count holds still for 3 s (at 300× a fix a second is 300 a second).
    let start = Instant::now();
    let mut last = (0, Instant::now());
    let still = loop {
        let n = flight(&server, id).await.map_or(0, |f| f.fix_count);
        if n != last.0 {
            last = (n, Instant::now());
        } else if last.1.elapsed() > Duration::from_secs(3) {
            break n;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the landed demo still grows: {n} fixes"
        );
        tokio::time::sleep(Duration::from_millis(250)).await;
    };
    let track: Track = server
        .get_json(&format!("/api/flights/{id}/track?source=tracker"))
        .await
        .unwrap();
    // The tracker's fixes carry the demo's simulated time: pad, flight, the tail on the
    // ground, and no more.
    let span_s = (track.fixes.last().unwrap().time_ms - track.fixes[0].time_ms) as f64 / 1000.0;
    println!(
        "hygiene: landed at {landed:?}; {still} fixes, the tracker's track spans {span_s:.0} s"
    );
    assert!(
        span_s < 60.0 * 3.0 + 2.0 * 3600.0 + LANDED_TAIL_S,
        "{span_s} s"
    );

    // The demo's own GPS never flaps (its vehicle reads every fix the tracker sends).
    let events: Vec<FlightEvent> = server
        .get_json(&format!("/api/flights/{id}/events"))
        .await
        .unwrap();
    let gps: Vec<&str> = events
        .iter()
        .filter(|e| e.message.starts_with("GPS"))
        .map(|e| e.message.as_str())
        .collect();
    assert!(gps.is_empty(), "{gps:?}");

    // A restart minutes later (well inside the 30 min a mid-flight restart resumes in): the
    // new demo is a new flight, the landed one keeps what it had.
    let _ = server.child.kill();
    let _ = server.child.wait();
    let server = Server::start(dir.path(), &args);
    let second = wait_for(
        Duration::from_secs(30),
        "the second demo's flight",
        || async {
            let flights: Vec<Flight> = server.get_json("/api/flights").await?;
            flights
                .iter()
                .find(|f| f.id != id && f.fix_count > 0)
                .map(|f| f.id)
        },
    )
    .await;
    assert!(second > id);
    // The second demo's fixes arrive; the landed flight's count stays where it was.
    wait_for(
        Duration::from_secs(30),
        "fixes in the new flight",
        || async { (flight(&server, second).await?.fix_count > 20).then_some(()) },
    )
    .await;
    let first = flight(&server, id).await.unwrap();
    assert_eq!(first.fix_count, still, "the landed flight did not grow");
}

#[tokio::test(flavor = "multi_thread")]
async fn a_flapping_gps_reads_as_a_few_lines_that_count_every_message() {
    let dir = tempfile::tempdir().unwrap();
    let mut autopilot = FakeSerial::new();
    let server = Server::start(dir.path(), &["--autopilot", &autopilot.path]);
    let mut out = std::fs::File::from(autopilot.master_clone());
    let mut w = FrameWriter::new(1, 1);
    let mut send = |m: &StatusText| {
        use std::io::Write;
        let mut buf = [0u8; MAX_FRAME];
        let n = w.write(m, &mut buf);
        out.write_all(&buf[..n]).unwrap();
        out.flush().unwrap();
    };
    let stale = StatusText::from_parts(4, &[b"GPS STALE: holding safe command"]);
    let ok = StatusText::from_parts(5, &[b"GPS OK"]);
    // 200 flaps in two seconds, then, once the repeat window has closed, one more of each.
    let n = 200;
    for k in 0..n {
        send(if k % 2 == 0 { &stale } else { &ok });
        std::thread::sleep(Duration::from_millis(10));
    }
    tokio::time::sleep(Duration::from_millis(REPEAT_WINDOW_MS as u64 + 500)).await;
    send(&stale);
    send(&ok);
    let id = server.wait_for_flight().await;
    let lines = wait_for(Duration::from_secs(20), "the summaries", || async {
        let events: Vec<FlightEvent> = server
            .get_json(&format!("/api/flights/{id}/events"))
            .await?;
        let lines: Vec<String> = events
            .into_iter()
            .filter(|e| e.kind == "vehicle")
            .map(|e| e.message)
            .collect();
        (lines.iter().filter(|l| l.contains(" more in ")).count() >= 2).then_some(lines)
    })
    .await;
    println!("hygiene: {} messages as {lines:#?}", n + 2);
    assert!(lines.len() <= 6, "{lines:#?}");
    assert_eq!(lines[0], "GPS STALE: holding safe command");
    assert_eq!(lines[1], "GPS OK");
    let more: u32 = lines
        .iter()
        .filter_map(|l| l.split_once(" (")?.1.split(' ').next()?.parse::<u32>().ok())
        .sum();
    // The two first lines, and every repeat counted in a summary (the two last messages
    // open the next window: counted, not yet summarised).
    assert_eq!(more + 2, n as u32, "{lines:#?}");
    // The log ends on the state the vehicle reported last in the flapping.
    assert!(lines.last().unwrap().starts_with("GPS OK ("), "{lines:#?}");
}
