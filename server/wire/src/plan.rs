//! Planning requests: a scenario (the planner's TOML format, `planner/scenarios/example.toml`)
//! and, when its wind comes from a file, that file's text.

use serde::{Deserialize, Serialize};

/// Body of `POST /api/predict` and `POST /api/plan`. The answer is a GeoJSON
/// FeatureCollection (trajectory by stage, burst, deployment, landing; for a plan also the
/// regions, corridors, waypoints and guided path).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct PlanRequest {
    pub scenario_toml: String,
    /// Text of the wind file the scenario names (table, Wyoming sounding, CSV or NMEA log).
    /// A `gfs` scenario uses the server's dataset (`--wind`) instead.
    #[serde(default)]
    pub wind_file: Option<String>,
    /// Keep the plan with this flight.
    #[serde(default)]
    pub flight_id: Option<i64>,
}

/// Body of `POST /api/jobs/window`: one scenario planned at every launch time of a window
/// on the server's forecast.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct WindowRequest {
    /// The scenario (its `[wind]` table is replaced by the server's forecast).
    pub scenario_toml: String,
    /// First launch time, RFC 3339.
    pub from: String,
    /// Last launch time, RFC 3339 (inclusive).
    pub to: String,
    /// Seconds between launch times (60..=86400).
    #[serde(default = "default_window_step_s")]
    pub step_s: i64,
}

fn default_window_step_s() -> i64 {
    3600
}

/// A point of a window entry's flight; `t_s` counts from its own launch (none for a point
/// that is a place, not a moment of the flight).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct WindowPoint {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_m: f64,
    pub t_s: Option<f64>,
}

/// One launch time of a window (also `homeward window --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct WindowLaunch {
    /// RFC 3339 UTC.
    pub launch_time: String,
    pub launch_unix_s: i64,
    /// The final-approach aim is inside the robust landing region.
    pub reachable: bool,
    /// How far inside that region the aim is, m (negative: out of it by at least that).
    pub margin_m: Option<f64>,
    pub burst: Option<WindowPoint>,
    pub deployment: Option<WindowPoint>,
    /// Miss of the nominal guided plan, m (reachable hours).
    pub guided_miss_m: Option<f64>,
    /// Out of reach: the reachable point nearest the aim.
    pub nearest_reachable: Option<WindowPoint>,
    /// Why the hour has no plan.
    pub error: Option<String>,
}

/// Result of a window job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct WindowResult {
    pub forecast: crate::ForecastInfo,
    pub entries: Vec<WindowLaunch>,
}
