//! Jobs: `POST /api/jobs/montecarlo` starts an ensemble of closed-loop descents (the
//! firmware's guidance flying the kinematic parafoil) and answers at once with the job;
//! progress comes over the WebSocket; `GET /api/jobs/{id}` reads it, `DELETE` cancels.
//! With a `plan` it flies the user's mission (see [`homeward_planner::sim::from_plan`]),
//! otherwise the thesis default.

use axum::extract::State;
use axum::http::StatusCode;
use homeward_planner::mission::plan_scenario;
use homeward_planner::sim::from_plan::{ensemble_from_plan, PlannedEnsemble};
use homeward_planner::sim::kinematic::KinematicParams;
use homeward_planner::sim::montecarlo::{fly_one, summarize, Ensemble, ReleasePlan};
use homeward_planner::sim::scenario::SimScenario;
use homeward_wire::{JobKind, JobProgress, JobState, PlanRequest};
use rayon::prelude::*;
use serde::Deserialize;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::extract::{Json, Path};
use super::responses::{JobStarted, JobsBusy};
use super::state::{AppState, PlannerSlots, Wind};
use super::ApiError;
use crate::jobs::{Job, Jobs};

pub const MAX_RUNS: usize = 20_000;
/// Runs between progress reports and cancel checks.
const CHUNK: usize = 50;

pub fn reads() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(one))
}

pub fn writes() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(montecarlo))
        .routes(routes!(simulate))
        .routes(routes!(cancel))
}

#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
struct MonteCarloRequest {
    /// Number of descents (1..=20000).
    #[serde(default = "default_runs")]
    runs: usize,
    #[serde(default = "default_seed")]
    seed: u64,
    /// Fly this mission (as `POST /api/plan` plans it) instead of the thesis default.
    #[serde(default)]
    plan: Option<PlanRequest>,
}

/// Plans the request's mission and turns it into the ensemble to fly; scenario and
/// planning errors are the caller's (400).
fn planned_ensemble(
    dataset: Option<&crate::wind::Dataset>,
    req: &PlanRequest,
) -> Result<PlannedEnsemble, ApiError> {
    let (scenario, wind) = super::plan::load(dataset, req)?;
    let plan = plan_scenario(&scenario, wind.as_ref())
        .map_err(|e| ApiError::bad_request(format!("plan: {e}")))?;
    ensemble_from_plan(&scenario, &plan, wind.as_ref())
        .map_err(|e| ApiError::bad_request(format!("plan: {e}")))
}

/// Starts a job of `kind` that runs `work` on a blocking thread, and answers 202 with the
/// job's first progress: how every job route starts.
pub(super) fn spawn(
    jobs: &Jobs,
    kind: JobKind,
    work: impl FnOnce(Job) + Send + 'static,
) -> Result<(StatusCode, Json<JobProgress>), ApiError> {
    let job = jobs.start(kind)?;
    let first = jobs
        .get(job.id)
        .ok_or_else(|| anyhow::anyhow!("job table lost job {}", job.id))?;
    tokio::task::spawn_blocking(move || work(job));
    Ok((StatusCode::ACCEPTED, Json(first)))
}

fn default_runs() -> usize {
    200
}
fn default_seed() -> u64 {
    1
}

/// Start a Monte Carlo ensemble of closed-loop guided descents
///
/// Progress comes over `/api/live` as jobs; the result is `{summary, geojson}` with the
/// landing points. With a `plan` it flies that mission, otherwise the thesis default.
#[utoipa::path(post, path = "/jobs/montecarlo", tag = "planning", request_body = MonteCarloRequest,
    responses(JobStarted,
              (status = 400, description = "Bad runs or scenario", body = homeward_wire::ApiError),
              (status = 503, description = "Too many jobs or planner computations running", body = homeward_wire::ApiError)))]
