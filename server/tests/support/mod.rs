//! Shared test support: the real `homeward` binary on a free port with its own data
//! folder, pseudo-terminals standing in for serial cables, and polling helpers.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub mod browser;
pub mod vehicle;

use homeward_server::demo::{open_pty, Pty};

pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The MAVLink signing key of the test servers and the vehicles they talk to (set into the
/// vehicle "at the bench": its EEPROM image, or `VirtualVehicle::with_key`).
pub const SIGNING_KEY: [u8; 32] = *b"homeward test signing key 32 B!!";

/// An EEPROM image of a fresh vehicle with `SIGNING_KEY` set, for the harness's --eeprom-in.
pub fn keyed_eeprom_image(path: &Path) {
    let mut e = homeward_firmware::storage::RamEeprom::default();
    homeward_firmware::storage::save_signing_key(&mut e, &SIGNING_KEY);
    std::fs::write(path, e.0).expect("write EEPROM image");
}

/// The shared real data (`../shared/data`, or `$HOMEWARD_SHARED_DATA`).
pub fn shared_data() -> PathBuf {
    std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join("../shared/data"))
}

/// The first `n` position packets of a NS-95 tracker's aprs.fi export (`W3EAX-10`,
/// `W3EAX-11`), as TNC2 lines without the arrival time.
pub fn ns95_packets(call: &str, n: usize) -> Vec<String> {
    std::fs::read_to_string(shared_data().join(format!("aprs/{call}_raw_NS95.txt")))
        .unwrap()
        .lines()
        .filter(|l| l.contains(":/"))
        .take(n)
        .map(|l| l.split_once(": ").unwrap().1.to_string())
        .collect()
}

pub type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// Live fixes by source, of `flight` (of any flight when `None`), collected from the live
/// WebSocket until `done` accepts them (each wait for a message at most 20 s); with the
/// flight of the last one.
pub async fn live_fixes_until(
    ws: &mut Ws,
    flight: Option<i64>,
    done: impl Fn(&BTreeMap<String, Vec<homeward_wire::Fix>>) -> bool,
) -> (i64, BTreeMap<String, Vec<homeward_wire::Fix>>) {
    use futures_util::StreamExt;
    let mut got: BTreeMap<String, Vec<homeward_wire::Fix>> = BTreeMap::new();
    let mut last_flight = 0;
    while !done(&got) {
        let msg = tokio::time::timeout(Duration::from_secs(20), ws.next())
            .await
            .unwrap_or_else(|_| panic!("live fixes in time; got {got:?}"));
        let text = msg.unwrap().unwrap().into_text().unwrap();
        if let Ok(homeward_wire::LiveMessage::Fix {
            flight_id,
            source,
            fix,
        }) = serde_json::from_str(&text)
        {
            if flight.is_none_or(|f| f == flight_id) {
                last_flight = flight_id;
                got.entry(source.to_string()).or_default().push(fix);
            }
        }
    }
    (last_flight, got)
}

/// Runs `homeward import FILE --data-dir DIR --json EXTRA...`: the summary, or stderr.
pub fn import(data_dir: &Path, file: &Path, extra: &[&str]) -> Result<serde_json::Value, String> {
    let out = Command::new(env!("CARGO_BIN_EXE_homeward"))
        .arg("import")
        .arg(file)
        .arg("--data-dir")
        .arg(data_dir)
        .arg("--json")
        .args(extra)
        .output()
        .expect("run homeward import");
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    Ok(serde_json::from_slice(&out.stdout).expect("JSON summary on stdout"))
}

/// A running `homeward` server process; killed on drop.
pub struct Server {
    pub child: Child,
    pub base: String,
    pub data_dir: PathBuf,
}

impl Server {
    /// Starts `homeward --bind 127.0.0.1:0 --data-dir DIR EXTRA...` and waits for it to listen.
    /// A data folder without a signing key gets `SIGNING_KEY`.
    pub fn start(data_dir: &Path, extra: &[&str]) -> Server {
        let key = data_dir.join(homeward_server::signing::KEY_FILE);
        if !key.exists() {
            std::fs::create_dir_all(data_dir).expect("data dir");
            homeward_server::signing::write_private(
                &key,
                &homeward_server::signing::hex(&SIGNING_KEY),
            )
            .expect("write the signing key");
        }
        let mut child = Command::new(env!("CARGO_BIN_EXE_homeward"))
            .args(["--bind", "127.0.0.1:0", "--data-dir"])
            .arg(data_dir)
            .arg("--static-dir")
            .arg(repo_root().join("static"))
            .args(extra)
            .env("RUST_LOG", "warn")
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("cannot start the homeward binary");
        let base = console_url(&mut child);
        Server {
            child,
            base,
            data_dir: data_dir.to_path_buf(),
        }
    }

    /// The id of the server's first flight, once a link has created it.
    pub async fn wait_for_flight(&self) -> i64 {
        wait_for(Duration::from_secs(30), "a flight", || async {
            let flights: Vec<homeward_wire::Flight> = self.get_json("/api/flights").await?;
            flights.first().map(|f| f.id)
        })
        .await
    }

