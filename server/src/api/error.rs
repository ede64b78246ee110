//! One error type for every handler: a status code and a JSON body naming what was wrong.

use axum::extract::rejection::{JsonRejection, PathRejection, QueryRejection};
use axum::extract::Request;
use axum::http::{header, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use axum::Json;

#[derive(Debug)]
pub struct ApiError {
    pub status: StatusCode,
    pub message: String,
}

impl ApiError {
    pub fn not_found(message: impl Into<String>) -> Self {
        Self {
            status: StatusCode::NOT_FOUND,
            message: message.into(),
        }
    }

    pub fn bad_request(message: impl Into<String>) -> Self {
        Self {
            status: StatusCode::BAD_REQUEST,
            message: message.into(),
        }
    }

    pub fn conflict(message: impl Into<String>) -> Self {
        Self {
            status: StatusCode::CONFLICT,
            message: message.into(),
        }
    }
}

/// Seconds a 503 asks the client to wait before trying again: every 503 is work that is
/// momentarily full (read turns, planner slots, job slots), not a broken server.
pub const RETRY_AFTER_S: u32 = 1;

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = homeward_wire::ApiError {
            status: self.status.as_u16(),
            message: self.message,
        };
        let mut response = (self.status, Json(body)).into_response();
        if self.status == StatusCode::SERVICE_UNAVAILABLE {
            response
                .headers_mut()
                .insert(header::RETRY_AFTER, RETRY_AFTER_S.into());
        }
        response
    }
}

/// Store and other internal failures: logged in full, reported without internals. A read
/// that found no free store connection in time is a 503 (try again), not a failure.
impl From<anyhow::Error> for ApiError {
    fn from(e: anyhow::Error) -> Self {
        if matches!(e.downcast_ref(), Some(sqlx::Error::PoolTimedOut)) {
            tracing::warn!("a read found no free store connection in time");
            return Self {
                status: StatusCode::SERVICE_UNAVAILABLE,
                message: "the flight store is busy with other reads; try again in a second".into(),
            };
        }
        tracing::error!(error = format!("{e:#}"), "request failed");
        Self {
            status: StatusCode::INTERNAL_SERVER_ERROR,
            message: "internal error; see the server log".into(),
        }
    }
}

/// Too many jobs running: try again once one has ended.
impl From<crate::jobs::Busy> for ApiError {
    fn from(e: crate::jobs::Busy) -> Self {
        Self {
            status: StatusCode::SERVICE_UNAVAILABLE,
            message: e.to_string(),
        }
    }
}

/// Bad JSON bodies: serde's message names the field and what it expected.
impl From<JsonRejection> for ApiError {
    fn from(r: JsonRejection) -> Self {
        Self {
            status: r.status(),
            message: r.body_text(),
        }
    }
}

impl From<QueryRejection> for ApiError {
    fn from(r: QueryRejection) -> Self {
        Self {
            status: StatusCode::BAD_REQUEST,
            message: r.body_text(),
        }
    }
}

impl From<PathRejection> for ApiError {
    fn from(r: PathRejection) -> Self {
        Self {
            status: StatusCode::BAD_REQUEST,
            message: r.body_text(),
        }
    }
}

pub async fn not_found() -> ApiError {
    ApiError::not_found("no such API endpoint")
}

/// Longest request target (path and query) the API reads. Beyond 64 KiB hyper answers 414
/// itself, before any of our code runs; `parse_errors` gives that answer the same shape.
pub const MAX_URI_BYTES: usize = 8 * 1024;

/// Longest error text from axum or tower kept when rewrapping it as JSON.
const MAX_ERROR_TEXT_BYTES: usize = 4 * 1024;

/// Middleware over every route: refuses over-long URLs, and gives the errors that axum and
/// tower make themselves (405 with an empty body, 413 as text, ...) the one JSON shape.
pub async fn one_error_shape(req: Request, next: Next) -> Response {
    let uri_len = req.uri().path_and_query().map_or(0, |p| p.as_str().len());
    if uri_len > MAX_URI_BYTES {
        return ApiError {
            status: StatusCode::URI_TOO_LONG,
            message: format!("the URL is {uri_len} bytes; at most {MAX_URI_BYTES} are read"),
        }
        .into_response();
    }
    let method = req.method().clone();
    let response = next.run(req).await;
    let status = response.status();
    let is_json = response
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"));
    if !(status.is_client_error() || status.is_server_error()) || is_json {
        return response;
    }
    let (parts, body) = response.into_parts();
    let text = axum::body::to_bytes(body, MAX_ERROR_TEXT_BYTES)
        .await
        .map(|b| String::from_utf8_lossy(&b).trim().to_string())
        .unwrap_or_default();
    let message = match (status, text.is_empty()) {
        (StatusCode::METHOD_NOT_ALLOWED, _) => {
            let allowed = parts
                .headers
                .get(header::ALLOW)
                .and_then(|v| v.to_str().ok())
                .unwrap_or_default();
            format!("{method} is not served here; allowed: {allowed}")
        }
        (_, false) => text,
        (_, true) => status
            .canonical_reason()
            .unwrap_or("request failed")
            .to_string(),
    };
    let mut json = ApiError { status, message }.into_response();
    // Keep what the client needs to retry right (Allow on 405).
    if let Some(allow) = parts.headers.get(header::ALLOW) {
        json.headers_mut().insert(header::ALLOW, allow.clone());
    }
    json
}
