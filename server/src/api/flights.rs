//! Flights: list, create, rename, hide; their tracks and events.

use axum::body::Bytes;
use axum::extract::State;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use homeward_wire::{Flight, FlightEvent, Track};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::extract::{Json, Path, Query};
use super::responses::{FlightId, NoFlight};
use super::track_cache::TrackCache;
use super::{ApiError, AppState};
use crate::links::CurrentFlight;
use crate::store::{now_ms, FlightPatch, NewFlight, Store, TrackQuery};

pub fn reads() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(list))
        .routes(routes!(one))
        .routes(routes!(track))
        .routes(routes!(events))
}

pub fn writes() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(create))
        .routes(routes!(update, delete))
}

/// List flights
#[utoipa::path(get, path = "/flights", tag = "flights",
    responses((status = 200, description = "Flights, oldest first", body = Vec<Flight>)))]
async fn list(State(store): State<Store>) -> Result<Json<Vec<Flight>>, ApiError> {
    Ok(Json(store.flights().await?))
}

/// One flight
#[utoipa::path(get, path = "/flights/{id}", tag = "flights", params(FlightId),
    responses((status = 200, description = "The flight", body = Flight),
              NoFlight))]
async fn one(State(store): State<Store>, Path(id): Path<i64>) -> Result<Json<Flight>, ApiError> {
    store
        .flight(id)
        .await?
        .map(Json)
        .ok_or_else(|| no_flight(id))
}

/// Longest flight name, in characters: a name is a label on a list, not a document.
pub const MAX_NAME_CHARS: usize = 200;

/// A flight name must say something and fit on a line.
pub(super) fn validate_name(name: &str) -> Result<(), ApiError> {
    if name.trim().is_empty() {
        return Err(ApiError::bad_request("name must not be empty"));
    }
    let chars = name.chars().count();
    if chars > MAX_NAME_CHARS {
        return Err(ApiError::bad_request(format!(
            "name is {chars} characters long; at most {MAX_NAME_CHARS}"
        )));
    }
    Ok(())
}

fn validate_launch(lat: Option<f64>, lon: Option<f64>) -> Result<(), ApiError> {
    if let Some(lat) = lat.filter(|l| !(-90.0..=90.0).contains(l)) {
        return Err(ApiError::bad_request(format!(
            "launch_lat_deg {lat} is outside -90..90"
        )));
    }
    if let Some(lon) = lon.filter(|l| !(-180.0..=180.0).contains(l)) {
        return Err(ApiError::bad_request(format!(
            "launch_lon_deg {lon} is outside -180..180"
        )));
    }
    Ok(())
}

/// Create a flight; new data goes to it
#[utoipa::path(post, path = "/flights", tag = "flights", request_body = NewFlight,
    responses((status = 201, description = "The new flight", body = Flight),
              (status = 400, description = "Empty or over-long name, launch site out of range", body = homeward_wire::ApiError),
              (status = 422, description = "Not a NewFlight (unknown or mistyped field)", body = homeward_wire::ApiError)))]
async fn create(
    State(store): State<Store>,
    State(current): State<CurrentFlight>,
    Json(f): Json<NewFlight>,
) -> Result<(StatusCode, Json<Flight>), ApiError> {
    validate_name(&f.name)?;
    validate_launch(f.launch_lat_deg, f.launch_lon_deg)?;
    let id = store.create_flight(&f, now_ms()).await?;
    current.set(Some(id)).await;
    let flight = store.flight(id).await?.ok_or_else(|| no_flight(id))?;
    Ok((StatusCode::CREATED, Json(flight)))
}

/// Rename a flight or set its launch site
#[utoipa::path(patch, path = "/flights/{id}", tag = "flights", request_body = FlightPatch,
    params(FlightId),
    responses((status = 200, description = "The changed flight", body = Flight),
              (status = 400, description = "Bad field", body = homeward_wire::ApiError),
              NoFlight))]
async fn update(
    State(store): State<Store>,
    Path(id): Path<i64>,
    Json(p): Json<FlightPatch>,
) -> Result<Json<Flight>, ApiError> {
    if let Some(name) = &p.name {
        validate_name(name)?;
    }
    validate_launch(p.launch_lat_deg, p.launch_lon_deg)?;
    if !store.update_flight(id, &p).await? {
        return Err(no_flight(id));
    }
    store
        .flight(id)
        .await?
        .map(Json)
        .ok_or_else(|| no_flight(id))
}

/// Hide a flight (its records stay in the store)
#[utoipa::path(delete, path = "/flights/{id}", tag = "flights",
    params(FlightId),
    responses((status = 204, description = "Hidden"),
              NoFlight))]
async fn delete(
    State(store): State<Store>,
    State(current): State<CurrentFlight>,
    Path(id): Path<i64>,
) -> Result<StatusCode, ApiError> {
    if !store.delete_flight(id).await? {
        return Err(no_flight(id));
    }
    if current.get().await == Some(id) {
        current.set(None).await;
    }
    Ok(StatusCode::NO_CONTENT)
}

/// The flight's fixes from one source, in time order
#[utoipa::path(get, path = "/flights/{id}/track", tag = "flights",
    params(FlightId, TrackQuery),
    responses((status = 200, description = "The fixes", body = Track),
              (status = 400, description = "Not a source of the flight, reversed time window or max_points 0", body = homeward_wire::ApiError),
              NoFlight))]
async fn track(
    State(store): State<Store>,
    State(tracks): State<TrackCache>,
    Path(id): Path<i64>,
    Query(mut q): Query<TrackQuery>,
) -> Result<Response, ApiError> {
    if let (Some(from), Some(to)) = (q.from_ms, q.to_ms) {
        if from > to {
            return Err(ApiError::bad_request(format!(
                "from_ms {from} is after to_ms {to}: the time window is reversed"
            )));
        }
    }
    if q.max_points == Some(0) {
        return Err(ApiError::bad_request("max_points must be at least 1"));
    }
    if let Some(s) = &q.source {
        q.source = Some(super::sources::check_source(&store, id, s).await?);
    }
    require_flight(&store, id).await?;
    let version = store.track_version(id, &q).await?;
    let body = tracks
        .body(id, &q, version, || async {
            let track = Track {
                flight_id: id,
                fixes: store.track_at(id, &q, version).await?,
            };
            serde_json::to_vec(&track)
                .map(Bytes::from)
                .map_err(|e| ApiError::from(anyhow::Error::new(e)))
        })
        .await?;
    Ok(([(header::CONTENT_TYPE, "application/json")], body).into_response())
}

/// The flight's events (phases, link gaps, mission attempts)
#[utoipa::path(get, path = "/flights/{id}/events", tag = "flights",
    params(FlightId),
    responses((status = 200, description = "Events in time order", body = Vec<FlightEvent>),
              NoFlight))]
async fn events(
    State(store): State<Store>,
    Path(id): Path<i64>,
) -> Result<Json<Vec<FlightEvent>>, ApiError> {
    require_flight(&store, id).await?;
    Ok(Json(store.events(id).await?))
}

/// The 404 of every `/flights/{id}/…` route.
pub(super) fn no_flight(id: i64) -> ApiError {
    ApiError::not_found(format!("flight {id} does not exist"))
}

/// Fails with that 404 unless the flight is in the store (and not hidden).
pub(super) async fn require_flight(store: &Store, id: i64) -> Result<(), ApiError> {
    if store.flight_exists(id).await? {
        Ok(())
    } else {
        Err(no_flight(id))
    }
}
