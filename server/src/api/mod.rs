//! The HTTP API and the console's static files, one router per concern.

mod error;
mod flights;
mod live;

use std::path::Path;

use axum::Router;
use tower_http::services::{ServeDir, ServeFile};

pub use error::ApiError;

use crate::live::Hub;
use crate::store::Store;

/// Everything a handler may need; cheap to clone.
#[derive(Clone)]
pub struct AppState {
    pub store: Store,
    pub hub: Hub,
}

pub fn router(state: AppState, static_dir: &Path) -> Router {
    let console = ServeDir::new(static_dir).fallback(ServeFile::new(static_dir.join("index.html")));
    Router::new()
        .nest(
            "/api",
            flights::router()
                .merge(live::router())
                .fallback(error::not_found),
        )
        .with_state(state)
        .fallback_service(console)
}
