//! `POST /api/imports`: a recorded flight uploaded as the request body (raw NMEA log, MAVLink
//! tlog, aprs.fi raw export, UKHAS sentence log, auto_rx log, our CSV or GeoJSON export)
//! becomes a new flight, as `homeward import` does.

use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, State};
use axum::http::StatusCode;
use homeward_wire::ImportSummary;
use serde::Deserialize;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::extract::{Json, Query};
use super::{ApiError, AppState};
use crate::import::{self, Kind};
use crate::store::Store;

/// Largest upload: a long flight's NMEA log is a few MB; a day of 10 Hz tlog stays below this.
const MAX_UPLOAD_BYTES: usize = 256 * 1024 * 1024;

pub fn writes() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(upload))
        .layer(DefaultBodyLimit::max(MAX_UPLOAD_BYTES))
}

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
struct ImportQuery {
    /// Name of the new flight [default: "Imported flight"].
    name: Option<String>,
    /// `nmea`, `tlog`, `csv`, `geojson`, `aprs`, `ukhas` or `auto-rx`; told from the content
    /// when absent.
    format: Option<String>,
}

/// Import a recorded flight (raw NMEA log, MAVLink tlog, tracker log, our CSV or GeoJSON export) as a new flight
///
/// The file is the request body; every line or record is kept raw, dated by its own time.
#[utoipa::path(post, path = "/imports", tag = "flights", params(ImportQuery),
    request_body(content = Vec<u8>, content_type = "application/octet-stream", description = "The file's bytes"),
    responses((status = 201, description = "What was stored", body = ImportSummary),
              (status = 400, description = "Unknown format, bad name, or the file does not parse (the message names the line)", body = homeward_wire::ApiError),
              (status = 413, description = "Larger than 256 MiB", body = homeward_wire::ApiError)))]
async fn upload(
    State(store): State<Store>,
    Query(q): Query<ImportQuery>,
    body: Bytes,
) -> Result<(StatusCode, Json<ImportSummary>), ApiError> {
    let kind = match q.format.as_deref() {
        Some(word) => Kind::from_word(word).ok_or_else(|| {
            let words: Vec<&str> = Kind::ALL.iter().map(|k| k.as_str()).collect();
            ApiError::bad_request(format!(
                "format {word:?} is not one of {}",
                words.join(", ")
            ))
        })?,
        None => import::detect(std::path::Path::new(""), &body),
    };
    let name = q.name.unwrap_or_else(|| "Imported flight".into());
    super::flights::validate_name(&name)?;
    // Parsing a large log is CPU work: off the async threads.
    let links = tokio::task::spawn_blocking(move || import::parse(kind, &body))
        .await
        .map_err(|e| anyhow::anyhow!("import task failed: {e}"))?
        .map_err(|e| ApiError::bad_request(format!("{} file: {e}", kind.as_str())))?;
    let summary = import::store_flight(&store, name, kind, links).await?;
    Ok((StatusCode::CREATED, Json(summary)))
}
