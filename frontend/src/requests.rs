//! The console's mutating requests (replay control, mission upload, server plan check):
//! they ask for the server token once per session and forget it when it is refused.

use homeward_wire::{PlanRequest, ReplayControl};
use yew::prelude::*;

use crate::api::{self, ApiFailure};
use crate::flight_feed::{show_until, SharedRef};
use crate::state::{Action, Ui};

/// Keeps (or forgets) the token for the rest of the browser session.
pub fn set_token(dispatch: &UseReducerDispatcher<Ui>, token: Option<String>) {
    crate::session::set_token(token.as_deref());
    dispatch.dispatch(Action::Token(token));
}

/// The session token, asking for it once (a browser prompt) when there is none.
pub fn ensure_token(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) -> Option<String> {
    if let Some(t) = &ui.token {
        return Some(t.clone());
    }
    let entered = web_sys::window()
        .and_then(|w| {
            w.prompt_with_message("Server access token (printed by homeward at start)")
                .ok()
        })
        .flatten()
        .map(|t| t.trim().to_string())
        .filter(|t| !t.is_empty());
    set_token(dispatch, entered.clone());
    entered
}

/// After a failed mutating request: forget a rejected token so the next try asks again.
pub fn failed(e: ApiFailure, dispatch: &UseReducerDispatcher<Ui>) -> String {
    if matches!(e, ApiFailure::Unauthorized(_)) {
        set_token(dispatch, None);
    }
    e.to_string()
}

/// Sends a replay control. When the replay (re)starts or seeks, the shown tracks are cut
/// back to the replay position so that the replayed fixes grow them again.
pub fn replay(
    ui: &Ui,
    dispatch: &UseReducerDispatcher<Ui>,
    shared: &SharedRef,
    control: ReplayControl,
) {
    let (Some(id), Some(token)) = (ui.flight_id, ensure_token(ui, dispatch)) else {
        return;
    };
    let restart = match &control {
        ReplayControl::Seek { .. } => true,
        ReplayControl::Play { .. } => !ui.replay.as_ref().is_some_and(|r| r.playing),
        _ => false,
    };
    let (dispatch, shared) = (dispatch.clone(), shared.clone());
    wasm_bindgen_futures::spawn_local(async move {
        match api::replay(id, &control, &token).await {
            Ok(r) => {
                let first = shared.borrow().flight_start_ms;
                dispatch.dispatch(Action::Replay(r.clone()));
                if let (true, Some(first)) = (restart, first) {
                    show_until(shared, dispatch, id, first + r.position_ms).await;
                }
            }
            Err(e) => {
                let m = failed(e, &dispatch);
                dispatch.dispatch(Action::Error(format!("replay: {m}")));
            }
        }
    });
}

/// What a request about the console's scenario needs: the token (asked for if missing) and
/// the scenario as TOML; a scenario that cannot be written is reported through `failed`.
fn token_and_scenario(
    ui: &Ui,
    dispatch: &UseReducerDispatcher<Ui>,
    failed: impl Fn(String) -> Action,
) -> Option<(String, String)> {
    let token = ensure_token(ui, dispatch)?;
    match ui.inputs.scenario_toml() {
        Ok(t) => Some((token, t)),
        Err(e) => {
            dispatch.dispatch(failed(format!("cannot write the scenario: {e}")));
            None
        }
    }
}

/// Asks the server to plan the same scenario and compares its answer with the browser's.
pub fn check_with_server(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) {
    let Some((token, scenario_toml)) =
        token_and_scenario(ui, dispatch, |m| Action::ServerCheck(Err(m)))
    else {
        return;
    };
    // Kept with the flight shown: live planning then predicts it on this plan.
    let request = PlanRequest {
        scenario_toml,
        wind_file: Some(ui.inputs.wind_text.clone()),
        flight_id: ui.flight_id,
    };
    let (view, dispatch) = (ui.plan.clone(), dispatch.clone());
    wasm_bindgen_futures::spawn_local(async move {
        let r = match api::plan(&request, &token).await {
            Ok(geojson) => crate::server_check::compare(&view, &geojson)
                .ok_or_else(|| "the server's plan has no deployment or mission".to_string()),
            Err(e) => Err(failed(e, &dispatch)),
        };
        dispatch.dispatch(Action::ServerCheck(r));
    });
}

