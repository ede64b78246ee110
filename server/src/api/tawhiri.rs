//! `GET /api/v1/`: the Tawhiri (CUSF predictor) API — same query parameters, same response
//! shape — so tools written for the public predictor can ask Homeward instead. Profile
//! `standard_profile`: constant ascent to a burst altitude, then a parachute whose
//! sea-level descent rate grows as 1/√ρ aloft. Winds come from the server's GFS dataset.

use std::collections::HashMap;

use axum::extract::{Query, State};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use chrono::{DateTime, SecondsFormat, Utc};
use homeward_planner::geo::GeoPoint;
use homeward_planner::mission::predict_scenario;
use homeward_planner::predict::{StageKind, State as PState};
use homeward_planner::scenario::{Ascent, ParachuteSpec, Scenario, WindSpec};
use serde_json::{json, Value};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::state::{AppState, Wind};

pub fn reads() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(predict))
        .routes(routes!(predict_without_slash))
}

/// Tawhiri's error body: `{"error": {"type", "description"}}`.
fn error(status: StatusCode, kind: &str, description: String) -> Response {
    (
        status,
        Json(json!({ "error": { "type": kind, "description": description } })),
    )
        .into_response()
}

fn bad(description: String) -> Response {
    error(StatusCode::BAD_REQUEST, "RequestException", description)
}

struct Request {
    lat: f64,
    /// As given (Tawhiri accepts 0–360 and answers in 0–360).
    lon: f64,
    alt: f64,
    launch: DateTime<Utc>,
    ascent_rate: f64,
    burst_altitude: f64,
    descent_rate: f64,
}

fn number(q: &HashMap<String, String>, key: &str, default: Option<f64>) -> Result<f64, Response> {
    match q.get(key) {
        Some(v) => v
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                bad(format!(
                    "Unable to parse parameter '{key}': {v:?} is not a number"
                ))
            }),
        None => default.ok_or_else(|| bad(format!("Parameter '{key}' is required"))),
    }
}

fn parse(q: &HashMap<String, String>) -> Result<Request, Response> {
    let profile = q.get("profile").map_or("standard_profile", String::as_str);
    if profile != "standard_profile" {
        return Err(bad(format!(
            "Unknown profile '{profile}': this server supports standard_profile"
        )));
    }
    let launch = q
        .get("launch_datetime")
        .ok_or_else(|| bad("Parameter 'launch_datetime' is required".into()))?;
    let launch = DateTime::parse_from_rfc3339(launch)
        .map_err(|e| {
            bad(format!(
                "Unable to parse parameter 'launch_datetime' ({launch:?}): {e}"
            ))
        })?
        .with_timezone(&Utc);
    let r = Request {
        lat: number(q, "launch_latitude", None)?,
        lon: number(q, "launch_longitude", None)?,
        alt: number(q, "launch_altitude", Some(0.0))?,
        launch,
        ascent_rate: number(q, "ascent_rate", None)?,
        burst_altitude: number(q, "burst_altitude", None)?,
        descent_rate: number(q, "descent_rate", None)?,
    };
    if !(-90.0..=90.0).contains(&r.lat) {
        return Err(bad("Latitude must be between -90.0 and 90.0".into()));
    }
    if !(-180.0..360.0).contains(&r.lon) {
        return Err(bad("Longitude must be between 0.0 and 360.0".into()));
    }
    if r.ascent_rate <= 0.0 || r.descent_rate <= 0.0 {
        return Err(bad(
            "Ascent and descent rates must be greater than zero".into()
        ));
    }
    if r.burst_altitude <= r.alt {
        return Err(bad(
            "Burst altitude must be greater than launch altitude".into()
        ));
    }
    Ok(r)
}

fn iso(t: DateTime<Utc>) -> String {
    t.to_rfc3339_opts(SecondsFormat::Micros, true)
}

fn point(launch: DateTime<Utc>, s: &PState) -> Value {
    let t = launch + chrono::Duration::milliseconds((s.t_s * 1000.0).round() as i64);
    json!({
        "altitude": s.alt_m,
        "datetime": iso(t),
        "latitude": s.lat_deg,
        "longitude": s.lon_deg.rem_euclid(360.0),
    })
}

