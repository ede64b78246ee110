//! `POST /api/predict` and `POST /api/plan`: the planner on a scenario, answered as GeoJSON.
//! Plans are kept in the store (with their flight when one is named).

use axum::extract::State;
use axum::routing::post;
use axum::{Json, Router};
use axum_extra::extract::WithRejection;
use homeward_planner::mission::{plan_scenario, predict_scenario};
use homeward_planner::output::{plan_geojson, prediction_geojson};
use homeward_planner::scenario::{parse_wind_file, Scenario, WindFormat};
use homeward_planner::wind::WindField;
use homeward_wire::PlanRequest;
use serde_json::Value;

use super::{ApiError, AppState};
use crate::store::now_ms;

/// Region stage boundaries exported per plan: every tenth, plus the landing region.
const REGION_EVERY: usize = 10;

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/predict", post(predict))
        .route("/plan", post(plan))
}

type Body = WithRejection<Json<PlanRequest>, ApiError>;

/// The scenario and its wind field; errors name the line or the missing piece.
pub(super) fn load(
    dataset: Option<&crate::wind::Dataset>,
    req: &PlanRequest,
) -> Result<(Scenario, Box<dyn WindField>), ApiError> {
    let scenario: Scenario = req
        .scenario_toml
        .parse()
        .map_err(|e| ApiError::bad_request(format!("scenario_toml: {e}")))?;
    let wind: Box<dyn WindField> = match scenario.wind_file() {
        Some((_, WindFormat::Gfs)) => {
            let Some(ds) = dataset else {
                return Err(ApiError::bad_request(
                    "scenario_toml: the wind source is gfs but the server has no dataset (start homeward with --wind FILE.grib2)",
                ));
            };
            Box::new(
                ds.from_launch(ds.gfs.run_unix_s())
                    .ok_or_else(|| ApiError::bad_request("no GFS data"))?,
            )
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

async fn predict(
    State(state): State<AppState>,
    WithRejection(Json(req), _): Body,
) -> Result<Json<Value>, ApiError> {
    let dataset = state.wind.clone();
    let geojson = tokio::task::spawn_blocking(move || {
        let (scenario, wind) = load(dataset.as_ref(), &req)?;
        let p = predict_scenario(&scenario, wind.as_ref())
            .map_err(|e| ApiError::bad_request(e.to_string()))?;
        Ok::<_, ApiError>(prediction_geojson(&p))
    })
    .await
    .map_err(|e| anyhow::anyhow!("planner task failed: {e}"))??;
    Ok(Json(geojson))
}

async fn plan(
    State(state): State<AppState>,
    WithRejection(Json(req), _): Body,
) -> Result<Json<Value>, ApiError> {
    if let Some(id) = req.flight_id {
        if !state.store.flight_exists(id).await? {
            return Err(ApiError::not_found(format!(
                "flight_id: flight {id} does not exist"
            )));
        }
    }
    // Planning is CPU work (regions over many scenarios): keep it off the async workers.
    let (dataset, job) = (state.wind.clone(), req.clone());
    let geojson = tokio::task::spawn_blocking(move || {
        let (scenario, wind) = load(dataset.as_ref(), &job)?;
        let plan = plan_scenario(&scenario, wind.as_ref())
            .map_err(|e| ApiError::bad_request(e.to_string()))?;
        Ok::<_, ApiError>(plan_geojson(&plan, REGION_EVERY))
    })
    .await
    .map_err(|e| anyhow::anyhow!("planner task failed: {e}"))??;
    let result = geojson.to_string();
    state
        .store
        .add_plan(req.flight_id, now_ms(), &req.scenario_toml, &result)
        .await?;
    Ok(Json(geojson))
}
