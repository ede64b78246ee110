//! The server's forecast dataset: a GFS GRIB2 file loaded once at start (`--wind`), used by
//! the Tawhiri-compatible endpoint and by scenarios whose wind source is `gfs`.

use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use homeward_planner::wind::gfs::GfsWind;
use homeward_planner::wind::{Wind, WindField};

/// Hours beyond the dataset's first and last forecast hour that a launch may still be
/// predicted with the nearest forecast.
pub const MARGIN_H: f64 = 3.0;

#[derive(Clone)]
pub struct Dataset {
    pub gfs: Arc<GfsWind>,
    /// The file or run folder it was read from.
    pub source: String,
}

impl Dataset {
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let bytes = std::fs::read(path)
            .with_context(|| format!("cannot read wind dataset {}", path.display()))?;
        Self::from_grib2(&bytes, path.display().to_string())
    }

    /// Decodes GRIB2 bytes (one file, or a fetched run's files one after another);
    /// `source` names them in errors and in `/api/config`.
    pub fn from_grib2(bytes: &[u8], source: String) -> anyhow::Result<Self> {
        let gfs = GfsWind::from_grib2(bytes).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
        Ok(Self {
            gfs: Arc::new(gfs),
            source,
        })
    }

    /// What `/api/config` says of this dataset.
    pub fn info(&self) -> homeward_wire::ForecastInfo {
        let (from, to) = self.valid_unix_s();
        homeward_wire::ForecastInfo {
            run: self.run_iso(),
            valid_from_ms: from * 1000,
            valid_to_ms: to * 1000,
            source: self.source.clone(),
        }
    }

    /// Unix seconds the dataset covers (first and last forecast hour).
    pub fn valid_unix_s(&self) -> (i64, i64) {
        let hours = self.gfs.forecast_hours();
        let first = hours.iter().copied().fold(f64::INFINITY, f64::min);
        let last = hours.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let run = self.gfs.run_unix_s();
        (run + (first * 3600.0) as i64, run + (last * 3600.0) as i64)
    }

    /// The model run time, ISO 8601 (Tawhiri's `dataset`).
    pub fn run_iso(&self) -> String {
        crate::window::iso(self.gfs.run_unix_s())
    }

    /// A view of the dataset whose time 0 is `launch_unix_s`; `None` when the launch is
    /// outside the dataset (with [`MARGIN_H`] either side).
    pub fn from_launch(&self, launch_unix_s: i64) -> Option<FromLaunch> {
        let (first, last) = self.valid_unix_s();
        let margin = (MARGIN_H * 3600.0) as i64;
        (first - margin..=last + margin)
            .contains(&launch_unix_s)
            .then(|| FromLaunch {
                gfs: self.gfs.clone(),
                offset_s: (launch_unix_s - self.gfs.run_unix_s()) as f64,
            })
    }
}

/// The dataset with time counted from a launch.
pub struct FromLaunch {
    gfs: Arc<GfsWind>,
    offset_s: f64,
}

impl WindField for FromLaunch {
    fn wind_at(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind {
        self.gfs
            .wind_at(t_s + self.offset_s, lat_deg, lon_deg, alt_m)
    }
}
