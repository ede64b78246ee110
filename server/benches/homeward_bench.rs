//! `cargo bench -p homeward-server --bench homeward_bench`: the ground station's two speed
//! targets, printed as figures (median of several trials).
//!
//! 1. NMEA sentences persisted per second through the real ingest path (tracker codec →
//!    `Store::ingest`, one transaction per read, as the link runner does → live publish), at
//!    several sentences per read. Target ≥ 20,000/s.
//!    And the same end to end: sentences written as fast as a pseudo-terminal takes them into
//!    the real `homeward` process, counted in its SQLite file.
//! 2. Live fan-out: the real `homeward` process reading a pseudo-terminal tracker, 100
//!    WebSocket consoles on loopback; latency from writing an epoch into the PTY to each
//!    console receiving its fix (so it includes decode and the SQLite commit). Target p99 ≤ 50 ms.
//!
//! 3. Reads under live ingest (issue 16 item 4): the real `homeward` process with a real
//!    flight imported (EOSS-340-23, ~7,500 fixes), 500 concurrent track reads in waves
//!    while the tracker PTY delivers an epoch every 50 ms to one console; errors counted
//!    (target 0), read latency and the fix delay PTY write -> console during the reads
//!    (p50, p99). Twice: all reading the same track (many consoles opening one flight:
//!    reads share a body) and each its own time window (nothing shared: the cost of a read).
//!
//! Bounded loops on loopback only; it stops by itself in a few minutes. Name `ingest`,
//! `fanout` or `reads` after `--` to run one part only.

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use futures_util::StreamExt;
use homeward_server::decode::codec::link::TRACKER as LINK;
use homeward_server::decode::nmea::{with_checksum, NmeaCodec};
use homeward_server::decode::Codec;
use homeward_server::links::runner::publish;
use homeward_server::live::Hub;
use homeward_server::store::{NewFlight, Store};
use homeward_wire::LiveMessage;

const TRIALS: usize = 5;
const INGEST_EPOCHS: usize = 10_000;
const CONSOLES: usize = 100;
const FANOUT_EPOCHS: usize = 200;
const FANOUT_PERIOD: Duration = Duration::from_millis(20);

/// GGA + RMC of epoch `i` (one second apart from 2024-06-01 00:00:00), drifting east.
fn epoch(i: usize) -> String {
    let (h, m, s) = (i / 3600 % 24, i / 60 % 60, i % 60);
    let lon_min = 2.0 + (i % 5000) as f64 * 1e-3;
    with_checksum(&format!(
        "$GPGGA,{h:02}{m:02}{s:02},3936.4723,N,104{lon_min:06.3},W,1,12,1.0,{:.1},M,0.0,M,,",
        1600.0 + (i % 30000) as f64
    )) + &with_checksum(&format!(
        "$GPRMC,{h:02}{m:02}{s:02},A,3936.4723,N,104{lon_min:06.3},W,10.0,90.0,010624,,,A"
    ))
}

/// The median; NaN of nothing.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// Sentences per second for one trial, `per_read` sentences arriving per device read.
async fn ingest_trial(per_read: usize) -> f64 {
    let dir = tempfile::tempdir().expect("temp dir");
    let store = Store::open(dir.path()).await.expect("store");
    let flight = store
        .create_flight(
            &NewFlight {
                name: "bench".into(),
                launch_lat_deg: None,
                launch_lon_deg: None,
            },
            0,
        )
        .await
        .expect("flight");
    let hub = Hub::new();
    let _console = hub.subscribe();
    let log: Vec<u8> = (0..INGEST_EPOCHS)
        .flat_map(|i| epoch(i).into_bytes())
        .collect();
    // Cut at line ends so that each read holds `per_read` whole sentences.
    let lines: Vec<&[u8]> = log.split_inclusive(|&b| b == b'\n').collect();
    let mut codec = NmeaCodec::new();
    let start = Instant::now();
    for (n, chunk) in lines.chunks(per_read).enumerate() {
        let mut batch = Vec::new();
        for line in chunk {
            codec.feed(line, n as i64, &mut batch);
        }
        let stored = store.ingest(flight, LINK, batch).await.expect("ingest");
        publish(&hub, flight, stored);
    }
    let rate = lines.len() as f64 / start.elapsed().as_secs_f64();
    let stored = store.raw_count(flight, LINK).await.expect("count");
    assert_eq!(stored as usize, lines.len(), "every sentence stored");
    rate
}

