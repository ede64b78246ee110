//! `homeward wind fetch`: a regional GFS forecast from NOAA into the data folder, where the
//! server (running or started later) picks up the newest complete run.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, Subcommand};

use crate::forecast::WIND_DIR;
use crate::forecast_fetch::{self, parse_hours, parse_run, Area, FetchRequest, Resolution};

#[derive(Debug, Subcommand)]
pub enum WindCommand {
    /// Download the GFS subset (HGT, UGRD, VGRD on the isobaric levels) around a point for
    /// the forecast hours asked for; an interrupted fetch resumes when run again.
    Fetch(FetchArgs),
}

#[derive(Debug, Args)]
pub struct FetchArgs {
    /// Centre of the region, LAT,LON in degrees (the launch site).
    #[arg(long, allow_hyphen_values = true)]
    around: String,
    /// Half-width of the region, km.
    #[arg(long, default_value_t = 300.0)]
    radius_km: f64,
    /// Forecast hours after the run, FIRST-LAST.
    #[arg(long, default_value = "0-72")]
    hours: String,
    /// Hours between files (0.5° has every 3 h; 0.25° every hour to +120).
    #[arg(long, default_value_t = 3)]
    step_h: u32,
    /// `latest` (the newest run already holding the last hour), or YYYYMMDDHH.
    #[arg(long, default_value = "latest")]
    run: String,
    #[arg(long, value_enum, default_value = "0p25")]
    resolution: Resolution,
    /// The server's data folder; the run goes to its wind/ folder.
    #[arg(long, default_value = "data")]
    data_dir: PathBuf,
    /// Complete runs to keep (older ones are deleted).
    #[arg(long, default_value_t = 2)]
    keep: usize,
    /// The GRIB filter service.
    #[arg(long, default_value = forecast_fetch::NOMADS)]
    base_url: String,
    /// The time `latest` counts back from, RFC 3339 (default: now).
    #[arg(long, hide = true)]
    now: Option<String>,
}

pub fn run(cmd: WindCommand) -> anyhow::Result<()> {
    match cmd {
        WindCommand::Fetch(a) => fetch(a),
    }
}

fn fetch(a: FetchArgs) -> anyhow::Result<()> {
    let (lat, lon) = a
        .around
        .split_once(',')
        .and_then(|(la, lo)| {
            Some((
                la.trim().parse::<f64>().ok()?,
                lo.trim().parse::<f64>().ok()?,
            ))
        })
        .filter(|(la, lo)| (-90.0..=90.0).contains(la) && (-180.0..=180.0).contains(lo))
        .with_context(|| {
            format!(
                "--around {:?}: give LAT,LON in degrees, e.g. 39.6,-104.0",
                a.around
            )
        })?;
    anyhow::ensure!(
        a.radius_km > 0.0 && a.radius_km <= 2000.0,
        "--radius-km {}: between 0 and 2000",
        a.radius_km
    );
    let now = match &a.now {
        Some(t) => chrono::DateTime::parse_from_rfc3339(t)
            .context("--now")?
            .with_timezone(&chrono::Utc),
        None => chrono::Utc::now(),
    };
    let req = FetchRequest {
        base_url: a.base_url.clone(),
        resolution: a.resolution,
        run: match a.run.as_str() {
            "latest" => None,
            r => Some(parse_run(r)?),
        },
        hours: parse_hours(&a.hours, a.step_h)?,
        area: Area::around(lat, lon, a.radius_km, a.resolution),
        wind_dir: a.data_dir.join(WIND_DIR),
        keep: a.keep,
        now,
    };
    let done = forecast_fetch::fetch(&req)?;
    println!(
        "forecast {}: {} hours ({} downloaded, {} already here), {:.1} MB",
        done.run_dir.display(),
        done.downloaded + done.kept,
        done.downloaded,
        done.kept,
        done.bytes as f64 / 1e6
    );
    for p in &done.pruned {
        println!("removed the older run {}", p.display());
    }
    Ok(())
}
