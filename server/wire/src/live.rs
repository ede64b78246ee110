//! Messages pushed over the live WebSocket (`GET /api/live`).

use serde::{Deserialize, Serialize};

use crate::{Fix, FlightEvent, GeoPoint, JobKind, JobState, Phase, ReplayState, Source};

/// A message pushed to every console over `GET /api/live` (WebSocket, JSON text frames),
/// tagged by `"type"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum LiveMessage {
    /// A new fix was stored for `flight_id`; `source` is the link it came from.
    Fix {
        flight_id: i64,
        source: Source,
        fix: Fix,
    },
    /// The autopilot's latest reported state.
    Status {
        flight_id: i64,
        status: AutopilotStatus,
    },
    /// A freshly recomputed live prediction.
    Prediction {
        flight_id: i64,
        prediction: LivePrediction,
    },
    /// Health of one link, sent when it changes and at least every few seconds.
    Link { health: LinkHealth },
    /// A new flight event.
    Event { event: FlightEvent },
    /// Progress of a background job (simulation, Monte Carlo, mission upload).
    Job { job: JobProgress },
    /// A replay's position and speed; `state` is `running`, `paused`, `done` or `cancelled`.
    Replay { state: String, replay: ReplayState },
}

/// The autopilot's state as decoded from its MAVLink telemetry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct AutopilotStatus {
    pub time_ms: i64,
    /// Flight phase as the firmware reports it (PRELAUNCH, ASCENT, ..., LANDED).
    #[cfg_attr(feature = "openapi", schema(value_type = String, example = "ASCENT"))]
    pub phase: Phase,
    /// Steering servo command, µs.
    pub servo_us: Option<u16>,
    /// Index of the active mission item.
    pub mission_current: Option<u16>,
    /// Error counters the firmware reports (bad GPS checksums, stale fixes, ...).
    pub error_counts: Vec<(String, u32)>,
    /// The vehicle's own wind estimate from its GPS ground velocity, m/s toward east and
    /// north (none until its first fit).
    #[serde(default)]
    pub wind_east_mps: Option<f64>,
    #[serde(default)]
    pub wind_north_mps: Option<f64>,
}

/// What the planner says now, from the live state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct LivePrediction {
    pub computed_at_ms: i64,
    /// Predicted burst point (during ascent).
    pub burst: Option<GeoPoint>,
    /// Predicted landing with the planned descent.
    pub landing: Option<GeoPoint>,
    /// Where it would land if released (or cut down) right now.
    pub landing_if_released_now: Option<GeoPoint>,
    /// Descent rate normalised to sea-level density, m/s (positive down): a fouled canopy
    /// shows as a rate far from the planned one.
    pub sea_level_descent_rate_mps: Option<f64>,
    /// Winds measured on the ascent so far, (alt_m, east_mps, north_mps) per bin.
    pub measured_winds: Vec<(f64, f64, f64)>,
    /// Guided reachable region from the current position, GeoJSON FeatureCollection.
    pub reachable_region: Option<serde_json::Value>,
    /// With an uploaded target and a reachable region: whether the target is still inside it.
    #[serde(default)]
    pub target_reachable: Option<bool>,
    /// When the target is out of reach: the point of the reachable region nearest to it, the
    /// best landing left.
    #[serde(default)]
    pub best_landing: Option<GeoPoint>,
}

/// Health of one serial link.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct LinkHealth {
    /// `tracker`, `autopilot`, `aprs-kiss`, `aprs-is`, `ukhas`, `chase`, ... (one per kind).
    pub link: String,
    pub device: String,
    pub connected: bool,
    /// Arrival time of the last byte, Unix ms.
    pub last_rx_ms: Option<i64>,
    /// Records (lines or frames) received.
    pub records: u64,
    /// Records with a bad checksum or CRC.
    pub bad_checksum: u64,
    /// Garbage: not a sentence or frame at all.
    pub malformed: u64,
    /// Times the link was lost and reopened.
    pub reconnects: u64,
    /// Records that gave no fix although they should have (malformed, out of range), by
    /// reason: `bad_position`, `minutes_out_of_range`, `altitude_out_of_range`, ...
    #[serde(default)]
    pub rejected: std::collections::BTreeMap<String, u64>,
    /// Whether what this link receives reaches the flight store (issue 16 item 3); records
    /// the store refuses wait in a bounded spool (memory, then a side file) and are retried.
    #[serde(default)]
    pub store: StoreState,
    /// Records waiting in the spool to be stored: in memory and in its side file.
    #[serde(default)]
    pub spooled_records: u64,
    /// Bytes the spool's side file holds.
    #[serde(default)]
    pub spool_file_bytes: u64,
    /// Records lost because the spool was full too (or its file could not be written).
    #[serde(default)]
    pub dropped_records: u64,
    /// Why the store last refused a batch, while it does.
    #[serde(default)]
    pub store_error: Option<String>,
}

/// Whether a link's records reach the flight store; records the store refuses are never
/// dropped unsaid.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum StoreState {
    /// Every record is stored.
    #[default]
    Ok,
    /// The store refuses writes (a full disk, a failed file): records wait in the spool.
    Spooling,
    /// The spool is full too: records are being lost (`dropped_records` says how many).
    Dropping,
}

impl StoreState {
    pub fn as_str(self) -> &'static str {
        match self {
            StoreState::Ok => "ok",
            StoreState::Spooling => "spooling",
            StoreState::Dropping => "dropping",
        }
    }
}

/// Progress of a background job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct JobProgress {
    pub job_id: i64,
    pub kind: JobKind,
    pub state: JobState,
    /// Fraction done, 0..=1.
    pub progress: f64,
    pub message: String,
    /// The job's result once `done` (GeoJSON or JSON summary).
    pub result: Option<serde_json::Value>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn live_fix_message_is_tagged_by_type() {
        let msg = LiveMessage::Fix {
            flight_id: 3,
            source: Source::Tracker,
            fix: Fix {
                time_ms: 1_700_000_000_000,
                lat_deg: 39.5,
                lon_deg: -104.1,
                alt_m: Some(1600.0),
                course_deg: None,
                speed_mps: Some(4.0),
            },
        };
        let json = serde_json::to_value(&msg).unwrap();
        assert_eq!(json["type"], "fix");
        assert_eq!(json["source"], "tracker");
        assert_eq!(json["fix"]["alt_m"], 1600.0);
        let back: LiveMessage = serde_json::from_value(json).unwrap();
        assert_eq!(back, msg);
    }
}
