//! `homeward doctor`: checks, before the launch site does, what a field setup gets wrong —
//! devices, permissions, the port, the data folder, secrets' file modes, the forecast and the
//! map — and says for each failure how to fix it. One line per check.

use std::fmt;
use std::io::ErrorKind;
use std::os::unix::fs::{MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::Path;

use crate::config::ServeConfig;
use crate::links::serial::SerialSpec;
use crate::links::sources::{ChaseSpec, TrackerSpec};

/// Below this much free space in the data folder a flight's records may not fit.
const MIN_FREE_BYTES: u64 = 100 << 20;
/// Below this much, say so before it becomes a failure.
const LOW_FREE_BYTES: u64 = 1 << 30;
/// GFS runs every 6 h; a forecast older than a day has been replaced four times.
const STALE_FORECAST_S: i64 = 24 * 3600;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Ok,
    Warn,
    Fail,
}

/// One check's outcome: what was checked, what was found, and how to fix a problem.
#[derive(Debug, Clone)]
pub struct Check {
    pub level: Level,
    pub what: &'static str,
    pub found: String,
    pub fix: Option<String>,
}

impl Check {
    fn ok(what: &'static str, found: impl Into<String>) -> Self {
        Self {
            level: Level::Ok,
            what,
            found: found.into(),
            fix: None,
        }
    }

    fn warn(what: &'static str, found: impl Into<String>, fix: impl Into<String>) -> Self {
        Self::with_fix(Level::Warn, what, found.into(), fix.into())
    }

    fn fail(what: &'static str, found: impl Into<String>, fix: impl Into<String>) -> Self {
        Self::with_fix(Level::Fail, what, found.into(), fix.into())
    }

    fn with_fix(level: Level, what: &'static str, found: String, fix: String) -> Self {
        Self {
            level,
            what,
            found,
            fix: Some(fix),
        }
    }
}

impl fmt::Display for Check {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let tag = match self.level {
            Level::Ok => "ok  ",
            Level::Warn => "warn",
            Level::Fail => "FAIL",
        };
        write!(f, "{tag} {:<10} {}", self.what, self.found)?;
        if let Some(fix) = &self.fix {
            write!(f, " — {fix}")?;
        }
        Ok(())
    }
}

/// Every check for the configuration the server would run with.
pub async fn run(cfg: &ServeConfig, console: &crate::console::Console) -> Vec<Check> {
    let mut out = Vec::new();
    if cfg.trackers.is_empty() && cfg.autopilot.is_none() {
        out.push(Check::ok(
            "links",
            "no tracker or autopilot given: the server will fly the demo flight",
        ));
    }
    for t in &cfg.trackers {
        out.push(tracker(t).await);
    }
    match &cfg.chase {
        Some(ChaseSpec::Nmea(spec)) => out.push(serial_device("chase", spec).0),
        Some(ChaseSpec::Gpsd(host)) => out.push(tcp_service("chase", host, "gpsd").await),
        None => {}
    }
    if let Some(a) = &cfg.aprs_is {
        out.push(Check::ok(
            "aprs-is",
            format!("{} (needs internet in the field)", a.addr),
        ));
    }
    match &cfg.autopilot {
        Some(spec) => {
            let (link, port) = serial_device("autopilot", spec);
            out.push(link);
            if let Some(port) = port {
                out.push(autopilot_params(spec, port, &cfg.data_dir).await);
            }
        }
        None if !cfg.trackers.is_empty() => out.push(Check::warn(
            "autopilot",
            "not given",
            "give --autopilot PATH[:BAUD] to upload missions and see its telemetry",
        )),
        None => {}
    }
    out.push(port(cfg.bind));
    out.extend(data_dir(&cfg.data_dir));
    out.push(store(&cfg.data_dir).await);
    out.push(secret_file(
        "token",
        &cfg.data_dir.join(crate::auth::TOKEN_FILE),
    ));
    out.push(secret_file(
        "signing",
        &cfg.data_dir.join(crate::signing::KEY_FILE),
    ));
    out.push(forecast(cfg, crate::store::now_ms() / 1000));
    out.push(console_files(console));
    out.push(tiles(cfg).await);
    out
}

