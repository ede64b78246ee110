//! Flights: list, create, rename, hide; their tracks and events.

use axum::extract::{Path, Query, State};
use axum::http::StatusCode;
use axum::routing::get;
use axum::{Json, Router};
use axum_extra::extract::WithRejection;
use homeward_wire::{Flight, FlightEvent, Track};

use super::{ApiError, AppState};
use crate::store::{now_ms, FlightPatch, NewFlight, TrackQuery};

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/flights", get(list).post(create))
        .route("/flights/{id}", get(one).patch(update).delete(delete))
        .route("/flights/{id}/track", get(track))
        .route("/flights/{id}/events", get(events))
}

type JsonBody<T> = WithRejection<Json<T>, ApiError>;
type FlightId = WithRejection<Path<i64>, ApiError>;

async fn list(State(state): State<AppState>) -> Result<Json<Vec<Flight>>, ApiError> {
    Ok(Json(state.store.flights().await?))
}

async fn one(
    State(state): State<AppState>,
    WithRejection(Path(id), _): FlightId,
) -> Result<Json<Flight>, ApiError> {
    state
        .store
        .flight(id)
        .await?
        .map(Json)
        .ok_or_else(|| no_flight(id))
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

/// Creates a flight and makes it the one new data goes to.
async fn create(
    State(state): State<AppState>,
    WithRejection(Json(f), _): JsonBody<NewFlight>,
) -> Result<(StatusCode, Json<Flight>), ApiError> {
    if f.name.trim().is_empty() {
        return Err(ApiError::bad_request("name must not be empty"));
    }
    validate_launch(f.launch_lat_deg, f.launch_lon_deg)?;
    let id = state.store.create_flight(&f, now_ms()).await?;
    state.flight.set(Some(id)).await;
    let flight = state.store.flight(id).await?.ok_or_else(|| no_flight(id))?;
    Ok((StatusCode::CREATED, Json(flight)))
}

async fn update(
    State(state): State<AppState>,
    WithRejection(Path(id), _): FlightId,
    WithRejection(Json(p), _): JsonBody<FlightPatch>,
) -> Result<Json<Flight>, ApiError> {
    if p.name.as_deref().is_some_and(|n| n.trim().is_empty()) {
        return Err(ApiError::bad_request("name must not be empty"));
    }
    validate_launch(p.launch_lat_deg, p.launch_lon_deg)?;
    if !state.store.update_flight(id, &p).await? {
        return Err(no_flight(id));
    }
    state
        .store
        .flight(id)
        .await?
        .map(Json)
        .ok_or_else(|| no_flight(id))
}

/// Hides the flight; its records stay in the store.
async fn delete(
    State(state): State<AppState>,
    WithRejection(Path(id), _): FlightId,
) -> Result<StatusCode, ApiError> {
    if !state.store.delete_flight(id).await? {
        return Err(no_flight(id));
    }
    if state.flight.get().await == Some(id) {
        state.flight.set(None).await;
    }
    Ok(StatusCode::NO_CONTENT)
}

async fn track(
    State(state): State<AppState>,
    WithRejection(Path(id), _): FlightId,
    WithRejection(Query(q), _): WithRejection<Query<TrackQuery>, ApiError>,
) -> Result<Json<Track>, ApiError> {
    if let Some(s) = q
        .source
        .as_deref()
        .filter(|s| !matches!(*s, "tracker" | "autopilot"))
    {
        return Err(ApiError::bad_request(format!(
            "source {s:?} is not one of tracker, autopilot"
        )));
    }
    if q.max_points == Some(0) {
        return Err(ApiError::bad_request("max_points must be at least 1"));
    }
    if !state.store.flight_exists(id).await? {
        return Err(no_flight(id));
    }
    Ok(Json(Track {
        flight_id: id,
        fixes: state.store.track(id, &q).await?,
    }))
}

async fn events(
    State(state): State<AppState>,
    WithRejection(Path(id), _): FlightId,
) -> Result<Json<Vec<FlightEvent>>, ApiError> {
    if !state.store.flight_exists(id).await? {
        return Err(no_flight(id));
    }
    Ok(Json(state.store.events(id).await?))
}

fn no_flight(id: i64) -> ApiError {
    ApiError::not_found(format!("flight {id} does not exist"))
}
