//! `homeward wind fetch`: downloads a regional GFS subset from NOAA's GRIB filter service
//! into `data/wind/<run>/`, one file per forecast hour, then marks the run complete.
//!
//! The service is NOMADS's "grib filter" CGI (https://nomads.ncep.noaa.gov/, "GRIB
//! filter" → gfs_0p25 / gfs_0p50; the URL form is the one its "Show the URL only for web
//! programming" button gives):
//!
//! `{base}/cgi-bin/filter_gfs_0p25.pl?dir=%2Fgfs.YYYYMMDD%2FHH%2Fatmos&file=gfs.tHHz.pgrb2.0p25.fFFF`
//! `&var_HGT=on&var_UGRD=on&var_VGRD=on&lev_1000_mb=on&…&subregion=&toplat=N&leftlon=W&rightlon=E&bottomlat=S`
//!
//! (0.5°: `filter_gfs_0p50.pl` and `gfs.tHHz.pgrb2full.0p50.fFFF`.) A file is kept only when
//! its size matches what the server announced and it decodes as GRIB2 holding that run and
//! hour; a partial download stays `.part` and is resumed (HTTP Range when the server honours
//! it, else restarted); the run's manifest (`complete.json`: sizes and SHA-256) is written
//! last, so a run the server can see is always whole.

use std::io::{IsTerminal, Read, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use chrono::{DateTime, Datelike, Duration, Timelike, Utc};
use homeward_planner::wind::gfs::GfsWind;

use crate::forecast::{self, Manifest, ManifestFile, MANIFEST};

/// NOAA's public service.
pub const NOMADS: &str = "https://nomads.ncep.noaa.gov";

/// Isobaric levels asked for, hPa: the GFS pressure levels up to 1 hPa (~48 km), so a
/// burst above 30 km still has winds. Levels a run lacks are simply left out by the filter.
pub const LEVELS_HPA: [&str; 31] = [
    "1000", "975", "950", "925", "900", "850", "800", "750", "700", "650", "600", "550", "500",
    "450", "400", "350", "300", "250", "200", "150", "100", "70", "50", "40", "30", "20", "15",
    "10", "7", "5", "1",
];

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Resolution {
    /// 0.25°, hourly to +120 h.
    #[value(name = "0p25")]
    P25,
    /// 0.5°, every 3 h.
    #[value(name = "0p50")]
    P50,
}

impl Resolution {
    fn tag(self) -> &'static str {
        match self {
            Resolution::P25 => "0p25",
            Resolution::P50 => "0p50",
        }
    }

    fn file(self, hh: u32, hour: u32) -> String {
        match self {
            Resolution::P25 => format!("gfs.t{hh:02}z.pgrb2.0p25.f{hour:03}"),
            Resolution::P50 => format!("gfs.t{hh:02}z.pgrb2full.0p50.f{hour:03}"),
        }
    }
}

/// The region asked for, degrees (longitudes −180…180).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Area {
    pub top_lat: f64,
    pub bottom_lat: f64,
    pub left_lon: f64,
    pub right_lon: f64,
}

impl Area {
    /// A box of `radius_km` around a point, plus one grid step so that interpolation at its
    /// edge has nodes on both sides.
    pub fn around(lat_deg: f64, lon_deg: f64, radius_km: f64, res: Resolution) -> Self {
        let pad = match res {
            Resolution::P25 => 0.25,
            Resolution::P50 => 0.5,
        };
        let dlat = radius_km / 111.2 + pad;
        let dlon = radius_km / (111.2 * lat_deg.to_radians().cos().max(0.05)) + pad;
        Self {
            top_lat: (lat_deg + dlat).min(90.0),
            bottom_lat: (lat_deg - dlat).max(-90.0),
            left_lon: lon_deg - dlon,
            right_lon: lon_deg + dlon,
        }
    }
}

#[derive(Debug, Clone)]
pub struct FetchRequest {
    pub base_url: String,
    pub resolution: Resolution,
    /// `None`: the newest run on the server that already has the last hour asked for.
    pub run: Option<DateTime<Utc>>,
    pub hours: Vec<u32>,
    pub area: Area,
    /// `data/wind`.
    pub wind_dir: PathBuf,
    /// Complete runs kept after this one lands.
    pub keep: usize,
    /// The time "latest" counts back from.
    pub now: DateTime<Utc>,
}

/// What a fetch did.
#[derive(Debug, Clone)]
pub struct Fetched {
    pub run_dir: PathBuf,
    pub downloaded: usize,
    /// Hours already complete on disk from an earlier, interrupted fetch.
    pub kept: usize,
    pub bytes: u64,
    pub pruned: Vec<PathBuf>,
}

/// A run as its folder names it, `YYYYMMDDHH`.
pub fn run_name(run: DateTime<Utc>) -> String {
    run.format("%Y%m%d%H").to_string()
}

