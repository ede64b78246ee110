//! The HTTP API and the console's static files, one router per concern. Each concern gives
//! its read-only routes (`reads`) and the routes that change something (`writes`); the token
//! check is a `route_layer` on the writes only.

mod access;
mod auth;
mod error;
mod exports;
mod extract;
mod flights;
mod imports;
mod jobs;
mod live;
mod mission;
pub mod openapi;
pub mod parse_errors;
mod plan;
pub mod read_gate;
mod replay;
mod responses;
mod sources;
pub mod state;
mod system;
mod tawhiri;
mod tiles;
mod track_cache;
mod window;

use std::sync::Arc;

use axum::Router;
use utoipa::OpenApi;
use utoipa_axum::router::OpenApiRouter;

pub use access::AllowedHosts;
pub use error::ApiError;
pub(crate) use mission::send as send_mission;
pub use state::{AppState, Primary};

use crate::auth::Token;

/// Every `/api` route with its documentation, token check included, before the state is
/// given.
fn api(token: Token, reads: read_gate::ReadGate) -> OpenApiRouter<AppState> {
    let writes = [
        flights::writes(),
        imports::writes(),
        mission::writes(),
        jobs::writes(),
        plan::writes(),
        replay::writes(),
        system::writes(),
        window::writes(),
    ]
    .into_iter()
    .fold(OpenApiRouter::new(), OpenApiRouter::merge)
    .route_layer(axum::middleware::from_fn_with_state(
        token,
        auth::require_token,
    ));
    // What reads the flight store waits its turn at the read connections.
    let store_reads = [flights::reads(), exports::reads(), sources::reads()]
        .into_iter()
        .fold(OpenApiRouter::new(), OpenApiRouter::merge)
        .route_layer(axum::middleware::from_fn_with_state(
            reads,
            read_gate::admit,
        ));
    [
        openapi::read_turns(store_reads),
        live::reads(),
        jobs::reads(),
        plan::reads(),
        tawhiri::reads(),
        openapi::reads(),
        system::reads(),
        openapi::token_required(writes),
    ]
    .into_iter()
    .fold(OpenApiRouter::new(), OpenApiRouter::merge)
    .fallback(error::not_found)
}

/// The whole app: `/api` (its OpenAPI document generated from the same routers), the
/// offline tiles and the console's static files.
pub fn router(mut state: AppState, console: &crate::console::Console) -> Router {
    let (api, doc) = OpenApiRouter::with_openapi(openapi::ApiDoc::openapi())
        .nest("/api", api(state.token.clone(), state.reads.clone()))
        .split_for_parts();
    state.document = openapi::Document(Arc::new(doc));
    let host_check = axum::middleware::from_fn_with_state(state.clone(), access::check_host);
    Router::new()
        .merge(api)
        .merge(tiles::reads())
        .with_state(state)
        .fallback_service(console.service())
        .layer(host_check)
        .layer(axum::middleware::from_fn(error::one_error_shape))
}
