//! `GET /api/flights/{id}/export.{gpx,kml,csv,geojson}`: a flight's track as a file,
//! tracker fixes unless `?source=autopilot`.

use axum::extract::{Path, Query, State};
use axum::http::header;
use axum::response::IntoResponse;
use axum::routing::{get, MethodRouter};
use axum::Router;
use axum_extra::extract::WithRejection;
use serde::Deserialize;

use super::{ApiError, AppState};
use crate::export::{self, Format};
use crate::store::TrackQuery;

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/flights/{id}/export.gpx", export_route(Format::Gpx))
        .route("/flights/{id}/export.kml", export_route(Format::Kml))
        .route("/flights/{id}/export.csv", export_route(Format::Csv))
        .route(
            "/flights/{id}/export.geojson",
            export_route(Format::GeoJson),
        )
}

#[derive(Debug, Deserialize)]
struct ExportQuery {
    /// `tracker` (default) or `autopilot`.
    source: Option<String>,
}

fn export_route(format: Format) -> MethodRouter<AppState> {
    get(
        move |State(state): State<AppState>,
              WithRejection(Path(id), _): WithRejection<Path<i64>, ApiError>,
              WithRejection(Query(q), _): WithRejection<Query<ExportQuery>, ApiError>| async move {
            export_file(state, id, q, format).await
        },
    )
}

async fn export_file(
    state: AppState,
    id: i64,
    q: ExportQuery,
    format: Format,
) -> Result<impl IntoResponse, ApiError> {
    let source = q.source.unwrap_or_else(|| "tracker".into());
    if !matches!(source.as_str(), "tracker" | "autopilot") {
        return Err(ApiError::bad_request(format!(
            "source {source:?} is not one of tracker, autopilot"
        )));
    }
    let flight = state
        .store
        .flight(id)
        .await?
        .ok_or_else(|| ApiError::not_found(format!("flight {id} does not exist")))?;
    let fixes = state
        .store
        .track(
            id,
            &TrackQuery {
                source: Some(source.clone()),
                ..TrackQuery::default()
            },
        )
        .await?;
    let body = format.render(&flight.name, &source, &fixes);
    let disposition = format!(
        "attachment; filename=\"{}\"",
        export::file_name(id, &flight.name, &source, format)
    );
    Ok((
        [
            (header::CONTENT_TYPE, format.content_type().to_string()),
            (header::CONTENT_DISPOSITION, disposition),
        ],
        body,
    ))
}
