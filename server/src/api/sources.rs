//! A flight's sources cross-checked: several payloads on one balloon, the chase car.

use axum::extract::State;
use homeward_planner::geo::ground_distance_m;
use homeward_wire::{nearest_in_time, Fix, FlightSources, Source, SourceSummary};
use serde::Deserialize;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::extract::{Json, Path, Query};
use super::responses::{FlightId, NoFlight};
use super::{ApiError, AppState, Primary};
use crate::store::{Store, TrackQuery};

pub fn reads() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(sources))
}

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
struct SourcesQuery {
    /// The source to cross-check the others against, its name in any case [default: the
    /// server's primary (`--primary`) when the flight has it, else the tracker or payload with most fixes].
    #[param(inline)]
    primary: Option<Source>,
}

/// The flight's own spelling of a source asked for by name in any case (callsigns are
/// case-insensitive: `w3eax-11` is `W3EAX-11`), when it is one of `sources`.
fn spelled<'a>(sources: impl IntoIterator<Item = &'a Source>, asked: &Source) -> Option<Source> {
    sources
        .into_iter()
        .find(|s| s.as_str().eq_ignore_ascii_case(asked.as_str()))
        .cloned()
}

/// A source a track or an export may be asked for, as the flight spells it: a link's own
/// (`tracker`, `autopilot`, `chase`, with or without fixes yet) or any payload the flight
/// has fixes from, its name in any case.
pub(super) async fn check_source(
    store: &Store,
    id: i64,
    source: &Source,
) -> Result<Source, ApiError> {
    if !source.is_payload() {
        return Ok(source.clone());
    }
    let sources = store.sources(id).await?;
    if let Some(s) = spelled(sources.iter().map(|(s, _)| s), source) {
        return Ok(s);
    }
    let payloads: Vec<&str> = sources
        .iter()
        .filter(|(s, _)| s.is_payload())
        .map(|(s, _)| s.as_str())
        .collect();
    let heard = if payloads.is_empty() {
        "it has none".to_string()
    } else {
        payloads.join(", ")
    };
    Err(ApiError::bad_request(format!(
        "source \"{source}\" is not tracker, autopilot, chase or a payload of flight {id} ({heard})"
    )))
}

/// The flight's sources (payloads, chase car), each cross-checked against the primary
#[utoipa::path(get, path = "/flights/{id}/sources", tag = "flights",
    params(FlightId, SourcesQuery),
    responses((status = 200, description = "The sources", body = FlightSources),
              (status = 400, description = "Primary is not a source of the flight", body = homeward_wire::ApiError),
              NoFlight))]
async fn sources(
    State(store): State<Store>,
    State(Primary(configured)): State<Primary>,
    Path(id): Path<i64>,
    Query(q): Query<SourcesQuery>,
) -> Result<Json<FlightSources>, ApiError> {
    super::flights::require_flight(&store, id).await?;
    let mut tracks = Vec::new();
    for (source, _) in store.sources(id).await? {
        let query = TrackQuery {
            source: Some(source.clone()),
            ..Default::default()
        };
        tracks.push((source, store.track(id, &query).await?));
    }
    let heard = || tracks.iter().map(|(s, _)| s);
    let primary = match q.primary {
        Some(p) => Some(spelled(heard(), &p).ok_or_else(|| {
            ApiError::bad_request(format!("primary \"{p}\" is not a source of flight {id}"))
        })?),
        None => spelled(heard(), &configured),
    };
    Ok(Json(cross_check(id, primary, tracks)))
}

/// Each source's newest fix against the primary's fix nearest in time. By default the
/// primary is the source with most fixes among the tracker and the payloads (never the
/// chase car or the autopilot).
fn cross_check(
    flight_id: i64,
    primary: Option<Source>,
    tracks: Vec<(Source, Vec<Fix>)>,
) -> FlightSources {
    let primary = primary.or_else(|| {
        tracks
            .iter()
            .filter(|(s, _)| !matches!(s, Source::Chase | Source::Autopilot))
            .max_by_key(|(_, t)| t.len())
            .map(|(s, _)| s.clone())
    });
    let primary_track = tracks
        .iter()
        .find(|(s, _)| Some(s) == primary.as_ref())
        .map(|(_, t)| t.clone())
        .unwrap_or_default();
    let sources = tracks
        .into_iter()
        .filter_map(|(source, track)| {
            let last = track.last()?.clone();
            let other = (Some(&source) != primary.as_ref())
                .then(|| nearest_in_time(&primary_track, last.time_ms))
                .flatten();
            Some(SourceSummary {
                distance_to_primary_m: other
                    .map(|p| ground_distance_m(p.lat_deg, p.lon_deg, last.lat_deg, last.lon_deg)),
                time_apart_ms: other.map(|p| (p.time_ms - last.time_ms).abs()),
                fixes: track.len() as i64,
                source,
                last,
            })
        })
        .collect();
    FlightSources {
        flight_id,
        primary,
        sources,
    }
}