/// One tracker source: a serial device, a TCP service to reach, or a UDP port to listen on.
async fn tracker(t: &TrackerSpec) -> Check {
    match t {
        TrackerSpec::Nmea(spec)
        | TrackerSpec::Tnc2(spec)
        | TrackerSpec::Kiss(spec)
        | TrackerSpec::Ukhas(spec) => serial_device("tracker", spec).0,
        TrackerSpec::KissTcp(host) => tcp_service("tracker", host, "the KISS TNC (Direwolf)").await,
        TrackerSpec::UkhasUdp(addr) | TrackerSpec::PayloadSummary(addr) => {
            match std::net::UdpSocket::bind(addr) {
                Ok(_) => Check::ok("tracker", format!("{t}: UDP {addr} is free to listen on")),
                Err(e) => Check::fail(
                    "tracker",
                    format!("{t}: cannot listen on UDP {addr}: {e}"),
                    "another program (chasemapper?) holds the port: stop it or choose another",
                ),
            }
        }
    }
}

/// A TCP service the server reads from answers.
async fn tcp_service(what: &'static str, host: &str, name: &str) -> Check {
    let connect = tokio::net::TcpStream::connect(host);
    match tokio::time::timeout(std::time::Duration::from_secs(3), connect).await {
        Ok(Ok(_)) => Check::ok(what, format!("{name} answers at {host}")),
        Ok(Err(e)) => Check::fail(
            what,
            format!("{name} at {host}: {e}"),
            format!("start {name}, or correct the address"),
        ),
        Err(_) => Check::fail(
            what,
            format!("{name} at {host} does not answer within 3 s"),
            "check the address and any firewall",
        ),
    }
}

/// A serial device exists, this user may open it read-write, and no other program holds it.
/// Checks a serial device and hands back the port it opened, as the server would open it.
fn serial_device(
    what: &'static str,
    spec: &SerialSpec,
) -> (Check, Option<tokio_serial::SerialStream>) {
    match open_device(what, spec) {
        Ok(port) => (
            Check::ok(what, format!("{spec} opens read-write")),
            Some(port),
        ),
        Err(check) => (check, None),
    }
}

fn open_device(what: &'static str, spec: &SerialSpec) -> Result<tokio_serial::SerialStream, Check> {
    let path = spec.path.display().to_string();
    let meta = match std::fs::metadata(&spec.path) {
        Ok(m) => m,
        Err(e) if e.kind() == ErrorKind::NotFound => {
            return Err(Check::fail(
                what,
                format!("{path} does not exist"),
                "plug the device in and look for its name with `ls -l /dev/serial/by-id/`",
            ))
        }
        Err(e) => return Err(Check::fail(what, format!("{path}: {e}"), "check the path")),
    };
    let opened = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .custom_flags(nix::libc::O_NOCTTY | nix::libc::O_NONBLOCK)
        .open(&spec.path);
    match opened {
        Ok(_) => {}
        Err(e) if e.kind() == ErrorKind::PermissionDenied => {
            let group = nix::unistd::Group::from_gid(nix::unistd::Gid::from_raw(meta.gid()))
                .ok()
                .flatten()
                .map(|g| g.name)
                .unwrap_or_else(|| meta.gid().to_string());
            return Err(Check::fail(
                what,
                format!("{path}: permission denied (owned by group {group})"),
                format!(
                    "add this user to that group: `sudo usermod -aG {group} $USER`, then log out and in"
                ),
            ));
        }
        Err(e) => {
            return Err(Check::fail(
                what,
                format!("{path}: {e}"),
                "check the device",
            ))
        }
    }
    // Opened as the server opens it: exclusive, 8N1 at the given baud.
    crate::links::serial::open(spec).map_err(|e| {
        Check::fail(
            what,
            format!("{path} cannot be opened as a serial port: {e}"),
            format!("another program may hold it (gpsd, ModemManager, a second homeward): `fuser -v {path}`"),
        )
    })
}

