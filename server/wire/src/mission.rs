//! Mission upload: a plan to the autopilot whole — its parameters (PARAM_SET), its target
//! (the home) and its waypoints (the MAVLink mission protocol), each read back.

use serde::{Deserialize, Serialize};

/// One mission waypoint, as the planner outputs it and the firmware stores it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Waypoint {
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Altitude above mean sea level at which the waypoint becomes active.
    pub alt_m: f64,
}

/// Body of `POST /api/flights/{id}/mission`.
///
/// The hand-over between plan and firmware: the last waypoint is where the firmware's
/// final approach begins (the planner's final-approach aim, upwind of the target by the
/// spiral's drift, at FINAL_AGL_M above the target); `target` is where it should end, set as
/// the vehicle's home, from whose altitude FINAL_AGL_M counts and to which it flies without
/// a mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct MissionRequest {
    pub waypoints: Vec<Waypoint>,
    /// The landing target, `alt_m` its ground altitude; absent: the vehicle's home stays.
    #[serde(default)]
    pub target: Option<Waypoint>,
    /// Firmware parameters the plan depends on, by their MAVLink names.
    #[serde(default)]
    pub params: Vec<ParamSetting>,
    /// Where the plan has the payload released (burst or cut-down), m: the upload checks the
    /// vehicle's CUT_ALT_M is not below it.
    #[serde(default)]
    pub release_alt_m: Option<f64>,
}

/// One firmware parameter by its MAVLink name (`DEPLOY_ALT_M`, `CAPTURE_M`, …).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ParamSetting {
    pub name: String,
    pub value: f64,
}

/// One parameter as sent and as the vehicle read it back (PARAM_REQUEST_READ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ParamReadBack {
    pub name: String,
    pub sent: f64,
    /// Absent when the vehicle never answered.
    pub read_back: Option<f64>,
    /// The read-back value is the sent one at the precision MAVLink carries (f32).
    pub matches: bool,
}

/// Result of a mission upload: what was sent, what the autopilot returned on read-back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct MissionResult {
    pub ok: bool,
    /// Frames sent in all, retries included.
    pub frames_sent: u32,
    pub retries: u32,
    /// The mission as read back from the autopilot.
    pub read_back: Vec<Waypoint>,
    /// Each parameter sent, with its read-back.
    #[serde(default)]
    pub params: Vec<ParamReadBack>,
    /// The target set as the vehicle's home (acknowledged), if one was sent.
    #[serde(default)]
    pub target: Option<Waypoint>,
    pub message: String,
}
