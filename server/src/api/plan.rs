//! `POST /api/predict` and `POST /api/plan`: the planner on a scenario, answered as GeoJSON.
//! Plans are kept in the store (with their flight when one is named).

use std::time::Duration;

use axum::extract::State;
use axum::http::StatusCode;
use homeward_planner::mission::{plan_scenario, predict_scenario};
use homeward_planner::output::{plan_geojson, prediction_geojson};
use homeward_planner::scenario::{parse_wind_file, Scenario, WindFormat};
use homeward_planner::wind::WindField;
use homeward_wire::PlanRequest;
use serde_json::Value;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::extract::Json;
use super::responses::{BadScenario, PlannerBusy};
use super::state::{AppState, PlannerSlots, Wind, PLANNER_SLOTS};
use super::ApiError;
use crate::store::{now_ms, Store};

/// Region stage boundaries exported per plan: every tenth, plus the landing region.
const REGION_EVERY: usize = 10;
/// Longest a planner request is waited for; a plan of a real flight takes a few seconds.
pub const PLANNER_WALL: Duration = Duration::from_secs(20);

/// A prediction computes and stores nothing: a read-only view that needs a body.
pub fn reads() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(predict))
}

pub fn writes() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(plan))
}

/// The server reads no files a request names: a scenario's airframe must be a shipped one.
pub(super) fn shipped_airframe_only(s: &Scenario) -> Result<(), ApiError> {
    match s.airframe_file() {
        Some(path) => Err(ApiError::bad_request(format!(
            "scenario_toml: [parafoil] airframe {path:?}: the server flies the shipped airframes only (thesis-parafoil)"
        ))),
        None => Ok(()),
    }
}

/// The scenario and its wind field; errors name the line or the missing piece.
pub(super) fn load(
    dataset: Option<&crate::wind::Dataset>,
    req: &PlanRequest,
) -> Result<(Scenario, Box<dyn WindField>), ApiError> {
    let scenario: Scenario = req
        .scenario_toml
        .parse()
        .map_err(|e| ApiError::bad_request(format!("scenario_toml: {e}")))?;
    shipped_airframe_only(&scenario)?;
    let wind: Box<dyn WindField> = match scenario.wind_file() {
        Some((_, WindFormat::Gfs)) => {
            let Some(ds) = dataset else {
                return Err(ApiError::bad_request(
                    "scenario_toml: the wind source is gfs but the server has no dataset (start homeward with --wind FILE.grib2)",
                ));
            };
            // The scenario's launch time places it in the forecast; without one, the run's
            // first hour.
            let first_hour = ds.valid_unix_s().0;
            let launch = scenario.launch_unix_s().unwrap_or(first_hour);
            Box::new(ds.from_launch(launch).ok_or_else(|| {
                ApiError::bad_request(format!(
                    "scenario_toml: launch {} is outside the forecast {}: {}",
                    crate::window::iso(launch),
                    ds.source,
                    crate::window::coverage(&ds.gfs)
                ))
            })?)
        }
        Some((path, format)) => {
            let Some(text) = &req.wind_file else {
                return Err(ApiError::bad_request(format!(
                    "wind_file: the scenario's wind comes from {path:?}; send that file's text as wind_file"
                )));
            };
            parse_wind_file(format, text.as_bytes(), None)
                .map_err(|e| ApiError::bad_request(format!("wind_file: {e}")))?
        }
        None => scenario
            .wind_field(None)
            .map_err(|e| ApiError::bad_request(format!("scenario_toml: {e}")))?,
    };
    Ok((scenario, wind))
}

/// Runs planner work off the async workers, at most [`PlannerSlots`] at once and answering
/// within [`PLANNER_WALL`]: a request that computes for longer is answered 503 and, when
/// its client hangs up, nobody waits for it. (Stopping the computation itself is the
/// planner's: its solver is bounded by steps.)
pub(super) async fn run_planner<T: Send + 'static>(
    slots: &PlannerSlots,
    work: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    let Ok(permit) = slots.0.clone().try_acquire_owned() else {
        return Err(ApiError {
            status: StatusCode::SERVICE_UNAVAILABLE,
            message: format!(
                "{PLANNER_SLOTS} planner computations are running already: try again shortly"
            ),
        });
    };
    let task = tokio::task::spawn_blocking(move || {
        let _slot = permit;
        work()
    });
    match tokio::time::timeout(PLANNER_WALL, task).await {
        Ok(joined) => joined.map_err(|e| anyhow::anyhow!("planner task failed: {e}"))?,
        Err(_) => Err(ApiError {
            status: StatusCode::SERVICE_UNAVAILABLE,
            message: format!(
                "the planner did not finish within {} s: check the scenario's numbers",
                PLANNER_WALL.as_secs()
            ),
        }),
    }
}

/// Predict a flight from a scenario: trajectory by stage, burst, deployment and landing
///
/// Computes and stores nothing, so it needs no token.
#[utoipa::path(post, path = "/predict", tag = "planning", request_body = PlanRequest,
    responses((status = 200, description = "GeoJSON FeatureCollection", content_type = "application/json", body = Object),
              BadScenario,
              PlannerBusy))]
async fn predict(
    State(Wind(forecast)): State<Wind>,
    State(slots): State<PlannerSlots>,
    Json(req): Json<PlanRequest>,
) -> Result<Json<Value>, ApiError> {
    let dataset = forecast.current();
    let geojson = run_planner(&slots, move || {
        let (scenario, wind) = load(dataset.as_ref(), &req)?;
        let p = predict_scenario(&scenario, wind.as_ref())
            .map_err(|e| ApiError::bad_request(e.to_string()))?;
        Ok(prediction_geojson(&p))
    })
    .await?;
    Ok(Json(geojson))
}

/// Plan a guided return: prediction plus regions, corridors, waypoints and guided path
///
/// The plan is kept in the store, with its flight when `flight_id` is given.
#[utoipa::path(post, path = "/plan", tag = "planning", request_body = PlanRequest,
    responses((status = 200, description = "GeoJSON FeatureCollection", content_type = "application/json", body = Object),
              BadScenario,
              (status = 404, description = "No such flight_id", body = homeward_wire::ApiError),
              PlannerBusy))]
async fn plan(
    State(store): State<Store>,
    State(Wind(forecast)): State<Wind>,
    State(slots): State<PlannerSlots>,
    Json(req): Json<PlanRequest>,
) -> Result<Json<Value>, ApiError> {
    let dataset = forecast.current();
    if let Some(id) = req.flight_id {
        if !store.flight_exists(id).await? {
            return Err(ApiError::not_found(format!(
                "flight_id: flight {id} does not exist"
            )));
        }
    }
    // Planning is CPU work (regions over many scenarios): keep it off the async workers.
    let job = req.clone();
    let geojson = run_planner(&slots, move || {
        let (scenario, wind) = load(dataset.as_ref(), &job)?;
        let plan = plan_scenario(&scenario, wind.as_ref())
            .map_err(|e| ApiError::bad_request(e.to_string()))?;
        Ok(plan_geojson(&plan, REGION_EVERY))
    })
    .await?;
    let result = geojson.to_string();
    store
        .add_plan(req.flight_id, now_ms(), &req.scenario_toml, &result)
        .await?;
    Ok(Json(geojson))
}