/// The autopilot answers a PARAM_REQUEST_LIST: the link and its baud rate work, and the
/// vehicle's parameters (what the plan will fly with) are shown.
async fn autopilot_params(
    spec: &SerialSpec,
    mut port: tokio_serial::SerialStream,
    data_dir: &Path,
) -> Check {
    use homeward_firmware::mavlink::msg::{crc_extra, ParamRequestList, ParamValue};
    use homeward_firmware::mavlink::{FrameParser, FrameWriter, COMPONENT_ID, SYSTEM_ID};
    use tokio::io::{AsyncReadExt, AsyncWriteExt};

    // A read needs no signature; with the server's key it goes signed as the server's would.
    let signer = std::fs::read_to_string(data_dir.join(crate::signing::KEY_FILE))
        .ok()
        .and_then(|t| crate::signing::parse_key(t.trim()))
        .map(crate::signing::Signer::new);
    let mut writer = FrameWriter::new(
        crate::mission::GCS_SYSTEM_ID,
        crate::mission::GCS_COMPONENT_ID,
    );
    let request = ParamRequestList {
        target_system: SYSTEM_ID,
        target_component: COMPONENT_ID,
    };
    let mut parser = FrameParser::new();
    let mut values = std::collections::BTreeMap::new();
    let mut count = None;
    let mut buf = [0u8; 512];
    // Asked up to three times: one lost frame on a radio link is no failure.
    for _ in 0..3 {
        let frame = match &signer {
            Some(signer) => signer.frame(&mut writer, &request),
            None => {
                let mut buf = [0u8; homeward_firmware::mavlink::MAX_FRAME];
                let n = writer.write(&request, &mut buf);
                buf[..n].to_vec()
            }
        };
        if port.write_all(&frame).await.is_err() {
            break;
        }
        let deadline = tokio::time::Instant::now() + std::time::Duration::from_millis(1500);
        while count.is_none_or(|c| values.len() < c) {
            let n = match tokio::time::timeout_at(deadline, port.read(&mut buf)).await {
                Ok(Ok(n)) if n > 0 => n,
                _ => break,
            };
            for &b in &buf[..n] {
                let Some(Ok(frame)) = parser.push(b, crc_extra) else {
                    continue;
                };
                if let Some(v) = frame.decode::<ParamValue>() {
                    count = Some(usize::from(v.param_count));
                    let name: String = v
                        .param_id
                        .iter()
                        .take_while(|c| **c != 0)
                        .map(|c| char::from(*c))
                        .collect();
                    values.insert(v.param_index, (name, v.param_value));
                }
            }
        }
        if count.is_some_and(|c| values.len() >= c) {
            break;
        }
    }
    let shown = values
        .values()
        .map(|(n, v)| format!("{n}={v}"))
        .collect::<Vec<_>>()
        .join(" ");
    match count {
        Some(c) if values.len() >= c => {
            Check::ok("params", format!("{c} parameters read back: {shown}"))
        }
        Some(c) => Check::warn(
            "params",
            format!("{} of {c} parameters read back: {shown}", values.len()),
            "the link loses frames: check the radio and its baud rate",
        ),
        None => Check::fail(
            "params",
            format!("{spec}: no answer to PARAM_REQUEST_LIST"),
            "check that it is powered and runs Homeward's firmware, and the baud rate (57600 for the APM)",
        ),
    }
}

/// The console's address is free to listen on.
fn port(bind: std::net::SocketAddr) -> Check {
    match std::net::TcpListener::bind(bind) {
        Ok(_) => Check::ok("port", format!("{bind} is free")),
        Err(e) if e.kind() == ErrorKind::AddrInUse => Check::fail(
            "port",
            format!("{bind} is already in use"),
            format!(
                "stop what listens there (`ss -ltnp 'sport = :{}'`) or choose another with --bind",
                bind.port()
            ),
        ),
        Err(e) if e.kind() == ErrorKind::PermissionDenied => Check::fail(
            "port",
            format!("{bind}: permission denied"),
            "ports below 1024 need privileges: use one above 1024 (e.g. 8080)",
        ),
        Err(e) => Check::fail(
            "port",
            format!("{bind}: {e}"),
            "choose an address of this machine with --bind",
        ),
    }
}

