//! `GET /api/flights/{id}/export.{gpx,kml,csv,geojson}`: a flight's track as a file,
//! tracker fixes unless `?source=` names another source (`autopilot`, a payload...).

use axum::body::{Body, Bytes};
use axum::extract::State;
use axum::http::header;
use axum::response::IntoResponse;
use homeward_wire::Source;
use serde::Deserialize;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::extract::{Path, Query};
use super::responses::{FlightId, NoFlight};
use super::{ApiError, AppState};
use crate::export::{self, Format};
use crate::store::Store;

pub fn reads() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(gpx))
        .routes(routes!(kml))
        .routes(routes!(csv))
        .routes(routes!(geojson))
}

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
struct ExportQuery {
    /// Source of the fixes: `tracker`, `autopilot`, `chase` or a payload of the flight
    /// [default: tracker].
    #[param(inline)]
    source: Option<Source>,
}

/// One annotated handler per format: the document lists each file type with its media type.
macro_rules! export_handler {
    ($name:ident, $format:expr, $path:literal, $media:literal, $summary:literal) => {
        #[utoipa::path(get, path = $path, tag = "exports", summary = $summary,
            params(FlightId, ExportQuery),
            responses((status = 200, description = "The file, with a Content-Disposition file name", content_type = $media, body = String),
                      (status = 400, description = "Not a source of the flight", body = homeward_wire::ApiError),
                      NoFlight))]
        async fn $name(
            State(store): State<Store>,
            Path(id): Path<i64>,
            Query(q): Query<ExportQuery>,
        ) -> Result<impl IntoResponse, ApiError> {
            export_file(store, id, q, $format).await
        }
    };
}

export_handler!(
    gpx,
    Format::Gpx,
    "/flights/{id}/export.gpx",
    "application/gpx+xml",
    "The flight's track as GPX 1.1"
);
export_handler!(
    kml,
    Format::Kml,
    "/flights/{id}/export.kml",
    "application/vnd.google-earth.kml+xml",
    "The flight's track as KML 2.2"
);
export_handler!(
    csv,
    Format::Csv,
    "/flights/{id}/export.csv",
    "text/csv",
    "The flight's track as CSV"
);
export_handler!(
    geojson,
    Format::GeoJson,
    "/flights/{id}/export.geojson",
    "application/geo+json",
    "The flight's track as GeoJSON"
);

async fn export_file(
    store: Store,
    id: i64,
    q: ExportQuery,
    format: Format,
) -> Result<impl IntoResponse, ApiError> {
    let source = q.source.unwrap_or(Source::Tracker);
    let source = super::sources::check_source(&store, id, &source).await?;
    let flight = store
        .flight(id)
        .await?
        .ok_or_else(|| super::flights::no_flight(id))?;
    let disposition = format!(
        "attachment; filename=\"{}\"",
        export::file_name(id, &flight.name, source.as_str(), format)
    );
    let body = stream_export(store, id, flight.name.clone(), source, format);
    Ok((
        [
            (header::CONTENT_TYPE, format.content_type().to_string()),
            (header::CONTENT_DISPOSITION, disposition),
        ],
        body,
    ))
}

/// Fixes read from the store per chunk (at most as many as a reader runs ahead by).
const EXPORT_CHUNK: usize = 1024;

/// The export written as it is read from the store, one chunk of fixes at a time, so a
/// long flight's file never sits whole in memory (issue 16 item 4). A store error cuts the
/// download short (the client sees an incomplete file) and is logged.
fn stream_export(store: Store, id: i64, name: String, source: Source, format: Format) -> Body {
    let (tx, rx) = tokio::sync::mpsc::channel::<Result<Bytes, std::io::Error>>(2);
    tokio::spawn(async move {
        let send = |text: String| {
            let tx = tx.clone();
            async move { tx.send(Ok(Bytes::from(text))).await.is_ok() }
        };
        if !send(format.head(&name)).await {
            return;
        }
        for &pass in format.passes() {
            if !send(format.pass_head(pass)).await {
                return;
            }
            let mut chunks = store.track_chunks(id, source.clone(), EXPORT_CHUNK);
            let mut first = true;
            while let Some(chunk) = chunks.recv().await {
                let fixes = match chunk {
                    Ok(fixes) => fixes,
                    Err(e) => {
                        tracing::error!(error = format!("{e:#}"), flight = id, "export cut short");
                        let _ = tx
                            .send(Err(std::io::Error::other("store read failed")))
                            .await;
                        return;
                    }
                };
                let mut text = String::new();
                for f in &fixes {
                    text.push_str(&format.item(pass, source.as_str(), f, first));
                    first = false;
                }
                if !send(text).await {
                    return;
                }
            }
            if !send(format.pass_tail(pass, &name, source.as_str())).await {
                return;
            }
        }
        let _ = send(format.tail()).await;
    });
    Body::from_stream(futures_util::stream::unfold(rx, |mut rx| async move {
        rx.recv().await.map(|item| (item, rx))
    }))
}