/// `YYYYMMDDHH` (the hour a multiple of 6).
pub fn parse_run(text: &str) -> anyhow::Result<DateTime<Utc>> {
    let t = chrono::NaiveDateTime::parse_from_str(&format!("{text}0000"), "%Y%m%d%H%M%S")
        .with_context(|| format!("--run {text:?}: give latest or YYYYMMDDHH (e.g. 2026061200)"))?;
    if t.hour() % 6 != 0 {
        bail!("--run {text}: GFS runs start at 00, 06, 12 and 18 UTC");
    }
    Ok(t.and_utc())
}

fn url(req: &FetchRequest, run: DateTime<Utc>, hour: u32) -> String {
    let day = format!("{:04}{:02}{:02}", run.year(), run.month(), run.day());
    let hh = run.hour();
    let mut u = format!(
        "{}/cgi-bin/filter_gfs_{}.pl?dir=%2Fgfs.{day}%2F{hh:02}%2Fatmos&file={}",
        req.base_url.trim_end_matches('/'),
        req.resolution.tag(),
        req.resolution.file(hh, hour)
    );
    for v in ["HGT", "UGRD", "VGRD"] {
        u.push_str(&format!("&var_{v}=on"));
    }
    for l in LEVELS_HPA {
        u.push_str(&format!("&lev_{l}_mb=on"));
    }
    let a = &req.area;
    u.push_str(&format!(
        "&subregion=&toplat={:.2}&leftlon={:.2}&rightlon={:.2}&bottomlat={:.2}",
        a.top_lat, a.left_lon, a.right_lon, a.bottom_lat
    ));
    u
}

/// Downloads every hour of the run not already on disk, checks each, writes the manifest
/// and prunes old runs.
pub fn fetch(req: &FetchRequest) -> anyhow::Result<Fetched> {
    install_tls_provider();
    let client: ureq::Agent = ureq::Agent::config_builder()
        .http_status_as_error(false)
        .timeout_connect(Some(std::time::Duration::from_secs(20)))
        .timeout_recv_body(Some(std::time::Duration::from_secs(120)))
        .build()
        .into();
    let Some(&last_hour) = req.hours.iter().max() else {
        bail!("no forecast hours asked for");
    };
    let run = match req.run {
        Some(r) => r,
        None => latest_run(&client, req, last_hour)?,
    };
    let run_dir = req.wind_dir.join(run_name(run));
    std::fs::create_dir_all(&run_dir)
        .with_context(|| format!("cannot create {}", run_dir.display()))?;
    let mut out = Fetched {
        run_dir: run_dir.clone(),
        downloaded: 0,
        kept: 0,
        bytes: 0,
        pruned: Vec::new(),
    };
    let mut files = Vec::new();
    for (k, &hour) in req.hours.iter().enumerate() {
        let name = format!("f{hour:03}.grib2");
        let path = run_dir.join(&name);
        let label = format!(
            "{} +{hour:03} h [{}/{}]",
            run_name(run),
            k + 1,
            req.hours.len()
        );
        // An hour already here and whole is kept; its bytes are read once, for the manifest too.
        let kept = std::fs::read(&path)
            .ok()
            .filter(|b| check_file(b, run, hour).is_ok());
        let bytes = match kept {
            Some(b) => {
                out.kept += 1;
                b
            }
            None => {
                download(&client, &url(req, run, hour), &path, run, hour, &label)?;
                out.downloaded += 1;
                std::fs::read(&path)?
            }
        };
        out.bytes += bytes.len() as u64;
        files.push(ManifestFile {
            name,
            bytes: bytes.len() as u64,
            sha256: forecast::sha256_hex(&bytes),
        });
    }
    let manifest = Manifest {
        run: run_name(run),
        source: format!(
            "{}/cgi-bin/filter_gfs_{}.pl",
            req.base_url.trim_end_matches('/'),
            req.resolution.tag()
        ),
        hours: req.hours.clone(),
        files,
    };
    let tmp = run_dir.join(format!("{MANIFEST}.tmp"));
    std::fs::write(&tmp, serde_json::to_vec_pretty(&manifest)?)?;
    std::fs::rename(&tmp, run_dir.join(MANIFEST))?;
    out.pruned = forecast::prune(&req.wind_dir, req.keep.max(1))?;
    Ok(out)
}

/// ureq is built without a default TLS provider; ring is the light one (aws-lc-rs, the
/// default, needs cmake and a long C build on a field laptop or a Pi). rustls marks ring's
/// provider deprecated for lacking post-quantum key exchange, which a public forecast
/// download does not need.
#[allow(deprecated)]
fn install_tls_provider() {
    let _ = rustls::crypto::ring::default_provider().install_default();
}

/// The newest run (stepping back 6 h from `now`, a day at most) whose last hour asked for
/// is already on the server: a run is published hour by hour over about four hours.
fn latest_run(
    client: &ureq::Agent,
    req: &FetchRequest,
    last_hour: u32,
) -> anyhow::Result<DateTime<Utc>> {
    let now = req.now;
    let floor = now
        .date_naive()
        .and_hms_opt(now.hour() / 6 * 6, 0, 0)
        .map(|t| t.and_utc());
    let Some(mut run) = floor else {
        bail!("cannot round {now} to a GFS run");
    };
    for _ in 0..5 {
        let r = client
            .get(url(req, run, last_hour))
            .call()
            .map_err(|e| offline(&req.base_url, e))?;
        if r.status().is_success() {
            let mut head = [0u8; 4];
            let mut body = r.into_body().into_reader();
            if body.read_exact(&mut head).is_ok() && &head == b"GRIB" {
                return Ok(run);
            }
        }
        run -= Duration::hours(6);
    }
    bail!(
        "no GFS run of the last day has hour +{last_hour} on {} yet: ask for fewer hours or an earlier --run",
        req.base_url
    )
}

