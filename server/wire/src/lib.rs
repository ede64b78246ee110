//! Wire types of the Homeward HTTP and WebSocket API.
//!
//! The server serialises these and the wasm console deserialises them, so the two
//! can never disagree on a field name or unit. SI units throughout; times are Unix
//! milliseconds (UTC) so that JavaScript can use them directly.

use serde::{Deserialize, Serialize};

/// One decoded position report from a link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
pub struct Flight {
    pub id: i64,
    pub name: String,
    pub created_at_ms: i64,
    /// Number of stored fixes (all sources).
    pub fix_count: i64,
}

/// Body of `GET /api/flights/{id}/track`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Track {
    pub flight_id: i64,
    pub fixes: Vec<Fix>,
}

/// A message pushed to every console over `GET /api/live` (WebSocket, JSON text frames).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum LiveMessage {
    /// A new fix was stored for `flight_id`.
    Fix {
        flight_id: i64,
        source: String,
        fix: Fix,
    },
}

/// JSON body of every error response: what went wrong, naming the bad field where there is one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ApiError {
    pub status: u16,
    pub message: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn live_fix_message_is_tagged_by_type() {
        let msg = LiveMessage::Fix {
            flight_id: 3,
            source: "tracker".into(),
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
        assert_eq!(json["fix"]["alt_m"], 1600.0);
        let back: LiveMessage = serde_json::from_value(json).unwrap();
        assert_eq!(back, msg);
    }
}
