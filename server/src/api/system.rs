//! Server-wide endpoints: console configuration, link health, token rotation.

use axum::extract::State;
use axum::routing::{get, post};
use axum::{Json, Router};
use homeward_wire::{ConsoleConfig, LinkHealth};

use super::{ApiError, AppState};

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/config", get(config))
        .route("/links", get(links))
        .route("/token/rotate", post(rotate_token))
}

async fn config(State(state): State<AppState>) -> Json<ConsoleConfig> {
    Json(state.console.clone())
}

async fn links(State(state): State<AppState>) -> Json<Vec<LinkHealth>> {
    Json(state.health.all())
}

#[derive(serde::Serialize)]
struct NewToken {
    token: String,
}

/// Issues a new token; the one used for this request stops working.
async fn rotate_token(State(state): State<AppState>) -> Result<Json<NewToken>, ApiError> {
    Ok(Json(NewToken {
        token: state.token.rotate()?,
    }))
}
