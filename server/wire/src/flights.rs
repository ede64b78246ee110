//! Flights, their tracks and their events.

use serde::{Deserialize, Serialize};

/// One decoded position report from a link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Fix {
    /// Time of the fix as reported by the receiver, Unix ms UTC.
    pub time_ms: i64,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Altitude above mean sea level; absent when the sentence carried none.
    pub alt_m: Option<f64>,
    /// Course over ground, degrees clockwise from true north.
    pub course_deg: Option<f64>,
    /// Speed over ground.
    pub speed_mps: Option<f64>,
}

/// A flight as listed by `GET /api/flights`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Flight {
    pub id: i64,
    pub name: String,
    pub created_at_ms: i64,
    /// Number of stored fixes (all sources).
    pub fix_count: i64,
    /// Arrival time of the flight's newest raw record, Unix ms: recent means live.
    #[serde(default)]
    pub last_record_ms: Option<i64>,
    /// The target of the flight's last accepted mission upload (`alt_m` its ground).
    #[serde(default)]
    pub target: Option<crate::Waypoint>,
    /// Where and when it landed: the autopilot's last fix when it declared LANDED, at the time
    /// it did.
    #[serde(default)]
    pub landing: Option<crate::GeoPoint>,
    /// Landing to target over the ground, m, once both are known.
    #[serde(default)]
    pub miss_m: Option<f64>,
}

/// Body of `GET /api/flights/{id}/track`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Track {
    pub flight_id: i64,
    pub fixes: Vec<Fix>,
}

/// Something that happened during a flight: a phase change, a link gap, a mission
/// upload attempt. `kind` is a stable machine-readable word, `message` is for people.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct FlightEvent {
    pub id: i64,
    pub flight_id: i64,
    pub time_ms: i64,
    pub kind: String,
    pub message: String,
}
