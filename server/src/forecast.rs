//! Fetched forecasts on disk: `data/wind/<YYYYMMDDHH>/` holds one GRIB2 file per forecast
//! hour (`fFFF.grib2`) and, once every hour is in and checked, `complete.json` (the
//! manifest: each file's size and SHA-256). A run without its manifest is a download in
//! progress and is never loaded; a file that no longer matches the manifest is reported by
//! name. The server loads the newest complete run and swaps to a newer one when it lands.

use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};
use std::time::Duration;

use anyhow::{bail, Context};
use serde::{Deserialize, Serialize};

use crate::wind::Dataset;

/// The folder of fetched runs inside the data folder.
pub const WIND_DIR: &str = "wind";
/// The manifest that marks a run complete.
pub const MANIFEST: &str = "complete.json";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Model run, `YYYYMMDDHH`.
    pub run: String,
    /// Where it came from (the filter URL without its query).
    pub source: String,
    pub hours: Vec<u32>,
    pub files: Vec<ManifestFile>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestFile {
    pub name: String,
    pub bytes: u64,
    pub sha256: String,
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    homeward_firmware::mavlink::sha256::sha256(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Run folders under `wind_dir`, newest first (names are `YYYYMMDDHH`, so they sort by time).
pub fn runs(wind_dir: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(wind_dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir() && is_run_name(p))
        .collect();
    dirs.sort();
    dirs.reverse();
    dirs
}

fn is_run_name(p: &Path) -> bool {
    p.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.len() == 10 && n.bytes().all(|b| b.is_ascii_digit()))
}

/// Reads a complete run: every file the manifest names, checked against its size and
/// checksum, decoded as one dataset. Fails naming the file that does not match.
pub fn load_run(dir: &Path) -> anyhow::Result<Dataset> {
    let manifest_path = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&manifest_path)
        .with_context(|| format!("{} is not a complete run (no {MANIFEST})", dir.display()))?;
    let manifest: Manifest = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a manifest", manifest_path.display()))?;
    let mut all = Vec::new();
    for f in &manifest.files {
        let path = dir.join(&f.name);
        let bytes =
            std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
        if bytes.len() as u64 != f.bytes || sha256_hex(&bytes) != f.sha256 {
            bail!(
                "{} is corrupt: {} bytes, checksum {}; the manifest says {} bytes, {}",
                path.display(),
                bytes.len(),
                &sha256_hex(&bytes)[..12],
                f.bytes,
                &f.sha256[..f.sha256.len().min(12)]
            );
        }
        all.extend_from_slice(&bytes);
    }
    Dataset::from_grib2(&all, dir.display().to_string())
}

/// The newest complete run that loads, with the errors of newer ones that did not.
pub fn newest(wind_dir: &Path) -> (Option<(PathBuf, Dataset)>, Vec<String>) {
    let mut errors = Vec::new();
    for dir in runs(wind_dir) {
        if !dir.join(MANIFEST).exists() {
            continue; // a download in progress
        }
        match load_run(&dir) {
            Ok(ds) => return (Some((dir, ds)), errors),
            Err(e) => errors.push(format!("{e:#}")),
        }
    }
    (None, errors)
}

/// The forecast the server plans with, replaced when a newer run lands.
#[derive(Clone, Default)]
pub struct SharedForecast(Arc<RwLock<Option<Dataset>>>);

impl SharedForecast {
    pub fn new(ds: Option<Dataset>) -> Self {
        Self(Arc::new(RwLock::new(ds)))
    }

    pub fn current(&self) -> Option<Dataset> {
        self.0
            .read()
            .map(|g| g.clone())
            .unwrap_or_else(|p| p.into_inner().clone())
    }

    fn replace(&self, ds: Dataset) {
        match self.0.write() {
            Ok(mut g) => *g = Some(ds),
            Err(p) => *p.into_inner() = Some(ds),
        }
    }
}

/// How often the server looks for a newer complete run.
pub const WATCH_EVERY: Duration = Duration::from_secs(5);

/// The newest run folder that holds a manifest (complete), with the manifest's time (a run
/// fetched again gets a new one), without reading its files.
fn newest_complete(wind_dir: &Path) -> Option<(PathBuf, Option<std::time::SystemTime>)> {
    runs(wind_dir).into_iter().find_map(|d| {
        let m = std::fs::metadata(d.join(MANIFEST)).ok()?;
        Some((d, m.modified().ok()))
    })
}

/// Swaps in each newer complete run of `wind_dir` as it lands (no restart). A run is read
/// once when it appears, not on every look; one that fails is reported once.
pub async fn watch(wind_dir: PathBuf, forecast: SharedForecast, mut loaded: Option<PathBuf>) {
    let mut tried = loaded.as_ref().and_then(|_| newest_complete(&wind_dir));
    loop {
        tokio::time::sleep(WATCH_EVERY).await;
        let Some(newest) = newest_complete(&wind_dir) else {
            continue;
        };
        if tried.as_ref() == Some(&newest) {
            continue;
        }
        tried = Some(newest.clone());
        let dir = newest.0;
        let d = dir.clone();
        match tokio::task::spawn_blocking(move || load_run(&d)).await {
            Ok(Ok(ds)) => {
                tracing::info!(run = %ds.run_iso(), path = %dir.display(), "newer forecast loaded");
                forecast.replace(ds);
                loaded = Some(dir);
            }
            Ok(Err(e)) => tracing::error!(
                error = format!("{e:#}"),
                kept = ?loaded,
                "a fetched forecast does not load"
            ),
            Err(e) => tracing::error!(error = %e, "forecast loader failed"),
        }
    }
}

/// Deletes all but the newest `keep` complete runs, and any unfinished run older than the
/// newest complete one (a newer unfinished run may be a download in progress).
pub fn prune(wind_dir: &Path, keep: usize) -> std::io::Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    let mut complete_seen = 0;
    for dir in runs(wind_dir) {
        let complete = dir.join(MANIFEST).exists();
        let drop = if complete {
            complete_seen += 1;
            complete_seen > keep
        } else {
            complete_seen > 0
        };
        if drop {
            std::fs::remove_dir_all(&dir)?;
            removed.push(dir);
        }
    }
    Ok(removed)
}