/// The data folder can be created and written, with room for flights.
fn data_dir(dir: &Path) -> Vec<Check> {
    let name = dir.display().to_string();
    if let Err(e) = std::fs::create_dir_all(dir) {
        return vec![Check::fail(
            "data",
            format!("cannot create {name}: {e}"),
            "choose a writable folder with --data-dir",
        )];
    }
    let probe = dir.join(".homeward-doctor-probe");
    let written =
        std::fs::write(&probe, b"probe").and_then(|_| std::fs::File::open(&probe)?.sync_all());
    let _ = std::fs::remove_file(&probe);
    let mut out = vec![match written {
        Ok(()) => Check::ok("data", format!("{name} is writable")),
        Err(e) => Check::fail(
            "data",
            format!("{name} cannot be written: {e}"),
            format!("give this user the folder (`sudo chown -R $USER {name}`) or choose another with --data-dir"),
        ),
    }];
    if let Ok(s) = nix::sys::statvfs::statvfs(dir) {
        // Narrower than u64 on 32-bit targets (a Raspberry Pi OS 32-bit build).
        #[allow(clippy::unnecessary_cast)]
        let free = s.blocks_available() as u64 * s.fragment_size() as u64;
        let mib = free >> 20;
        out.push(if free < MIN_FREE_BYTES {
            Check::fail(
                "disk",
                format!("{mib} MiB free in {name}"),
                "free some space or move --data-dir: a flight needs tens of MiB",
            )
        } else if free < LOW_FREE_BYTES {
            Check::warn(
                "disk",
                format!("{mib} MiB free in {name}"),
                "enough for a few flights; free some space before a long campaign",
            )
        } else {
            Check::ok("disk", format!("{mib} MiB free in {name}"))
        });
    }
    out
}

/// The flight store, when there is one, is sound and of a schema this binary can read.
async fn store(dir: &Path) -> Check {
    let path = dir.join(crate::store::DB_FILE);
    if !path.exists() {
        return Check::ok(
            "store",
            format!("{} will be created at start", path.display()),
        );
    }
    match crate::store::inspect(&path).await {
        Ok(s) if !s.integrity_ok => Check::fail(
            "store",
            format!("{} fails SQLite's integrity check", path.display()),
            "restore it from a backup (`homeward backup` makes them)",
        ),
        Ok(s) if s.unknown_migrations > 0 => Check::fail(
            "store",
            format!(
                "{} was written by a newer homeward ({} schema changes this binary does not know)",
                path.display(),
                s.unknown_migrations
            ),
            "install that newer release again, or restore a backup made by this one",
        ),
        Ok(s) => Check::ok(
            "store",
            format!(
                "{}: {} flights{}",
                path.display(),
                s.flights,
                if s.pending_migrations > 0 {
                    format!(
                        ", {} schema changes applied at next start (data kept)",
                        s.pending_migrations
                    )
                } else {
                    String::new()
                }
            ),
        ),
        Err(e) => Check::fail(
            "store",
            format!("{}: {e:#}", path.display()),
            "check the file's owner and mode, or restore a backup",
        ),
    }
}

/// A secret in the data folder is readable by its owner only.
fn secret_file(what: &'static str, path: &Path) -> Check {
    let name = path.display().to_string();
    match std::fs::metadata(path) {
        Err(e) if e.kind() == ErrorKind::NotFound => {
            Check::ok(what, format!("{name} will be created (mode 600) at start"))
        }
        Err(e) => Check::fail(what, format!("{name}: {e}"), "check the data folder"),
        Ok(m) => {
            let mode = m.permissions().mode() & 0o777;
            if mode & 0o077 != 0 {
                Check::fail(
                    what,
                    format!("{name} is readable by others (mode {mode:03o})"),
                    format!("`chmod 600 {name}`"),
                )
            } else {
                Check::ok(what, format!("{name} is private (mode {mode:03o})"))
            }
        }
    }
}