struct Server {
    child: std::process::Child,
    base: String,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn start_server(data_dir: &std::path::Path, tracker: &str) -> Server {
    let mut child = Command::new(env!("CARGO_BIN_EXE_homeward"))
        .args(["--bind", "127.0.0.1:0", "--tracker", tracker, "--data-dir"])
        .arg(data_dir)
        .env("RUST_LOG", "error")
        .stdout(Stdio::piped())
        .spawn()
        .expect("start homeward");
    let mut lines = BufReader::new(child.stdout.take().expect("stdout")).lines();
    let base = loop {
        let line = lines.next().expect("homeward exited").expect("stdout");
        if let Some(url) = line.strip_prefix("homeward: console at ") {
            break url.trim_end_matches('/').replacen("http://", "ws://", 1);
        }
    };
    std::thread::spawn(move || for _ in lines {});
    Server { child, base }
}

/// Sentences per second from a PTY written flat out to rows in the server's SQLite file.
async fn pty_ingest_trial() -> f64 {
    let dir = tempfile::tempdir().expect("temp dir");
    let pty = homeward_server::demo::open_pty().expect("pty");
    let mut writer = std::fs::File::from(pty.master.try_clone().expect("dup"));
    let _server = start_server(dir.path(), &format!("{}:9600", pty.slave_path.display()));
    let log: Vec<u8> = (0..INGEST_EPOCHS)
        .flat_map(|i| epoch(i).into_bytes())
        .collect();
    let total = log.iter().filter(|&&b| b == b'\n').count() as i64;
    let start = Instant::now();
    let feeder = std::thread::spawn(move || writer.write_all(&log).expect("write pty"));
    let store = Store::open(dir.path()).await.expect("store");
    let deadline = start + Duration::from_secs(60);
    loop {
        // The server's first flight is the one the link started.
        if store.raw_count(1, LINK).await.unwrap_or(0) >= total {
            break;
        }
        if Instant::now() > deadline {
            println!("ingest (pty): not all {total} sentences stored within 60 s");
            break;
        }
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let rate = total as f64 / start.elapsed().as_secs_f64();
    feeder.join().expect("feeder");
    rate
}

/// Per-fix latencies (ms) seen by every console in one trial.
async fn fanout_trial() -> Vec<f64> {
    let dir = tempfile::tempdir().expect("temp dir");
    let pty = homeward_server::demo::open_pty().expect("pty");
    let mut writer = std::fs::File::from(pty.master.try_clone().expect("dup"));
    let server = start_server(dir.path(), &format!("{}:9600", pty.slave_path.display()));
    let mut consoles = Vec::new();
    for _ in 0..CONSOLES {
        let (ws, _) = tokio_tungstenite::connect_async(format!("{}/api/live", server.base))
            .await
            .expect("websocket");
        consoles.push(ws);
    }
    // Written-at instants by epoch, filled as the epochs go out.
    let sent: Arc<std::sync::Mutex<Vec<Option<Instant>>>> =
        Arc::new(std::sync::Mutex::new(vec![None; FANOUT_EPOCHS]));
    let first_ms = 1_717_200_000_000_i64; // 2024-06-01 00:00:00 UTC
    let mut readers = Vec::new();
    for mut ws in consoles {
        let sent = sent.clone();
        readers.push(tokio::spawn(async move {
            let mut latencies = Vec::with_capacity(FANOUT_EPOCHS);
            while latencies.len() < FANOUT_EPOCHS {
                let Ok(Some(Ok(msg))) =
                    tokio::time::timeout(Duration::from_secs(5), ws.next()).await
                else {
                    break;
                };
                let now = Instant::now();
                let Ok(text) = msg.into_text() else { continue };
                if let Ok(LiveMessage::Fix { fix, .. }) = serde_json::from_str(&text) {
                    let i = ((fix.time_ms - first_ms) / 1000) as usize;
                    if let Some(Some(t)) = sent.lock().ok().and_then(|s| s.get(i).copied()) {
                        latencies.push((now - t).as_secs_f64() * 1000.0);
                    }
                }
            }
            latencies
        }));
    }
    let mut next = tokio::time::interval(FANOUT_PERIOD);
    for i in 0..FANOUT_EPOCHS {
        next.tick().await;
        // The epoch is complete (and its fix emitted) once its RMC arrives.
        let bytes = epoch(i);
        if let Ok(mut s) = sent.lock() {
            s[i] = Some(Instant::now());
        }
        writer.write_all(bytes.as_bytes()).expect("write pty");
    }
    let mut all = Vec::new();
    for r in readers {
        all.extend(r.await.expect("console task"));
    }
    drop(server);
    all
}

fn main() {
    let runtime = tokio::runtime::Runtime::new().expect("runtime");
    let parts: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let run = |part: &str| parts.is_empty() || parts.iter().any(|p| p == part);
    println!("homeward-bench: medians of {TRIALS} trials");
    if run("ingest") {
        ingest(&runtime);
    }
    if run("fanout") {
        fanout(&runtime);
    }
    if run("reads") {
        reads(&runtime);
    }
}

fn ingest(runtime: &tokio::runtime::Runtime) {
    for per_read in [1, 16, 230] {
        let rates: Vec<f64> = (0..TRIALS)
            .map(|_| runtime.block_on(ingest_trial(per_read)))
            .collect();
        println!(
            "ingest: {:>8.0} NMEA sentences/s persisted, {per_read:>3} sentences per read (target >= 20000)",
            median(rates)
        );
    }
    let rates: Vec<f64> = (0..TRIALS)
        .map(|_| runtime.block_on(pty_ingest_trial()))
        .collect();
    println!(
        "ingest: {:>8.0} NMEA sentences/s persisted end to end, PTY -> homeward -> SQLite (target >= 20000)",
        median(rates)
    );
}

fn fanout(runtime: &tokio::runtime::Runtime) {
    let (mut p50s, mut p99s, mut maxes, mut counts) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for _ in 0..TRIALS {
        let mut lat = runtime.block_on(fanout_trial());
        lat.sort_by(f64::total_cmp);
        if lat.is_empty() {
            println!("fan-out: no fixes arrived");
            continue;
        }
        counts.push(lat.len() as f64);
        p50s.push(percentile(&lat, 0.50));
        p99s.push(percentile(&lat, 0.99));
        maxes.push(*lat.last().unwrap_or(&0.0));
    }
    if !p50s.is_empty() {
        println!(
            "fan-out: {CONSOLES} consoles, {FANOUT_EPOCHS} fixes at {} Hz, {:.0} of {} deliveries: \
             PTY write -> console p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms (target p99 <= 50)",
            1000 / FANOUT_PERIOD.as_millis(),
            median(counts),
            CONSOLES * FANOUT_EPOCHS,
            median(p50s),
            median(p99s.clone()),
            median(maxes)
        );
        let each: Vec<String> = p99s.iter().map(|p| format!("{p:.1}")).collect();
        println!("fan-out: p99 of each trial, ms: {}", each.join(", "));
    }
}

const READERS: usize = 500;
const READ_WAVES: usize = 4;
const READS_EPOCH_PERIOD: Duration = Duration::from_millis(50);

/// What one trial of reads under ingest saw.
struct ReadsTrial {
    done: usize,
    failed: usize,
    read_s: f64,
    /// Each successful read, request sent -> whole body in, ms.
    latencies_ms: Vec<f64>,
    /// Live fix delays while reading, ms.
    delays_ms: Vec<f64>,
}

/// One trial of reads under ingest. `distinct`: each reader of a wave asks its own time
/// window (all of the track still), so no two reads can share a body.
async fn reads_trial(distinct: bool) -> ReadsTrial {
    let dir = tempfile::tempdir().expect("temp dir");
    let shared = std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data")
        });
    let imported = Command::new(env!("CARGO_BIN_EXE_homeward"))
        .arg("import")
        .arg(shared.join("flights/EOSS-340-23.nmea"))
        .arg("--data-dir")
        .arg(dir.path())
        .output()
        .expect("run homeward import");
    assert!(
        imported.status.success(),
        "import: {}",
        String::from_utf8_lossy(&imported.stderr)
    );
    let pty = homeward_server::demo::open_pty().expect("pty");
    let mut writer = std::fs::File::from(pty.master.try_clone().expect("dup"));
    let server = start_server(dir.path(), &format!("{}:9600", pty.slave_path.display()));
    let http_base = server.base.replacen("ws://", "http://", 1);
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("{}/api/live", server.base))
        .await
        .expect("websocket");
    let sent: Arc<std::sync::Mutex<Vec<Instant>>> = Arc::default();
    let first_ms = 1_717_200_000_000_i64; // 2024-06-01 00:00:00 UTC
    let delays: Arc<std::sync::Mutex<Vec<f64>>> = Arc::default();
    let reading = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let console = {
        let (sent, delays, reading) = (sent.clone(), delays.clone(), reading.clone());
        tokio::spawn(async move {
            while let Ok(Some(Ok(msg))) =
                tokio::time::timeout(Duration::from_secs(5), ws.next()).await
            {
                let now = Instant::now();
                let Ok(text) = msg.into_text() else { continue };
                if let Ok(LiveMessage::Fix { fix, .. }) = serde_json::from_str(&text) {
                    let i = ((fix.time_ms - first_ms) / 1000) as usize;
                    let t = sent.lock().ok().and_then(|s| s.get(i).copied());
                    if let (Some(t), true) = (t, reading.load(std::sync::atomic::Ordering::Relaxed))
                    {
                        delays
                            .lock()
                            .expect("delays")
                            .push((now - t).as_secs_f64() * 1000.0);
                    }
                }
            }
        })
    };
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let feeder = {
        let (sent, stop) = (sent.clone(), stop.clone());
        tokio::spawn(async move {
            let mut next = tokio::time::interval(READS_EPOCH_PERIOD);
            let mut i = 0;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                next.tick().await;
                sent.lock().expect("sent").push(Instant::now());
                writer.write_all(epoch(i).as_bytes()).expect("write pty");
                i += 1;
            }
        })
    };
    // Let the link start its flight, then read the imported one (flight 1) all at once.
    tokio::time::sleep(Duration::from_secs(1)).await;
    let http = reqwest::Client::builder()
        .pool_max_idle_per_host(READERS)
        .build()
        .expect("http client");
    let url = format!("{http_base}/api/flights/1/track");
    reading.store(true, std::sync::atomic::Ordering::Relaxed);
    let start = Instant::now();
    let (mut done, mut failed, mut latencies_ms) = (0, 0, Vec::new());
    for _ in 0..READ_WAVES {
        let wave: Vec<_> = (0..READERS)
            .map(|i| {
                let http = http.clone();
                let url = if distinct {
                    format!("{url}?from_ms={i}")
                } else {
                    url.clone()
                };
                tokio::spawn(async move {
                    let sent = Instant::now();
                    match http.get(&url).send().await {
                        Ok(r) if r.status().is_success() => r
                            .bytes()
                            .await
                            .ok()
                            .map(|_| sent.elapsed().as_secs_f64() * 1000.0),
                        _ => None,
                    }
                })
            })
            .collect();
        for r in wave {
            done += 1;
            match r.await.ok().flatten() {
                Some(ms) => latencies_ms.push(ms),
                None => failed += 1,
            }
        }
    }
    let read_s = start.elapsed().as_secs_f64();
    reading.store(false, std::sync::atomic::Ordering::Relaxed);
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let _ = feeder.await;
    drop(server);
    let _ = console.await;
    let delays_ms = std::mem::take(&mut *delays.lock().expect("delays"));
    ReadsTrial {
        done,
        failed,
        read_s,
        latencies_ms,
        delays_ms,
    }
}