    /// `GET path` decoded as JSON; `None` on any failure (for polling).
    pub async fn get_json<T: serde::de::DeserializeOwned>(&self, path: &str) -> Option<T> {
        reqwest::get(self.url(path)).await.ok()?.json().await.ok()
    }

    /// Starts the server on a tracker PTY with the GFS sample as its forecast.
    pub fn start_with_florida_forecast(data_dir: &Path) -> (Server, FakeSerial) {
        let tracker = FakeSerial::new();
        let gfs = florida_gfs();
        let server = Server::start(
            data_dir,
            &["--tracker", &tracker.path, "--wind", &gfs.to_string_lossy()],
        );
        (server, tracker)
    }

    /// Starts the server on a tracker PTY and a vehicle on the autopilot link that loses
    /// nothing.
    pub fn start_with_vehicle(data_dir: &Path) -> (Server, FakeSerial, vehicle::LossyVehicle) {
        let tracker = FakeSerial::new();
        let vehicle = vehicle::LossyVehicle::start(0.0, 3);
        let server = Server::start(
            data_dir,
            &["--tracker", &tracker.path, "--autopilot", &vehicle.path],
        );
        (server, tracker, vehicle)
    }

    /// Starts the server on a TNC2 tracker PTY hearing APRS `callsigns` (the first the
    /// configured primary).
    pub fn start_on_tnc(data_dir: &Path, callsigns: &[&str]) -> (Server, FakeSerial) {
        let tnc = FakeSerial::new();
        let mut args = vec!["--tracker".to_string(), format!("tnc2:{}", tnc.path)];
        for c in callsigns {
            args.extend(["--callsign".to_string(), c.to_string()]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        (Server::start(data_dir, &args), tnc)
    }

    /// The access token the server created in its data folder.
    pub fn token(&self) -> String {
        std::fs::read_to_string(self.data_dir.join("token"))
            .expect("token file")
            .trim()
            .to_string()
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{}", self.base, path)
    }

    pub fn ws_url(&self, path: &str) -> String {
        format!("{}{}", self.base.replacen("http://", "ws://", 1), path)
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Waits for a `homeward` child (stdout piped) to say where it serves, and returns that base
/// URL; its stdout is drained from then on so it never blocks on a full pipe.
pub fn console_url(child: &mut Child) -> String {
    let stdout = child.stdout.take().expect("piped stdout");
    let mut lines = BufReader::new(stdout).lines();
    let base = loop {
        let line = lines
            .next()
            .expect("homeward exited before listening")
            .expect("readable stdout");
        if let Some(url) = line.strip_prefix("homeward: console at ") {
            break url.trim_end_matches('/').to_string();
        }
    };
    std::thread::spawn(move || for _ in lines {});
    base
}

/// A pseudo-terminal standing in for the tracker's serial cable: the server opens
/// `path`, the test writes NMEA into the other end.
pub struct FakeSerial {
    pty: Option<Pty>,
    writer: std::fs::File,
    pub path: String,
}

impl FakeSerial {
    pub fn new() -> FakeSerial {
        let pty = open_pty().expect("openpty");
        let writer = std::fs::File::from(pty.master.try_clone().expect("dup master"));
        let path = pty.slave_path.to_string_lossy().into_owned();
        FakeSerial {
            pty: Some(pty),
            writer,
            path,
        }
    }

    /// Another handle on the master end, for a writer on another thread.
    pub fn master_clone(&mut self) -> std::os::fd::OwnedFd {
        self.writer.try_clone().expect("dup master").into()
    }

    pub fn write(&mut self, bytes: &[u8]) {
        self.writer.write_all(bytes).expect("write to pty");
        self.writer.flush().expect("flush pty");
    }
}

impl Default for FakeSerial {
    fn default() -> Self {
        Self::new()
    }
}

/// The fixes of one source of a flight, from the server's API.
pub async fn track(server: &Server, id: i64, source: &str) -> Vec<homeward_wire::Fix> {
    reqwest::get(server.url(&format!("/api/flights/{id}/track?source={source}")))
        .await
        .unwrap()
        .json::<homeward_wire::Track>()
        .await
        .unwrap()
        .fixes
}

/// Polls `check` every 50 ms until it returns `Some`, or panics with `what` after `timeout`.
pub async fn wait_for<T, F, Fut>(timeout: Duration, what: &str, mut check: F) -> T
where
    F: FnMut() -> Fut,
    Fut: std::future::Future<Output = Option<T>>,
{
    let start = Instant::now();
    loop {
        if let Some(v) = check().await {
            return v;
        }
        assert!(
            start.elapsed() < timeout,
            "timed out after {timeout:?} waiting for {what}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Polls `read` every 50 ms until `done` accepts what it read, which is returned; after
/// `timeout` panics with `what` and the last reading, so a failure shows where it stopped.
pub async fn wait_until<T, F, Fut>(
    timeout: Duration,
    what: &str,
    mut read: F,
    done: impl Fn(&T) -> bool,
) -> T
where
    T: std::fmt::Debug,
    F: FnMut() -> Fut,
    Fut: std::future::Future<Output = T>,
{
    let start = Instant::now();
    loop {
        let v = read().await;
        if done(&v) {
            return v;
        }
        assert!(
            start.elapsed() < timeout,
            "timed out after {timeout:?} waiting for {what}; last seen: {v:?}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Writes the tracker's fixes `from..to` of a flight that climbs at 5 m/s for 180 s from
/// (39.6, -104.0, 1600 m) and then comes down at 5 m/s, drifting east at 10 m/s; one a
/// second from 10:00:00 UTC.
pub fn write_up_and_down(tracker: &mut FakeSerial, from: u32, to: u32) {
    for i in from..to {
        let lon = -104.0 + f64::from(i) * 10.0 / (111_320.0 * 39.6f64.to_radians().cos());
        let climbed = f64::from(i.min(179) + 1) * 5.0;
        let alt = 1600.0 + climbed - f64::from(i.saturating_sub(179)) * 5.0;
        let t = format!("10{:02}{:02}", i / 60, i % 60);
        tracker.write(epoch(&t, 39.6, lon, alt).as_bytes());
    }
}

/// Uploads to flight `id` a mission whose target is 60 km west of the launch, into the
/// westerly the payload of [`write_up_and_down`] drifts in: out of its reach. Returns the
/// target.
pub async fn upload_target_out_of_reach(server: &Server, id: i64) -> homeward_wire::Waypoint {
    let target = homeward_wire::Waypoint {
        lat_deg: 39.6,
        lon_deg: -104.0 - 60.0 / (111.32 * 39.6f64.to_radians().cos()),
        alt_m: 1600.0,
    };
    let body = homeward_wire::MissionRequest {
        waypoints: vec![homeward_wire::Waypoint {
            alt_m: 1904.8,
            ..target
        }],
        target: Some(target),
        params: Vec::new(),
        release_alt_m: None,
    };
    let resp = reqwest::Client::new()
        .post(server.url(&format!("/api/flights/{id}/mission")))
        .bearer_auth(server.token())
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 200, "{}", resp.text().await.unwrap());
    target
}

/// GGA + RMC for one epoch at `hhmmss` on 2024-06-01 (checksums computed).
pub fn epoch(hhmmss: &str, lat_deg: f64, lon_deg: f64, alt_m: f64) -> String {
    use homeward_server::decode::nmea::with_checksum;
    let (lat, ns) = (
        (lat_deg.abs().trunc() * 100.0 + lat_deg.abs().fract() * 60.0),
        if lat_deg >= 0.0 { 'N' } else { 'S' },
    );
    let (lon, ew) = (
        (lon_deg.abs().trunc() * 100.0 + lon_deg.abs().fract() * 60.0),
        if lon_deg >= 0.0 { 'E' } else { 'W' },
    );
    with_checksum(&format!(
        "$GPGGA,{hhmmss},{lat:09.4},{ns},{lon:010.4},{ew},1,08,1.0,{alt_m:.1},M,0.0,M,,"
    )) + &with_checksum(&format!(
        "$GPRMC,{hhmmss},A,{lat:09.4},{ns},{lon:010.4},{ew},10.0,90.0,010624,,,A"
    ))
}

/// The example scenario moved under the GFS sample's grid (central Florida) with a
/// team-sized uncertainty set (the thesis's ±10 mile release error leaves no robust region
/// at these deployment heights) and a 6 km deployment (automatic, the thesis parafoil opens
/// near 10 km here, where the waypoint search finds no path through its sampled states
/// although the target is inside the region: issue 12, open); the caller appends its own
/// `[wind]` table.
pub fn florida_scenario_without_wind() -> String {
    let example = std::fs::read_to_string(repo_root().join("planner/scenarios/example.toml"))
        .expect("the example scenario");
    let head = &example[..example
        .find("[wind]")
        .expect("the example has a [wind] table")];
    let moved = head
        .replace("lat_deg = 39.6082", "lat_deg = 28.60")
        .replace("lon_deg = -104.0414", "lon_deg = -82.40")
        .replace("alt_m = 1592.0", "alt_m = 20.0")
        .replace("lat_deg = 39.5450", "lat_deg = 28.66")
        .replace("lon_deg = -103.1630", "lon_deg = -81.70")
        .replace("alt_m = 1500.0", "alt_m = 10.0")
        .replace("deploy_alt_m = \"auto\"", "deploy_alt_m = 6000.0");
    format!(
        "{moved}[uncertainty]\nwind_speed_mps = 1.0\nwind_direction_deg = 5.0\nstart_m = 500.0\n\
         airspeed_shortfall_mps = 0.5\nmargin_m = 100.0\n\n"
    )
}

/// The real GFS 0.5° sample: Florida, run 2017-04-24 06Z, hours +36, +39, +42, +45.
pub fn florida_gfs() -> PathBuf {
    shared_data().join("grib/gfs_0p50_2017_daytona_4times.grib2")
}