/// The forecast loads, and still covers the coming hours.
/// The forecast the server will load: `--wind`, else the newest complete fetched run (a
/// newer run that does not load is reported by its file).
fn forecast(cfg: &ServeConfig, now_s: i64) -> Check {
    let ds = match &cfg.wind {
        Some(path) => match crate::wind::Dataset::load(path) {
            Ok(ds) => ds,
            Err(e) => {
                return Check::fail(
                    "forecast",
                    format!("{e:#}"),
                    "download the file again (GRIB2 with HGT, UGRD, VGRD on isobaric levels)",
                )
            }
        },
        None => {
            let (found, errors) =
                crate::forecast::newest(&cfg.data_dir.join(crate::forecast::WIND_DIR));
            if let Some(e) = errors.first() {
                return Check::fail(
                    "forecast",
                    e.clone(),
                    "fetch the run again: `homeward wind fetch …`",
                );
            }
            match found {
                Some((_, ds)) => ds,
                None => {
                    return Check::warn(
                        "forecast",
                        "none loaded: predictions use the scenario's wind table",
                        "fetch one with `homeward wind fetch --around LAT,LON`, or give --wind FILE.grib2",
                    )
                }
            }
        }
    };
    let (first, last) = ds.valid_unix_s();
    let (rows, cols) = ds.gfs.grid_shape();
    let (lat0, lon0) = ds.gfs.node_lat_lon(0, 0);
    let (lat1, lon1) = ds
        .gfs
        .node_lat_lon(rows.saturating_sub(1), cols.saturating_sub(1));
    let iso = |t: i64| {
        chrono::DateTime::from_timestamp(t, 0)
            .map(|d| d.format("%Y-%m-%d %H:%MZ").to_string())
            .unwrap_or_default()
    };
    let found = format!(
        "GFS run {} valid {} to {}, lat {:.2}..{:.2} lon {:.2}..{:.2}",
        ds.run_iso(),
        iso(first),
        iso(last),
        lat0.min(lat1),
        lat0.max(lat1),
        lon0.min(lon1),
        lon0.max(lon1)
    );
    let margin = (crate::wind::MARGIN_H * 3600.0) as i64;
    if now_s > last + margin {
        Check::fail(
            "forecast",
            format!("{found}: it has ended"),
            "download a current run",
        )
    } else if now_s - ds.gfs.run_unix_s() > STALE_FORECAST_S {
        Check::warn(
            "forecast",
            format!("{found}: the run is more than a day old"),
            "newer runs come every 6 h: download one before launch",
        )
    } else {
        Check::ok("forecast", found)
    }
}

/// The console and its offline base map are present.
fn console_files(console: &crate::console::Console) -> Check {
    let missing = console.missing();
    if missing.is_empty() {
        Check::ok(
            "console",
            format!("{} (with its offline base map)", console.describe()),
        )
    } else {
        Check::fail(
            "console",
            format!("{} lacks {}", console.describe(), missing.join(", ")),
            "build the console (`bash scripts/build-frontend.sh`), then the binary again",
        )
    }
}

/// Where the map's tiles come from, as the console chooses (a tile URL wins over the offline
/// file), and that an offline file opens.
async fn tiles(cfg: &ServeConfig) -> Check {
    let url = cfg
        .tile_url
        .as_deref()
        .map(str::trim)
        .filter(|u| !u.is_empty());
    if let Some(path) = &cfg.mbtiles {
        if let Err(e) = crate::store::MbTiles::open(path).await {
            return Check::fail(
                "tiles",
                format!("{e:#}"),
                "give an MBTiles file (e.g. made with tilemaker or downloaded for the area)",
            );
        }
    }
    match (&cfg.mbtiles, url) {
        (Some(path), None) => Check::ok("tiles", format!("offline tiles from {}", path.display())),
        (Some(path), Some(url)) => Check::warn(
            "tiles",
            format!(
                "online tiles from {url}; the console shows those, not the offline {}",
                path.display()
            ),
            "drop --tile-url to use the offline tiles in the field",
        ),
        (None, Some(url)) => Check::warn(
            "tiles",
            format!("online tiles from {url}"),
            "in the field without internet only the base map shows: give --mbtiles for offline tiles",
        ),
        (None, None) => Check::warn(
            "tiles",
            "no tile source: the map shows the offline base map (borders, states, counties) only",
            "give --mbtiles FILE for offline street detail",
        ),
    }
}
