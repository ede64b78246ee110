//! `POST /api/flights/{id}/mission`: send a plan to the autopilot (parameters, target as
//! home, waypoints), read each back, compare; refused unless the autopilot is connected and
//! in PRELAUNCH.

use axum::extract::State;
use axum::http::StatusCode;
use homeward_wire::{JobKind, JobState, LiveMessage, MissionRequest, MissionResult, Phase};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::extract::{Json, Path};
use super::responses::{FlightId, NoFlight};
use super::state::{AppState, Autopilot};
use super::ApiError;
use crate::jobs::Jobs;
use crate::links::health::Health;
use crate::live::Hub;
use crate::mission::{self, MissionClient, MissionError};
use crate::store::{now_ms, Store};

/// The autopilot link counts as down when nothing arrived for this long.
const LINK_STALE_MS: i64 = 5_000;
/// Whole-protocol attempts before the upload is reported failed.
const MAX_ATTEMPTS: u32 = 3;

pub fn writes() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(upload))
}

/// Send a plan to the autopilot: parameters (PARAM_SET), target (as home), waypoints (mission protocol), each read back and compared
#[utoipa::path(post, path = "/flights/{id}/mission", tag = "mission", request_body = MissionRequest,
    params(FlightId),
    responses((status = 200, description = "Sent and read back identical", body = MissionResult),
              (status = 400, description = "Bad waypoints, target or parameter", body = homeward_wire::ApiError),
              NoFlight,
              (status = 409, description = "No autopilot link, link down, not in PRELAUNCH, or another upload running", body = homeward_wire::ApiError),
              (status = 502, description = "The autopilot did not take the plan, or read it back different", body = homeward_wire::ApiError)))]
async fn upload(
    State(app): State<AppState>,
    Path(id): Path<i64>,
    Json(req): Json<MissionRequest>,
) -> Result<Json<MissionResult>, ApiError> {
    send(&app, id, req).await.map(Json)
}

/// The upload as the endpoint runs it, for the server's own callers too (the demo uploads
/// its plan this way, as the console would).
pub(crate) async fn send(
    app: &AppState,
    id: i64,
    req: MissionRequest,
) -> Result<MissionResult, ApiError> {
    use axum::extract::FromRef;
    let (store, hub, health, jobs, autopilot) = (
        Store::from_ref(app),
        Hub::from_ref(app),
        Health::from_ref(app),
        Jobs::from_ref(app),
        Autopilot::from_ref(app),
    );
    mission::validate_request(&req).map_err(|e| ApiError::bad_request(e.to_string()))?;
    super::flights::require_flight(&store, id).await?;
    let Some(uplink) = autopilot.uplink.clone() else {
        return Err(ApiError::conflict(
            "no autopilot link is configured (start homeward with --autopilot PATH[:BAUD])",
        ));
    };
    let health = health
        .get(crate::links::autopilot::LINK)
        .unwrap_or_default();
    let age_ms = health.last_rx_ms.map(|t| now_ms() - t);
    if !health.connected || age_ms.is_none_or(|a| a > LINK_STALE_MS) {
        let since = age_ms.map_or("never heard from".to_string(), |a| {
            format!("silent for {:.1} s", a as f64 / 1000.0)
        });
        return Err(ApiError::conflict(format!(
            "the autopilot link is down ({since}): mission not sent"
        )));
    }
    match autopilot.latest_status.get() {
        Some(s) if s.phase == Phase::PRELAUNCH => {}
        Some(s) => {
            return Err(ApiError::conflict(format!(
                "the autopilot is in {}: missions are uploaded only in PRELAUNCH",
                s.phase
            )))
        }
        None => {
            return Err(ApiError::conflict(
                "the autopilot has not reported its phase yet",
            ))
        }
    }
    let Ok(_guard) = autopilot.lock.try_lock() else {
        return Err(ApiError::conflict("another mission upload is in progress"));
    };

    let job = jobs.start(JobKind::MissionUpload)?;
    let n = req.waypoints.len();
    let event = |kind: &'static str, message: String| {
        let (store, hub) = (store.clone(), hub.clone());
        async move {
            if let Ok(event) = store.add_event(id, now_ms(), kind, &message).await {
                hub.publish(&LiveMessage::Event { event });
            }
        }
    };
    let names: Vec<&str> = req.params.iter().map(|p| p.name.as_str()).collect();
    event(
        "mission_attempt",
        format!(
            "uploading {n} waypoints{}{}",
            if req.target.is_some() {
                ", the target"
            } else {
                ""
            },
            if names.is_empty() {
                String::new()
            } else {
                format!(", parameters {}", names.join(" "))
            }
        ),
    )
    .await;
    let progress = |done: usize, of: usize| {
        job.report(
            JobState::Running,
            done as f64 / of as f64,
            format!("item {done} of {of}"),
            None,
        );
    };

    let mut client = MissionClient::new(&uplink, &autopilot.signer);
    // A vehicle that gave up on a stalled upload no longer answers items: after a timeout the
    // whole protocol starts again from MISSION_COUNT (a new attempt, recorded as an event),
    // keeping what was learnt about the link.
    let mut attempt = 1;
    let outcome = loop {
        match client.send_plan(&req, &progress).await {
            Err(e @ MissionError::Timeout { .. }) if attempt < MAX_ATTEMPTS => {
                attempt += 1;
                event(
                    "mission_attempt",
                    format!("attempt {attempt} of {MAX_ATTEMPTS} after: {e}"),
                )
                .await;
            }
            other => break other,
        }
    };
    let q = &client.quality;
    let result = match outcome {
        Ok(back) => {
            let differ = back.differences();
            let message = if differ.is_empty() {
                format!(
                    "{n} waypoints{} and {} parameters sent and read back identical ({} retries, timeout {} ms)",
                    if back.target.is_some() { ", the target" } else { "" },
                    back.params.len(),
                    q.retries,
                    q.timeout().as_millis()
                )
            } else {
                format!("parameters differ on read-back: {}", differ.join("; "))
            };
            MissionResult {
                ok: differ.is_empty(),
                frames_sent: q.sent,
                retries: q.retries,
                read_back: back.mission,
                params: back.params,
                target: back.target,
                message,
            }
        }
        Err(e) => MissionResult {
            ok: false,
            frames_sent: q.sent,
            retries: q.retries,
            read_back: Vec::new(),
            params: Vec::new(),
            target: None,
            message: e.to_string(),
        },
    };
    let json = serde_json::to_string(&req.waypoints).unwrap_or_default();
    store
        .add_mission_upload(id, now_ms(), &json, &result)
        .await?;
    event("mission_result", result.message.clone()).await;
    job.report(
        if result.ok {
            JobState::Done
        } else {
            JobState::Failed
        },
        1.0,
        result.message.clone(),
        serde_json::to_value(&result).ok(),
    );
    if result.ok {
        Ok(result)
    } else {
        Err(ApiError {
            status: StatusCode::BAD_GATEWAY,
            message: result.message,
        })
    }
}
