//! `POST /api/flights/{id}/replay`: play, pause, seek or stop the replay of a stored flight
//! (body: [`ReplayControl`]); answers with the replay's [`ReplayState`].

use axum::extract::{Path, State};
use axum::routing::post;
use axum::{Extension, Json, Router};
use axum_extra::extract::WithRejection;
use homeward_wire::{ReplayControl, ReplayState};
use serde::Deserialize;

use super::{ApiError, AppState};
use crate::replay::{ReplayError, Replays};

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/flights/{id}/replay", post(control))
        .layer(Extension(Replays::default()))
}

/// [`ReplayControl`] as it arrives. serde reports errors inside an internally tagged enum
/// without the field's name, so the body is read as a flat struct first and checked here.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControlBody {
    action: String,
    speed: Option<f64>,
    position_ms: Option<i64>,
}

impl TryFrom<ControlBody> for ReplayControl {
    type Error = ApiError;

    fn try_from(b: ControlBody) -> Result<Self, ApiError> {
        let missing =
            |field: &str| ApiError::bad_request(format!("{field} is required for {}", b.action));
        Ok(match b.action.as_str() {
            "play" => ReplayControl::Play {
                speed: b.speed.ok_or_else(|| missing("speed"))?,
            },
            "pause" => ReplayControl::Pause,
            "seek" => ReplayControl::Seek {
                position_ms: b.position_ms.ok_or_else(|| missing("position_ms"))?,
            },
            "stop" => ReplayControl::Stop,
            other => {
                return Err(ApiError::bad_request(format!(
                    "action {other:?} is not one of play, pause, seek, stop"
                )))
            }
        })
    }
}

async fn control(
    State(state): State<AppState>,
    Extension(replays): Extension<Replays>,
    WithRejection(Path(id), _): WithRejection<Path<i64>, ApiError>,
    WithRejection(Json(body), _): WithRejection<Json<ControlBody>, ApiError>,
) -> Result<Json<ReplayState>, ApiError> {
    let control = ReplayControl::try_from(body)?;
    if !state.store.flight_exists(id).await? {
        return Err(ApiError::not_found(format!("flight {id} does not exist")));
    }
    replays
        .control(&state.store, &state.hub, id, control)
        .await
        .map(Json)
        .map_err(|e| match e {
            ReplayError::BadSpeed(_) | ReplayError::BadPosition { .. } => {
                ApiError::bad_request(e.to_string())
            }
            ReplayError::NoRecords(_) | ReplayError::NotRunning(_) => {
                ApiError::conflict(e.to_string())
            }
            ReplayError::Store(e) => e.into(),
        })
}
