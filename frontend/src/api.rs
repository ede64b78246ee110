//! Requests to the server's HTTP API. Mutating requests carry the session's token as
//! `Authorization: Bearer …`; an error response's JSON `ApiError` message is passed on.

use gloo_net::http::{Request, Response};
use homeward_wire::{
    ApiError, ConsoleConfig, Flight, FlightEvent, ImportSummary, JobProgress, MissionRequest,
    MissionResult, PlanRequest, ReplayControl, ReplayState, Source, Track, WindowRequest,
};
use serde::de::DeserializeOwned;

/// What a request can fail with, in words for the status line.
#[derive(Debug, Clone, PartialEq)]
pub enum ApiFailure {
    /// 401: the token is missing or wrong; the console asks for it again.
    Unauthorized(String),
    Other(String),
}

impl std::fmt::Display for ApiFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ApiFailure::Unauthorized(m) => write!(f, "not authorised: {m}"),
            ApiFailure::Other(m) => f.write_str(m),
        }
    }
}

fn net(e: gloo_net::Error) -> ApiFailure {
    ApiFailure::Other(e.to_string())
}

async fn decode<T: DeserializeOwned>(r: Response) -> Result<T, ApiFailure> {
    if r.ok() {
        return r.json().await.map_err(net);
    }
    let status = r.status();
    let message = match r.json::<ApiError>().await {
        Ok(e) => e.message,
        Err(_) => format!("HTTP {status}"),
    };
    Err(if status == 401 {
        ApiFailure::Unauthorized(message)
    } else {
        ApiFailure::Other(message)
    })
}

async fn get<T: DeserializeOwned>(url: &str) -> Result<T, ApiFailure> {
    decode(Request::get(url).send().await.map_err(net)?).await
}

async fn post<B: serde::Serialize, T: DeserializeOwned>(
    url: &str,
    body: &B,
    token: &str,
) -> Result<T, ApiFailure> {
    let req = Request::post(url)
        .header("Authorization", &format!("Bearer {token}"))
        .json(body)
        .map_err(net)?;
    decode(req.send().await.map_err(net)?).await
}

/// Starts the launch-window job on the server's forecast.
pub async fn window(request: &WindowRequest, token: &str) -> Result<JobProgress, ApiFailure> {
    post("/api/jobs/window", request, token).await
}

/// A job's progress (and result once done).
pub async fn job(id: i64) -> Result<JobProgress, ApiFailure> {
    get(&format!("/api/jobs/{id}")).await
}

pub async fn config() -> Result<ConsoleConfig, ApiFailure> {
    get("/api/config").await
}

pub async fn flights() -> Result<Vec<Flight>, ApiFailure> {
    get("/api/flights").await
}

/// One source's track, decimated by the server to `max_points` when given.
pub async fn track(
    flight_id: i64,
    source: &Source,
    from_ms: Option<i64>,
    max_points: Option<usize>,
) -> Result<Track, ApiFailure> {
    let mut url = format!("/api/flights/{flight_id}/track?source={source}");
    if let Some(f) = from_ms {
        url.push_str(&format!("&from_ms={f}"));
    }
    if let Some(m) = max_points {
        url.push_str(&format!("&max_points={m}"));
    }
    get(&url).await
}

/// The flight's primary (the tracker when it has none yet), then its sources (tracker,
/// payloads, chase car) with their fix counts. Read as plain JSON: `FlightSources`' own
/// decoder would cost the console's wasm 7 KB.
pub async fn sources(flight_id: i64) -> (Source, Vec<(Source, i64)>) {
    let v: serde_json::Value = get(&format!("/api/flights/{flight_id}/sources"))
        .await
        .unwrap_or_default();
    let name = |s: &serde_json::Value| s.as_str()?.parse().ok();
    let listed = v["sources"].as_array().into_iter().flatten();
    let primary = name(&v["primary"]).unwrap_or(Source::Tracker);
    let listed = listed
        .filter_map(|s| Some((name(&s["source"])?, s["fixes"].as_i64().unwrap_or(0))))
        .collect();
    (primary, listed)
}

pub async fn events(flight_id: i64) -> Result<Vec<FlightEvent>, ApiFailure> {
    get(&format!("/api/flights/{flight_id}/events")).await
}

pub async fn replay(
    flight_id: i64,
    control: &ReplayControl,
    token: &str,
) -> Result<ReplayState, ApiFailure> {
    post(&format!("/api/flights/{flight_id}/replay"), control, token).await
}

pub async fn mission(
    flight_id: i64,
    request: &MissionRequest,
    token: &str,
) -> Result<MissionResult, ApiFailure> {
    post(&format!("/api/flights/{flight_id}/mission"), request, token).await
}

/// The server's plan of a scenario (the reference for the browser's), as GeoJSON.
pub async fn plan(request: &PlanRequest, token: &str) -> Result<serde_json::Value, ApiFailure> {
    post("/api/plan", request, token).await
}

/// Uploads a recorded flight (NMEA log, tlog, CSV or GeoJSON export; the server tells
/// which from the content) as a new flight named `name`.
pub async fn import(
    name: &str,
    file: web_sys::File,
    token: &str,
) -> Result<ImportSummary, ApiFailure> {
    let req = Request::post("/api/imports")
        .query([("name", name)])
        .header("Authorization", &format!("Bearer {token}"))
        .body(wasm_bindgen::JsValue::from(file))
        .map_err(net)?;
    decode(req.send().await.map_err(net)?).await
}

/// Link of an export file.
pub fn export_url(flight_id: i64, format: &str) -> String {
    format!("/api/flights/{flight_id}/export.{format}")
}
