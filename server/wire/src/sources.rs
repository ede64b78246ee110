//! The sources of one flight: several payloads on one balloon (each its own track), the
//! chase car, cross-checked against the flight's primary source.

use serde::{Deserialize, Serialize};

use crate::{Fix, Source};

/// Body of `GET /api/flights/{id}/sources`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct FlightSources {
    pub flight_id: i64,
    /// The source the others are checked against: the one asked for (`?primary=`), else the
    /// tracker or payload with the most fixes.
    pub primary: Option<Source>,
    pub sources: Vec<SourceSummary>,
}

/// One source of a flight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct SourceSummary {
    /// `tracker`, an APRS callsign, a UKHAS payload, a radiosonde serial, `chase`...
    pub source: Source,
    pub fixes: i64,
    /// The newest fix.
    pub last: Fix,
    /// Distance from the newest fix to the primary's fix nearest in time, m (None for the
    /// primary itself): two trackers on one balloon should agree.
    pub distance_to_primary_m: Option<f64>,
    /// Time between those two fixes, ms.
    pub time_apart_ms: Option<i64>,
}

/// The fix of `track` (in time order) nearest in time to `time_ms`: what another source's
/// newest fix is compared with (`SourceSummary::distance_to_primary_m`, the console's
/// distances alike), as two trackers' newest fixes may be minutes apart.
pub fn nearest_in_time(track: &[Fix], time_ms: i64) -> Option<&Fix> {
    let i = track.partition_point(|f| f.time_ms < time_ms);
    [i.checked_sub(1), Some(i)]
        .into_iter()
        .flatten()
        .filter_map(|i| track.get(i))
        .min_by_key(|f| (f.time_ms - time_ms).abs())
}