/// Tawhiri-compatible prediction (profile=standard_profile) on the server's GFS dataset
#[utoipa::path(get, path = "/v1/", tag = "planning",
    params(
        ("profile" = Option<String>, Query, description = "Flight profile: standard_profile (the default)"),
        ("launch_latitude" = f64, Query, description = "Degrees north"),
        ("launch_longitude" = f64, Query, description = "Degrees east, 0-360 or -180-180"),
        ("launch_altitude" = Option<f64>, Query, description = "Metres above sea level"),
        ("launch_datetime" = String, Query, description = "RFC 3339"),
        ("ascent_rate" = f64, Query, description = "m/s"),
        ("burst_altitude" = f64, Query, description = "Metres"),
        ("descent_rate" = f64, Query, description = "Sea-level descent rate, m/s"),
    ),
    responses((status = 200, description = "Tawhiri response: request, prediction (ascent and descent stages with trajectories) and metadata", body = Object),
              (status = 400, description = "Tawhiri error body {\"error\": {\"type\", \"description\"}}", body = Object),
              (status = 503, description = "No wind dataset loaded", body = Object)))]
async fn predict(
    State(Wind(forecast)): State<Wind>,
    Query(q): Query<HashMap<String, String>>,
) -> Response {
    let dataset = forecast.current();
    let started = Utc::now();
    let r = match parse(&q) {
        Ok(r) => r,
        Err(resp) => return resp,
    };
    let Some(ds) = &dataset else {
        return error(
            StatusCode::SERVICE_UNAVAILABLE,
            "InvalidDatasetException",
            "No wind dataset is loaded (start homeward with --wind FILE.grib2)".into(),
        );
    };
    let Some(wind) = ds.from_launch(r.launch.timestamp()) else {
        return bad(format!(
            "Prediction time {} is outside the dataset {} (+{} h)",
            iso(r.launch),
            ds.run_iso(),
            ds.gfs
                .forecast_hours()
                .iter()
                .map(|h| h.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    };
    let lon180 = if r.lon > 180.0 { r.lon - 360.0 } else { r.lon };
    let scenario = Scenario {
        name: String::new(),
        launch: GeoPoint {
            lat_deg: r.lat,
            lon_deg: lon180,
            alt_m: r.alt,
        },
        ascent: Ascent {
            rate_mps: Some(r.ascent_rate),
            burst_alt_m: Some(r.burst_altitude),
            balloon: None,
            cut_alt_m: None,
        },
        free_fall: None,
        parafoil: None,
        parachute: Some(ParachuteSpec {
            descent_rate_mps: r.descent_rate,
            deploy_alt_m: None,
        }),
        target: None,
        wind: WindSpec::Constant {
            speed_mps: 0.0,
            direction_deg: 0.0,
        },
        uncertainty: Default::default(),
        plan: Default::default(),
    };
    let prediction =
        match tokio::task::spawn_blocking(move || predict_scenario(&scenario, &wind)).await {
            Ok(Ok(p)) => p,
            Ok(Err(e)) => {
                return error(
                    StatusCode::INTERNAL_SERVER_ERROR,
                    "PredictionException",
                    e.to_string(),
                )
            }
            Err(e) => {
                return error(
                    StatusCode::INTERNAL_SERVER_ERROR,
                    "PredictionException",
                    e.to_string(),
                )
            }
        };
    // Tawhiri has two stages: ascent, and everything after burst as descent.
    let mut ascent = Vec::new();
    let mut descent = Vec::new();
    for st in &prediction.trajectory.stages {
        let into = if st.stage == StageKind::Ascent {
            &mut ascent
        } else {
            &mut descent
        };
        for p in &st.points {
            let v = point(r.launch, p);
            if into.last() != Some(&v) {
                into.push(v);
            }
        }
    }
    Json(json!({
        "metadata": { "start_datetime": iso(started), "complete_datetime": iso(Utc::now()) },
        "prediction": [
            { "stage": "ascent", "trajectory": ascent },
            { "stage": "descent", "trajectory": descent },
        ],
        "request": {
            "ascent_rate": r.ascent_rate,
            "burst_altitude": r.burst_altitude,
            "dataset": ds.run_iso(),
            "descent_rate": r.descent_rate,
            "launch_altitude": r.alt,
            "launch_datetime": iso(r.launch),
            "launch_latitude": r.lat,
            "launch_longitude": r.lon,
            "profile": "standard_profile",
            "version": 1,
        },
    }))
    .into_response()
}

/// The same prediction at `/api/v1` (without the trailing slash)
#[utoipa::path(get, path = "/v1", tag = "planning",
    responses((status = 200, description = "As GET /api/v1/", body = Object)))]
async fn predict_without_slash(wind: State<Wind>, q: Query<HashMap<String, String>>) -> Response {
    predict(wind, q).await
}
