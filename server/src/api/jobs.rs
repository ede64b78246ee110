//! Jobs: `POST /api/jobs/montecarlo` starts an ensemble of closed-loop descents (the
//! firmware's guidance flying the kinematic parafoil) and answers at once with the job;
//! progress comes over the WebSocket; `GET /api/jobs/{id}` reads it, `DELETE` cancels.

use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::routing::{get, post};
use axum::{Json, Router};
use axum_extra::extract::WithRejection;
use homeward_planner::sim::kinematic::KinematicParams;
use homeward_planner::sim::montecarlo::{fly_one, summarize, Ensemble, Plan};
use homeward_planner::sim::scenario::Scenario;
use homeward_wire::JobProgress;
use rayon::prelude::*;
use serde::Deserialize;

use super::{ApiError, AppState};

pub const MAX_RUNS: usize = 20_000;
/// Runs between progress reports and cancel checks.
const CHUNK: usize = 50;

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/jobs/montecarlo", post(montecarlo))
        .route("/jobs/{id}", get(one).delete(cancel))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MonteCarloRequest {
    /// Number of descents (1..=20000).
    #[serde(default = "default_runs")]
    runs: usize,
    #[serde(default = "default_seed")]
    seed: u64,
}

fn default_runs() -> usize {
    200
}
fn default_seed() -> u64 {
    1
}

async fn montecarlo(
    State(state): State<AppState>,
    WithRejection(Json(req), _): WithRejection<Json<MonteCarloRequest>, ApiError>,
) -> Result<(StatusCode, Json<JobProgress>), ApiError> {
    if !(1..=MAX_RUNS).contains(&req.runs) {
        return Err(ApiError::bad_request(format!(
            "runs must be 1..={MAX_RUNS}, got {}",
            req.runs
        )));
    }
    let job = state.jobs.start("montecarlo", &state.hub);
    let first = state
        .jobs
        .get(job.id)
        .ok_or_else(|| anyhow::anyhow!("job table lost job {}", job.id))?;
    tokio::task::spawn_blocking(move || {
        // The documented default: the thesis parafoil deployed at 3,000 m, thesis uncertainty set.
        let scenario = Scenario::thesis_default();
        let outcome = (|| -> Result<Option<Ensemble>, String> {
            let kin =
                KinematicParams::identify(&scenario.airframe).map_err(|e| format!("{e:?}"))?;
            let plan = Plan::new(&scenario, &kin);
            let mut results = Vec::with_capacity(req.runs);
            for start in (0..req.runs).step_by(CHUNK) {
                if job.cancelled() {
                    return Ok(None);
                }
                let end = (start + CHUNK).min(req.runs);
                let chunk: Result<Vec<_>, _> = (start..end)
                    .into_par_iter()
                    .map(|i| fly_one(&scenario, &kin, &plan, req.seed, i as u64))
                    .collect();
                results.extend(chunk.map_err(|e| format!("{e:?}"))?);
                job.report(
                    "running",
                    end as f64 / req.runs as f64,
                    format!("{end} of {} descents", req.runs),
                    None,
                );
            }
            let summary = summarize(&results, req.seed);
            Ok(Some(Ensemble { results, summary }))
        })();
        match outcome {
            Ok(Some(e)) => {
                let result = serde_json::json!({ "summary": e.summary_json(&scenario), "geojson": e.geojson(&scenario) });
                let msg = format!(
                    "CEP50 {:.0} m, CEP95 {:.0} m over {} descents",
                    e.summary.cep50_m, e.summary.cep95_m, e.summary.runs
                );
                job.report("done", 1.0, msg, Some(result));
            }
            Ok(None) => job.report("cancelled", 0.0, "cancelled".into(), None),
            Err(e) => job.report("failed", 0.0, e, None),
        }
    });
    Ok((StatusCode::ACCEPTED, Json(first)))
}

async fn one(
    State(state): State<AppState>,
    WithRejection(Path(id), _): WithRejection<Path<i64>, ApiError>,
) -> Result<Json<JobProgress>, ApiError> {
    state
        .jobs
        .get(id)
        .map(Json)
        .ok_or_else(|| ApiError::not_found(format!("job {id} does not exist")))
}

async fn cancel(
    State(state): State<AppState>,
    WithRejection(Path(id), _): WithRejection<Path<i64>, ApiError>,
) -> Result<StatusCode, ApiError> {
    if state.jobs.get(id).is_none() {
        return Err(ApiError::not_found(format!("job {id} does not exist")));
    }
    if state.jobs.cancel(id) {
        Ok(StatusCode::ACCEPTED)
    } else {
        Err(ApiError::conflict(format!("job {id} has already ended")))
    }
}
