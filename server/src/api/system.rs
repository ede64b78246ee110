//! Server-wide endpoints: console configuration, link health, token rotation.

use axum::extract::State;
use homeward_planner::sim::stability::default_ceiling_m;
use homeward_wire::{ConsoleConfig, LinkHealth};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::extract::Json;
use super::state::Wind;
use super::{ApiError, AppState};
use crate::auth::Token;
use crate::links::health::Health;

pub fn reads() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(config))
        .routes(routes!(links))
}

pub fn writes() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(rotate_token))
}

/// What the console needs to know about this server
#[utoipa::path(get, path = "/config", tag = "system",
    responses((status = 200, description = "Tile source and the like", body = ConsoleConfig)))]
async fn config(
    State(console): State<ConsoleConfig>,
    State(Wind(forecast)): State<Wind>,
) -> Json<ConsoleConfig> {
    // Computed once per process (serve starts it), off the async threads.
    let ceiling = tokio::task::spawn_blocking(default_ceiling_m).await;
    Json(ConsoleConfig {
        forecast: forecast.current().map(|ds| ds.info()),
        stability_ceiling_m: ceiling.ok().and_then(|c| c.ok().flatten()),
        ..console
    })
}

/// Health of every serial link
#[utoipa::path(get, path = "/links", tag = "system",
    responses((status = 200, description = "One entry per link", body = Vec<LinkHealth>)))]
async fn links(State(health): State<Health>) -> Json<Vec<LinkHealth>> {
    Json(health.all())
}

#[derive(serde::Serialize, utoipa::ToSchema)]
struct NewToken {
    token: String,
}

/// Issue a new access token; the one used for this request stops working
#[utoipa::path(post, path = "/token/rotate", tag = "system",
    responses((status = 200, description = "The new token", body = NewToken)))]
async fn rotate_token(State(token): State<Token>) -> Result<Json<NewToken>, ApiError> {
    Ok(Json(NewToken {
        token: token.rotate()?,
    }))
}
