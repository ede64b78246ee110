//! `GET /api/flights` and `GET /api/flights/{id}/track`.

use axum::extract::{Path, Query, State};
use axum::routing::get;
use axum::{Json, Router};
use homeward_wire::{Flight, Track};
use serde::Deserialize;

use super::{ApiError, AppState};

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/flights", get(list))
        .route("/flights/{id}/track", get(track))
}

async fn list(State(state): State<AppState>) -> Result<Json<Vec<Flight>>, ApiError> {
    Ok(Json(state.store.flights().await?))
}

#[derive(Deserialize)]
struct TrackQuery {
    /// Which link's fixes: `tracker` (default) or `autopilot`.
    source: Option<String>,
}

async fn track(
    State(state): State<AppState>,
    Path(id): Path<i64>,
    Query(q): Query<TrackQuery>,
) -> Result<Json<Track>, ApiError> {
    if !state.store.flight_exists(id).await? {
        return Err(ApiError::not_found(format!("flight {id} does not exist")));
    }
    let source = q.source.as_deref().unwrap_or(crate::links::tracker::LINK);
    Ok(Json(Track {
        flight_id: id,
        fixes: state.store.track(id, source).await?,
    }))
}
