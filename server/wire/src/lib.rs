//! Wire types of the Homeward HTTP and WebSocket API.
//!
//! The server serialises these and the wasm console deserialises them, so the two
//! can never disagree on a field name or unit. SI units throughout; times are Unix
//! milliseconds (UTC) so that JavaScript can use them directly. Geographic results
//! (regions, predicted tracks, waypoints) travel as GeoJSON `FeatureCollection`s, carried
//! here as `serde_json::Value` so that the planner's GeoJSON passes through unchanged.

mod flights;
mod import;
mod kinds;
mod live;
mod mission;
mod plan;
mod replay;
mod sources;

pub use flights::*;
pub use import::*;
pub use kinds::*;
pub use live::*;
pub use mission::*;
pub use plan::*;
pub use replay::*;
pub use sources::*;

use serde::{Deserialize, Serialize};

/// JSON body of every error response: what went wrong, naming the bad field where there is one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ApiError {
    pub status: u16,
    pub message: String,
}

/// A point on the map with an optional altitude and time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct GeoPoint {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_m: Option<f64>,
    pub time_ms: Option<i64>,
}

/// Body of `GET /api/config`: what the console needs to know about this server.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ConsoleConfig {
    /// Leaflet tile URL template (`https://.../{z}/{x}/{y}.png`) from the server config.
    pub tile_url: Option<String>,
    /// True when the server has an MBTiles file and serves it at `/tiles/{z}/{x}/{y}`.
    pub offline_tiles: bool,
    /// Attribution text for the configured tiles.
    pub tile_attribution: Option<String>,
    /// The forecast the server plans with, when it has one.
    #[serde(default)]
    pub forecast: Option<ForecastInfo>,
    /// A wind the server offers as the planning panel's default source (the demo flight's
    /// forecast, when it flies one).
    #[serde(default)]
    pub default_wind: Option<WindOffer>,
    /// The flight the server's demo flies (its wind is `default_wind`): the planning panel
    /// opens on it, so the console plans what the demo flies.
    #[serde(default)]
    pub default_plan: Option<PlanDefaults>,
    /// The default airframe's stability ceiling, m MSL (the planner's `sim::stability`):
    /// the console's planner is built without the 6-DOF model, so it takes this figure.
    #[serde(default)]
    pub stability_ceiling_m: Option<f64>,
}

/// A flight's planning inputs, SI units, as a planner scenario gives them (flat: the console
/// reads it without the scenario parser).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct PlanDefaults {
    pub launch_lat_deg: f64,
    pub launch_lon_deg: f64,
    pub launch_alt_m: f64,
    pub ascent_rate_mps: f64,
    pub burst_alt_m: f64,
    /// The cut-down altitude, when the flight is cut down before the burst.
    pub cut_alt_m: Option<f64>,
    /// The packed payload's free fall: mass, drag coefficient, reference area.
    pub mass_kg: f64,
    pub drag_coefficient: f64,
    pub area_m2: f64,
    /// The parafoil's airframe (a shipped name).
    pub airframe: String,
    /// Fixed deployment altitude; none: automatic.
    pub deploy_alt_m: Option<f64>,
    pub capture_radius_m: f64,
    pub final_approach_agl_m: f64,
    pub target_lat_deg: f64,
    pub target_lon_deg: f64,
    pub target_alt_m: f64,
    /// The robust regions' error bounds.
    pub wind_speed_error_mps: f64,
    pub wind_direction_error_deg: f64,
    pub start_error_m: f64,
    pub airspeed_shortfall_mps: f64,
    pub margin_m: f64,
}

/// A wind source the console can plan with: its text in a planner wind format, and what it is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct WindOffer {
    /// Shown beside the wind source, e.g. "the demo flight's forecast (server)".
    pub label: String,
    /// The planner wind format of `text`: `table`, `wyoming`, `csv` or `nmea`.
    pub format: String,
    pub text: String,
}

/// Which GFS run the server uses and the times it covers.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ForecastInfo {
    /// Model run (reference) time, ISO 8601 UTC.
    pub run: String,
    /// First and last valid time, Unix ms.
    pub valid_from_ms: i64,
    pub valid_to_ms: i64,
    /// Where it was read: the `--wind` file or the fetched run's folder.
    pub source: String,
}
