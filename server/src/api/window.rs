//! `POST /api/jobs/window`: the launch window (as `homeward window`) on the server's
//! forecast, as a cancellable job: one launch time planned at a time, progress over the
//! live stream, the entries as the result.

use std::str::FromStr;

use axum::extract::State;
use axum::http::StatusCode;
use homeward_planner::scenario::{parse_launch_time, Scenario};
use homeward_planner::window::{launch_times, plan_window};
use homeward_wire::{JobKind, JobProgress, JobState, WindowRequest, WindowResult};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::extract::Json;
use super::responses::{BadScenario, JobStarted, JobsBusy};
use super::state::{AppState, Wind};
use super::ApiError;
use crate::jobs::Jobs;
use crate::window::{check_launches, launch};

/// Most launch times in one window (a week at hourly steps).
pub const MAX_LAUNCHES: usize = 24 * 7;

pub fn writes() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(window))
}

/// Plan every launch time of a window on the server's forecast
///
/// The result is a `WindowResult`: the forecast used and one `WindowLaunch` per launch time.
#[utoipa::path(post, path = "/jobs/window", tag = "planning", request_body = WindowRequest,
    responses(JobStarted,
              BadScenario,
              (status = 409, description = "No forecast loaded", body = homeward_wire::ApiError),
              JobsBusy))]
async fn window(
    State(jobs): State<Jobs>,
    State(Wind(forecast)): State<Wind>,
    Json(req): Json<WindowRequest>,
) -> Result<(StatusCode, Json<JobProgress>), ApiError> {
    let Some(ds) = forecast.current() else {
        return Err(ApiError::conflict(
            "no forecast is loaded: fetch one (homeward wind fetch --around LAT,LON) or start homeward with --wind FILE.grib2",
        ));
    };
    let scenario = Scenario::from_str(&req.scenario_toml)
        .map_err(|e| ApiError::bad_request(format!("scenario_toml: {e}")))?;
    super::plan::shipped_airframe_only(&scenario)?;
    let time = |name: &str, t: &str| {
        parse_launch_time(t).map_err(|e| ApiError::bad_request(format!("{name}: {e}")))
    };
    let (from, to) = (time("from", &req.from)?, time("to", &req.to)?);
    if !(60..=86_400).contains(&req.step_s) {
        return Err(ApiError::bad_request(format!(
            "step_s must be 60..=86400, got {}",
            req.step_s
        )));
    }
    if to < from {
        return Err(ApiError::bad_request("to is before from"));
    }
    let launches = launch_times(from, to, req.step_s);
    if launches.len() > MAX_LAUNCHES {
        return Err(ApiError::bad_request(format!(
            "{} launch times; at most {MAX_LAUNCHES} in one window",
            launches.len()
        )));
    }
    check_launches(&ds.gfs, &launches, &ds.source).map_err(ApiError::bad_request)?;
    super::jobs::spawn(&jobs, JobKind::Window, move |job| {
        let n = launches.len();
        let mut entries = Vec::with_capacity(n);
        for (k, &t) in launches.iter().enumerate() {
            if job.cancelled() {
                job.report(JobState::Cancelled, 0.0, "cancelled".into(), None);
                return;
            }
            entries.extend(plan_window(
                &scenario,
                ds.gfs.as_ref(),
                ds.gfs.run_unix_s(),
                &[t],
            ));
            job.report(
                JobState::Running,
                (k + 1) as f64 / n as f64,
                format!("{} of {n} launch times", k + 1),
                None,
            );
        }
        let go = entries.iter().filter(|e| e.reachable).count();
        let result = WindowResult {
            forecast: ds.info(),
            entries: entries.iter().map(launch).collect(),
        };
        job.report(
            JobState::Done,
            1.0,
            format!("{go} of {n} launch times reach the target"),
            serde_json::to_value(result).ok(),
        );
    })
}