pub fn upload(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) {
    let Some(id) = ui.flight_id else {
        dispatch.dispatch(Action::Error("mission: no flight to upload to".into()));
        return;
    };
    let Some(token) = ensure_token(ui, dispatch) else {
        return;
    };
    let Some(request) = crate::plan::mission_request(&ui.plan) else {
        dispatch.dispatch(Action::Error("mission: the plan has no mission".into()));
        return;
    };
    dispatch.dispatch(Action::UploadStarted(ui.plan.waypoints.clone()));
    let dispatch = dispatch.clone();
    wasm_bindgen_futures::spawn_local(async move {
        let r = api::mission(id, &request, &token).await;
        let r = r.map_err(|e| failed(e, &dispatch));
        dispatch.dispatch(Action::UploadDone(r));
    });
}

/// Imports a recorded flight file and shows it (`select` loads the new flight).
pub fn import_flight(
    ui: &Ui,
    dispatch: &UseReducerDispatcher<Ui>,
    file: web_sys::File,
    select: Callback<Option<i64>>,
) {
    let Some(token) = ensure_token(ui, dispatch) else {
        return;
    };
    let dispatch = dispatch.clone();
    wasm_bindgen_futures::spawn_local(async move {
        let name = file.name();
        match api::import(&name, file, &token).await {
            Ok(summary) => {
                dispatch.dispatch(Action::Notice(format!(
                    "imported {name}: {} fixes as flight {}",
                    summary.fixes, summary.flight_id
                )));
                select.emit(Some(summary.flight_id));
            }
            Err(e) => {
                let m = failed(e, &dispatch);
                dispatch.dispatch(Action::Error(format!("import: {m}")));
            }
        }
    });
}

/// Plans every launch hour from the console's launch time on the server's forecast, with
/// the console's scenario; the answer comes back as the job's live progress.
pub fn plan_window(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) {
    let Some((token, scenario_toml)) = token_and_scenario(ui, dispatch, Action::WindowFailed)
    else {
        return;
    };
    let iso = |ms: i64| -> String {
        js_sys::Date::new(&(ms as f64).into())
            .to_iso_string()
            .into()
    };
    let from_ms = ui.inputs.launch_time_ms;
    let request = homeward_wire::WindowRequest {
        scenario_toml,
        from: iso(from_ms),
        to: iso(from_ms + (i64::from(ui.window.hours) - 1) * 3_600_000),
        step_s: 3600,
    };
    let dispatch = dispatch.clone();
    wasm_bindgen_futures::spawn_local(async move {
        match api::window(&request, &token).await {
            Ok(job) => {
                dispatch.dispatch(Action::WindowStarted(job.job_id));
                // Read the job until it ends: its answer does not depend on the live stream.
                loop {
                    crate::live::gloo_timers_sleep(300).await;
                    match api::job(job.job_id).await {
                        Ok(p) => {
                            let done = p.state.is_finished();
                            dispatch.dispatch(Action::WindowProgress(p));
                            if done {
                                break;
                            }
                        }
                        Err(e) => {
                            let m = failed(e, &dispatch);
                            dispatch.dispatch(Action::WindowFailed(format!("window: {m}")));
                            break;
                        }
                    }
                }
            }
            Err(e) => {
                let m = failed(e, &dispatch);
                dispatch.dispatch(Action::WindowFailed(format!("window: {m}")));
            }
        }
    });
}

/// Plans one launch hour of the window on the server's forecast (the browser has only its
/// own wind source) and shows that plan.
pub fn plan_window_hour(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>, launch_ms: i64) {
    let Some(token) = ensure_token(ui, dispatch) else {
        return;
    };
    let mut scenario = ui.inputs.scenario();
    scenario.wind = homeward_planner::scenario::WindSpec::File {
        path: "server forecast".into(),
        format: homeward_planner::scenario::WindFormat::Gfs,
        hours_after_run: None,
        launch_time: Some(
            js_sys::Date::new(&(launch_ms as f64).into())
                .to_iso_string()
                .into(),
        ),
    };
    let scenario_toml = match toml::to_string(&scenario) {
        Ok(t) => t,
        Err(e) => {
            dispatch.dispatch(Action::WindowFailed(format!(
                "cannot write the scenario: {e}"
            )));
            return;
        }
    };
    let request = PlanRequest {
        scenario_toml,
        wind_file: None,
        flight_id: None,
    };
    let target = (ui.inputs.target_lat_deg, ui.inputs.target_lon_deg);
    let dispatch = dispatch.clone();
    wasm_bindgen_futures::spawn_local(async move {
        match api::plan(&request, &token).await {
            Ok(geojson) => {
                let view = crate::geojson::plan_view(&geojson, target);
                dispatch.dispatch(Action::WindowPlan(launch_ms, std::rc::Rc::new(view)));
            }
            Err(e) => {
                let m = failed(e, &dispatch);
                dispatch.dispatch(Action::WindowFailed(format!("plan of that hour: {m}")));
            }
        }
    });
}