async fn montecarlo(
    State(jobs): State<Jobs>,
    State(Wind(forecast)): State<Wind>,
    State(slots): State<PlannerSlots>,
    Json(req): Json<MonteCarloRequest>,
) -> Result<(StatusCode, Json<JobProgress>), ApiError> {
    let dataset = forecast.current();
    if !(1..=MAX_RUNS).contains(&req.runs) {
        return Err(ApiError::bad_request(format!(
            "runs must be 1..={MAX_RUNS}, got {}",
            req.runs
        )));
    }
    // Planning is CPU work: off the async workers, and done before the job starts so a
    // bad scenario is answered with 400.
    let planned = match req.plan.clone() {
        Some(plan_req) => {
            let p = super::plan::run_planner(&slots, move || {
                planned_ensemble(dataset.as_ref(), &plan_req)
            })
            .await?;
            Some(p)
        }
        None => None,
    };
    spawn(&jobs, JobKind::Montecarlo, move |job| {
        // Without a plan, the documented default: the thesis parafoil deployed at 3,000 m,
        // thesis uncertainty set, route planned by the sim scenario itself.
        let (scenario, route) = match planned {
            Some(p) => (p.scenario, Some(p.route)),
            None => (SimScenario::thesis(), None),
        };
        let outcome = (|| -> Result<Option<Ensemble>, String> {
            let kin =
                KinematicParams::identify(&scenario.airframe).map_err(|e| format!("{e:?}"))?;
            let plan = route.unwrap_or_else(|| ReleasePlan::new(&scenario, &kin));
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
                    JobState::Running,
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
                job.report(JobState::Done, 1.0, msg, Some(result));
            }
            Ok(None) => job.report(JobState::Cancelled, 0.0, "cancelled".into(), None),
            Err(e) => job.report(JobState::Failed, 0.0, e, None),
        }
    })
}

/// The wind a simulate job flies in (calm), asked every step: reports progress every 2 % of
/// the run and stops the run when the job is cancelled.
struct JobWind<'a> {
    inner: homeward_planner::wind::ConstantWind,
    job: &'a crate::jobs::Job,
    duration_s: f64,
    reported: std::cell::Cell<f64>,
}

impl homeward_planner::wind::WindField for JobWind<'_> {
    fn wind_at(
        &self,
        t_s: f64,
        lat_deg: f64,
        lon_deg: f64,
        alt_m: f64,
    ) -> homeward_planner::wind::Wind {
        self.job.stop_if_cancelled();
        let done = (t_s / self.duration_s).clamp(0.0, 1.0);
        if done - self.reported.get() >= 0.02 {
            self.reported.set(done);
            self.job.report(
                JobState::Running,
                done,
                format!("{t_s:.0} of {:.0} s simulated", self.duration_s),
                None,
            );
        }
        self.inner.wind_at(t_s, lat_deg, lon_deg, alt_m)
    }
}

/// Longest 6-DOF run the API accepts, simulated seconds.
const MAX_SIMULATE_S: f64 = 3600.0;
/// Shortest integration step accepted, s: below it the run is all rounding error.
const MIN_STEP_S: f64 = 1e-4;
/// Most integration steps of one run: a few seconds of one core.
const MAX_SIMULATE_STEPS: f64 = 2e6;
/// Highest start altitude accepted, m (a balloon's ceiling with margin).
const MAX_START_ALT_M: f64 = 50_000.0;

#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
struct SimulateJob {
    /// `thesis-parafoil`, `navion`, or the text of an airframe TOML file.
    airframe: String,
    #[serde(default = "default_duration")]
    duration_s: f64,
    #[serde(default = "default_alt")]
    alt_m: f64,
    #[serde(default)]
    heading_deg: f64,
    /// Control pulses `CHANNEL:VALUE:START_S:END_S` (channel da, de or dr), e.g. `da:0.1:1:2`.
    #[serde(default)]
    inputs: Vec<String>,
    #[serde(default = "default_step")]
    step_s: f64,
}

fn default_duration() -> f64 {
    60.0
}
fn default_alt() -> f64 {
    1000.0
}
fn default_step() -> f64 {
    0.01
}

/// Start a 6-DOF simulation of an airframe with scripted control pulses
///
/// The CSV time history (as `homeward simulate` writes it) is the job's result.
#[utoipa::path(post, path = "/jobs/simulate", tag = "planning", request_body = SimulateJob,
    responses(JobStarted,
              (status = 400, description = "Bad airframe, duration, step, start or input pulse", body = homeward_wire::ApiError),
              JobsBusy))]