fn offline(base: &str, e: ureq::Error) -> anyhow::Error {
    anyhow::anyhow!(
        "cannot reach {base}: {e} (offline? forecasts already in the data folder are kept)"
    )
}

/// One hour into `path`, through `path.part`, resumed from what an earlier attempt left.
fn download(
    client: &ureq::Agent,
    url: &str,
    path: &Path,
    run: DateTime<Utc>,
    hour: u32,
    label: &str,
) -> anyhow::Result<()> {
    let part = path.with_extension("grib2.part");
    let have = std::fs::metadata(&part).map(|m| m.len()).unwrap_or(0);
    let mut request = client.get(url);
    if have > 0 {
        request = request.header("Range", format!("bytes={have}-"));
    }
    let base = url.split("/cgi-bin").next().unwrap_or(url);
    let r = request.call().map_err(|e| offline(base, e))?;
    let status = r.status();
    if status == 404 {
        bail!("{label}: not on the server (not published yet, or too old): {url}");
    }
    if !status.is_success() {
        bail!("{label}: the server answered {status}: {url}");
    }
    let resumed = status == 206 && have > 0;
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(resumed)
        .write(true)
        .truncate(!resumed)
        .open(&part)
        .with_context(|| format!("cannot write {}", part.display()))?;
    let start = if resumed { have } else { 0 };
    let expected = r
        .headers()
        .get("content-length")
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok())
        .map(|n| n + start);
    let mut body = r.into_body().into_reader();
    let mut got = start;
    let tty = std::io::stderr().is_terminal();
    let mut buf = vec![0u8; 64 * 1024];
    loop {
        let n = match body.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) => {
                // What arrived is kept for the next attempt to resume from.
                file.sync_all()?;
                bail!(
                    "{label}: the download broke off after {got} bytes ({e}); run the same command again to resume"
                );
            }
        };
        file.write_all(&buf[..n])?;
        got += n as u64;
        if tty {
            eprint!(
                "\r{label} {:>9.1} kB{}",
                got as f64 / 1000.0,
                progress(got, expected)
            );
        }
    }
    file.sync_all()?;
    drop(file);
    if tty {
        eprintln!();
    } else {
        eprintln!("{label} {:.1} kB", got as f64 / 1000.0);
    }
    if let Some(n) = expected.filter(|&n| n != got) {
        bail!("{label}: {got} bytes arrived of the {n} announced; run the same command again to resume");
    }
    let bytes = std::fs::read(&part)?;
    if let Err(e) = check_file(&bytes, run, hour) {
        // Not a forecast (an error page, a wrong hour): never kept, never resumed from.
        let _ = std::fs::remove_file(&part);
        bail!("{label}: {e} ({url})");
    }
    std::fs::rename(&part, path)?;
    Ok(())
}

fn progress(got: u64, expected: Option<u64>) -> String {
    match expected {
        Some(n) if n > 0 => format!(" {:>3.0} %", 100.0 * got as f64 / n as f64),
        _ => String::new(),
    }
}

/// A downloaded hour is whole GRIB2 of the run and hour asked for, with winds and heights.
fn check_file(bytes: &[u8], run: DateTime<Utc>, hour: u32) -> anyhow::Result<()> {
    if !bytes.starts_with(b"GRIB") || !bytes.ends_with(b"7777") {
        bail!("not a whole GRIB2 file ({} bytes)", bytes.len());
    }
    let g = GfsWind::from_grib2(bytes).map_err(|e| anyhow::anyhow!("does not decode: {e}"))?;
    if g.run_unix_s() != run.timestamp() {
        bail!("the file is of another run");
    }
    if !g
        .forecast_hours()
        .iter()
        .any(|h| (*h - f64::from(hour)).abs() < 1e-6)
    {
        bail!("the file does not hold hour +{hour}");
    }
    Ok(())
}

/// `0-72`, `36-45` or `12`: whole hours, every `step_h`.
pub fn parse_hours(text: &str, step_h: u32) -> anyhow::Result<Vec<u32>> {
    let bad = || format!("--hours {text:?}: give FIRST-LAST, e.g. 0-72");
    let (a, b) = match text.split_once('-') {
        Some((a, b)) => (a.trim(), b.trim()),
        None => (text.trim(), text.trim()),
    };
    let (first, last): (u32, u32) = (a.parse().with_context(bad)?, b.parse().with_context(bad)?);
    if last < first || last > 384 || step_h == 0 {
        bail!(
            "{}; the last hour at most 384 and the step at least 1",
            bad()
        );
    }
    Ok((first..=last).step_by(step_h as usize).collect())
}