fn reads(runtime: &tokio::runtime::Runtime) {
    for distinct in [false, true] {
        reads_of(runtime, distinct);
    }
}

fn reads_of(runtime: &tokio::runtime::Runtime, distinct: bool) {
    let what = if distinct {
        "reads (each its own window)"
    } else {
        "reads (the same track)"
    };
    let (mut rates, mut p50s, mut p99s, mut maxes) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut read_p50s, mut read_p99s) = (Vec::new(), Vec::new());
    let (mut total, mut errors, mut fixes) = (0, 0, 0);
    for _ in 0..TRIALS {
        let mut t = runtime.block_on(reads_trial(distinct));
        t.latencies_ms.sort_by(f64::total_cmp);
        t.delays_ms.sort_by(f64::total_cmp);
        let (done, failed, read_s, lat) = (t.done, t.failed, t.read_s, &t.delays_ms);
        if !t.latencies_ms.is_empty() {
            read_p50s.push(percentile(&t.latencies_ms, 0.50));
            read_p99s.push(percentile(&t.latencies_ms, 0.99));
        }
        if !lat.is_empty() {
            println!(
                "{what}: trial: {done} reads, {failed} errors, {read_s:.1} s, read p50 {:.0} ms p99 {:.0} ms; \
                 {} live fixes, p50 {:.1} ms, p99 {:.1} ms",
                read_p50s.last().unwrap_or(&f64::NAN),
                read_p99s.last().unwrap_or(&f64::NAN),
                lat.len(),
                percentile(lat, 0.50),
                percentile(lat, 0.99)
            );
        }
        total += done;
        errors += failed;
        rates.push(done as f64 / read_s);
        if lat.is_empty() {
            println!("{what}: no live fix arrived while reading");
            continue;
        }
        fixes += lat.len();
        p50s.push(percentile(lat, 0.50));
        p99s.push(percentile(lat, 0.99));
        maxes.push(*lat.last().unwrap_or(&0.0));
    }
    println!(
        "{what}: {total} track reads ({READ_WAVES} waves of {READERS} concurrent, ~7,500 fixes each), \
         {errors} errors (target 0), {:.0} reads/s, read latency p50 {:.0} ms, p99 {:.0} ms",
        median(rates),
        median(read_p50s),
        median(read_p99s)
    );
    if !p50s.is_empty() {
        println!(
            "{what}: live fixes during the reads ({fixes} in all, one every {} ms): PTY write -> console \
             p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
            READS_EPOCH_PERIOD.as_millis(),
            median(p50s),
            median(p99s),
            median(maxes)
        );
    }
}