async fn simulate(
    State(jobs): State<Jobs>,
    Json(req): Json<SimulateJob>,
) -> Result<(StatusCode, Json<JobProgress>), ApiError> {
    use homeward_planner::sim::airframe::{NAVION_TOML, THESIS_PARAFOIL_TOML};
    use homeward_planner::sim::time_history::{
        simulate_csv, ControlPulse, InitialCondition, SimulateRequest,
    };
    use homeward_planner::sim::{Airframe, SixDofOptions};

    if !(req.duration_s > 0.0 && req.duration_s <= MAX_SIMULATE_S) {
        return Err(ApiError::bad_request(format!(
            "duration_s must be in (0, {MAX_SIMULATE_S}], got {}",
            req.duration_s
        )));
    }
    if !(MIN_STEP_S..=0.1).contains(&req.step_s) {
        return Err(ApiError::bad_request(format!(
            "step_s must be in [{MIN_STEP_S}, 0.1], got {}",
            req.step_s
        )));
    }
    let steps = req.duration_s / req.step_s;
    if steps > MAX_SIMULATE_STEPS {
        return Err(ApiError::bad_request(format!(
            "duration_s / step_s is {steps:.0} steps; at most {MAX_SIMULATE_STEPS:.0}: take a longer step_s or a shorter duration_s"
        )));
    }
    if !(0.0..=MAX_START_ALT_M).contains(&req.alt_m) {
        return Err(ApiError::bad_request(format!(
            "alt_m must be in [0, {MAX_START_ALT_M}], got {}",
            req.alt_m
        )));
    }
    if !req.heading_deg.is_finite() {
        return Err(ApiError::bad_request("heading_deg must be a finite number"));
    }
    let text = match req.airframe.as_str() {
        "thesis-parafoil" => THESIS_PARAFOIL_TOML,
        "navion" => NAVION_TOML,
        other => other,
    };
    let airframe = Airframe::from_toml_str(text)
        .map_err(|e| ApiError::bad_request(format!("airframe: {e}")))?;
    let pulses = req
        .inputs
        .iter()
        .map(|p| p.parse::<ControlPulse>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| ApiError::bad_request(format!("inputs: {e}")))?;
    if let Some((i, _)) = pulses.iter().enumerate().find(|(_, p)| {
        !(p.value.is_finite() && p.start_s.is_finite() && p.end_s.is_finite())
            || p.end_s < p.start_s
    }) {
        return Err(ApiError::bad_request(format!(
            "inputs: pulse {i} ({:?}): value and times must be finite numbers with START_S <= END_S",
            req.inputs[i]
        )));
    }
    let sim = SimulateRequest {
        initial: InitialCondition::Trim {
            alt_m: req.alt_m,
            heading_deg: req.heading_deg,
        },
        pulses,
        duration_s: req.duration_s,
        options: SixDofOptions {
            step_s: req.step_s,
            ..SixDofOptions::default()
        },
        every: ((0.1 / req.step_s).round() as usize).max(1),
    };
    spawn(&jobs, JobKind::Simulate, move |job| {
        // The run (at most MAX_SIMULATE_STEPS) asks the wind every step: that is where it
        // reports progress and stops when cancelled.
        let wind = JobWind {
            inner: Default::default(),
            job: &job,
            duration_s: sim.duration_s,
            reported: std::cell::Cell::new(0.0),
        };
        match job.run_cancellable(|| simulate_csv(&airframe, &sim, &wind)) {
            None => job.report(JobState::Cancelled, 0.0, "cancelled".into(), None),
            Some(Ok(csv)) => {
                let rows = csv.lines().count().saturating_sub(1);
                job.report(
                    JobState::Done,
                    1.0,
                    format!("{rows} rows of time history"),
                    Some(serde_json::json!({ "csv": csv })),
                )
            }
            Some(Err(e)) => job.report(
                JobState::Failed,
                0.0,
                format!("no initial condition: {e:?}"),
                None,
            ),
        }
    })
}

/// A job's progress, and its result once done
#[utoipa::path(get, path = "/jobs/{id}", tag = "planning", params(("id" = i64, Path, description = "Job id")),
    responses((status = 200, description = "The job", body = JobProgress),
              (status = 404, description = "No such job (or finished long ago)", body = homeward_wire::ApiError)))]
async fn one(State(jobs): State<Jobs>, Path(id): Path<i64>) -> Result<Json<JobProgress>, ApiError> {
    jobs.get(id)
        .map(Json)
        .ok_or_else(|| ApiError::not_found(format!("job {id} does not exist")))
}

/// Cancel a job
#[utoipa::path(delete, path = "/jobs/{id}", tag = "planning",
    params(("id" = i64, Path, description = "Job id")),
    responses((status = 202, description = "Asked to stop"),
              (status = 404, description = "No such job", body = homeward_wire::ApiError),
              (status = 409, description = "Already ended", body = homeward_wire::ApiError)))]
async fn cancel(State(jobs): State<Jobs>, Path(id): Path<i64>) -> Result<StatusCode, ApiError> {
    if jobs.get(id).is_none() {
        return Err(ApiError::not_found(format!("job {id} does not exist")));
    }
    if jobs.cancel(id) {
        Ok(StatusCode::ACCEPTED)
    } else {
        Err(ApiError::conflict(format!("job {id} has already ended")))
    }
}
