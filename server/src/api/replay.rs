//! `POST /api/flights/{id}/replay`: play, pause, seek or stop the replay of a stored flight
//! (body: [`ReplayControl`]); answers with the replay's [`ReplayState`].

use axum::extract::State;
use homeward_wire::{ReplayControl, ReplayState};
use serde::Deserialize;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::extract::{Json, Path};
use super::responses::{FlightId, NoFlight};
use super::{ApiError, AppState};
use crate::live::Hub;
use crate::replay::{ReplayError, Replays};
use crate::store::Store;

pub fn writes() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(control))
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

/// Play, pause, seek or stop the replay of a stored flight on the live stream
#[utoipa::path(post, path = "/flights/{id}/replay", tag = "replay", request_body = ReplayControl,
    params(FlightId),
    responses((status = 200, description = "The replay now", body = ReplayState),
              (status = 400, description = "Bad action, speed or position", body = homeward_wire::ApiError),
              NoFlight,
              (status = 409, description = "Nothing to replay, or no replay running", body = homeward_wire::ApiError)))]
async fn control(
    State(store): State<Store>,
    State(hub): State<Hub>,
    State(replays): State<Replays>,
    Path(id): Path<i64>,
    Json(body): Json<ControlBody>,
) -> Result<Json<ReplayState>, ApiError> {
    let control = ReplayControl::try_from(body)?;
    super::flights::require_flight(&store, id).await?;
    replays
        .control(&store, &hub, id, control)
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
