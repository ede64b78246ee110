//! `POST /api/imports`: a recorded flight uploaded as the request body (raw NMEA log, MAVLink
//! tlog, our CSV or GeoJSON export) becomes a new flight, as `homeward import` does.

use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Query, State};
use axum::http::StatusCode;
use axum::routing::post;
use axum::{Json, Router};
use axum_extra::extract::WithRejection;
use homeward_wire::ImportSummary;
use serde::Deserialize;

use super::{ApiError, AppState};
use crate::import::{self, Kind};

/// Largest upload: a long flight's NMEA log is a few MB; a day of 10 Hz tlog stays below this.
const MAX_UPLOAD_BYTES: usize = 256 * 1024 * 1024;

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/imports", post(upload))
        .layer(DefaultBodyLimit::max(MAX_UPLOAD_BYTES))
}

#[derive(Debug, Deserialize)]
struct ImportQuery {
    /// Name of the new flight [default: "Imported flight"].
    name: Option<String>,
    /// `nmea`, `tlog`, `csv` or `geojson`; told from the content when absent.
    format: Option<String>,
}

async fn upload(
    State(state): State<AppState>,
    WithRejection(Query(q), _): WithRejection<Query<ImportQuery>, ApiError>,
    body: Bytes,
) -> Result<(StatusCode, Json<ImportSummary>), ApiError> {
    let kind = match q.format.as_deref() {
        Some(word) => Kind::from_word(word).ok_or_else(|| {
            ApiError::bad_request(format!(
                "format {word:?} is not one of nmea, tlog, csv, geojson"
            ))
        })?,
        None => import::detect(std::path::Path::new(""), &body),
    };
    let name = q.name.unwrap_or_else(|| "Imported flight".into());
    if name.trim().is_empty() {
        return Err(ApiError::bad_request("name must not be empty"));
    }
    // Parsing a large log is CPU work: off the async threads.
    let links = tokio::task::spawn_blocking(move || import::parse(kind, &body))
        .await
        .map_err(|e| anyhow::anyhow!("import task failed: {e}"))?
        .map_err(|e| ApiError::bad_request(format!("{} file: {e}", kind.as_str())))?;
    let summary = import::store_flight(&state.store, name, kind, links).await?;
    Ok((StatusCode::CREATED, Json(summary)))
}
