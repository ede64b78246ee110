//! The console's root component: the map, and the panels around it (layers and legend,
//! planning, flight, flights and replay, mission). View state lives in one reducer; the
//! Leaflet map and the live tracks live in `Shared`, outside Yew's render cycle.

use std::cell::RefCell;
use std::rc::Rc;

use homeward_wire::{
    AutopilotStatus, Fix, Flight, FlightEvent, JobProgress, LinkHealth, LiveMessage,
    LivePrediction, MissionRequest, MissionResult, ReplayControl, ReplayState,
};
use wasm_bindgen::JsCast;
use yew::prelude::*;

use crate::api::{self, ApiFailure};
use crate::map_view::{LayerId, MapView, LEGEND};
use crate::panels;
use crate::plan::{self, PlanInputs, PlanView};
use crate::telemetry::{self, FlightState};
use crate::tiles::TileSource;
use crate::units::Units;
use crate::{live, session};

/// Where a map click puts things.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClickMode {
    Target,
    Launch,
    Nothing,
}

/// A mission upload as the panel shows it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Upload {
    pub running: bool,
    /// Fraction reported by the server's upload job.
    pub progress: f64,
    pub message: String,
    pub sent: Vec<homeward_wire::Waypoint>,
    pub result: Option<MissionResult>,
}

/// Everything the panels render.
#[derive(Clone, PartialEq)]
pub struct Ui {
    pub units: Units,
    pub inputs: PlanInputs,
    pub plan: Rc<PlanView>,
    pub plan_ms: f64,
    /// Index into `plan.corridor_alts_m`, or `None` for all corridors.
    pub corridor: Option<usize>,
    pub visible: Vec<(LayerId, bool)>,
    pub click: ClickMode,
    pub map_ready: bool,
    pub tiles: String,
    pub connected: bool,
    pub flights: Vec<Flight>,
    /// Follow the newest flight (true) or stay on the one picked in the list.
    pub follow_newest: bool,
    pub flight_id: Option<i64>,
    pub fixes: usize,
    pub last: Option<Fix>,
    pub state: FlightState,
    /// (time s since first fix, alt m) for the altitude chart, decimated.
    pub alt_series: Vec<(f64, f64)>,
    /// Winds measured on the ascent from the tracker fixes, (alt_m, east, north).
    pub measured_winds: Rc<Vec<(f64, f64, f64)>>,
    pub first_fix_ms: Option<i64>,
    pub status: Option<AutopilotStatus>,
    pub links: Vec<LinkHealth>,
    pub prediction: Option<LivePrediction>,
    pub events: Vec<FlightEvent>,
    /// Launch, burst and landing found in the loaded track (for the seek bar).
    pub phase_events: Vec<FlightEvent>,
    /// First to last fix of the loaded track, ms.
    pub flight_span_ms: i64,
    pub replay: Option<ReplayState>,
    pub replay_speed: f64,
    pub token: Option<String>,
    pub upload: Upload,
    /// Uploads finished this session (successful or not).
    pub uploads_done: u32,
    pub notice: String,
    pub now_ms: i64,
    /// The last in-browser Monte Carlo: (runs, CEP50 m) or what went wrong.
    pub monte_carlo: Option<Result<(usize, f64), String>>,
    /// The last comparison with the server's plan.
    pub server_check: Option<Result<crate::server_check::ServerCheck, String>>,
}

impl Default for Ui {
    /// The example plan, launching at the next whole hour.
    fn default() -> Self {
        const HOUR_MS: f64 = 3_600_000.0;
        Self {
            units: Units::Metric,
            inputs: PlanInputs {
                launch_time_ms: ((js_sys::Date::now() / HOUR_MS).ceil() * HOUR_MS) as i64,
                ..PlanInputs::default()
            },
            plan: Rc::new(PlanView::default()),
            plan_ms: 0.0,
            corridor: None,
            visible: LEGEND.iter().map(|(id, _, _)| (*id, true)).collect(),
            click: ClickMode::Target,
            map_ready: false,
            tiles: String::new(),
            connected: false,
            flights: Vec::new(),
            follow_newest: true,
            flight_id: None,
            fixes: 0,
            last: None,
            state: FlightState::default(),
            alt_series: Vec::new(),
            measured_winds: Rc::new(Vec::new()),
            first_fix_ms: None,
            status: None,
            links: Vec::new(),
            prediction: None,
            events: Vec::new(),
            phase_events: Vec::new(),
            flight_span_ms: 0,
            replay: None,
            replay_speed: 10.0,
            token: session::token(),
            upload: Upload::default(),
            uploads_done: 0,
            notice: String::new(),
            now_ms: 0,
            monte_carlo: None,
            server_check: None,
        }
    }
}

pub enum Action {
    ToggleUnits,
    Edit(Rc<dyn Fn(&mut PlanInputs)>),
    MapClick(f64, f64),
    SetClick(ClickMode),
    Planned(Rc<PlanView>, f64),
    Corridor(Option<usize>),
    Toggle(LayerId),
    MapReady(String),
    Connected(bool),
    Flights(Vec<Flight>),
    Select(i64),
    FollowNewest,
    Shown(i64),
    Telemetry {
        fixes: usize,
        last: Option<Fix>,
        state: FlightState,
        alt_series: Vec<(f64, f64)>,
        first_fix_ms: Option<i64>,
        measured_winds: Option<Vec<(f64, f64, f64)>>,
    },
    Status(AutopilotStatus),
    Link(LinkHealth),
    Prediction(LivePrediction),
    Event(FlightEvent),
    Events(Vec<FlightEvent>),
    Phases(Vec<FlightEvent>, i64),
    Job(JobProgress),
    Replay(ReplayState),
    ReplaySpeed(f64),
    Token(Option<String>),
    UploadStarted(Vec<homeward_wire::Waypoint>),
    UploadDone(Result<MissionResult, String>),
    Notice(String),
    Tick(i64),
    MonteCarlo(Result<(usize, f64), String>),
    ServerCheck(Result<crate::server_check::ServerCheck, String>),
}

impl Reducible for Ui {
    type Action = Action;

    fn reduce(self: Rc<Self>, action: Action) -> Rc<Self> {
        let mut s = (*self).clone();
        match action {
            Action::ToggleUnits => s.units = s.units.toggled(),
            Action::Edit(f) => f(&mut s.inputs),
            Action::MapClick(lat, lon) => match s.click {
                ClickMode::Target => {
                    s.inputs.target_lat_deg = lat;
                    s.inputs.target_lon_deg = lon;
                    s.inputs.waypoint_moves.clear();
                }
                ClickMode::Launch => {
                    s.inputs.launch_lat_deg = lat;
                    s.inputs.launch_lon_deg = lon;
                    s.inputs.waypoint_moves.clear();
                }
                ClickMode::Nothing => return self,
            },
            Action::SetClick(m) => s.click = m,
            Action::Planned(p, ms) => {
                if s.corridor.is_some_and(|i| i >= p.corridor_alts_m.len()) {
                    s.corridor = None;
                }
                s.plan = p;
                s.plan_ms = ms;
            }
            Action::Corridor(c) => s.corridor = c,
            Action::Toggle(id) => {
                for (i, v) in s.visible.iter_mut() {
                    if *i == id {
                        *v = !*v;
                    }
                }
            }
            Action::MapReady(tiles) => {
                s.map_ready = true;
                s.tiles = tiles;
            }
            Action::Connected(c) => s.connected = c,
            Action::Flights(f) => s.flights = f,
            Action::Select(id) => {
                s.follow_newest = false;
                s.flight_id = Some(id);
            }
            Action::FollowNewest => s.follow_newest = true,
            Action::Shown(id) => {
                if s.flight_id != Some(id) {
                    s.events.clear();
                    s.status = None;
                    s.prediction = None;
                    s.replay = None;
                }
                s.flight_id = Some(id);
            }
            Action::Telemetry {
                fixes,
                last,
                state,
                alt_series,
                first_fix_ms,
                measured_winds,
            } => {
                if let Some(w) = measured_winds {
                    s.measured_winds = Rc::new(w);
                }
                s.fixes = fixes;
                s.last = last;
                s.state = state;
                s.alt_series = alt_series;
                s.first_fix_ms = first_fix_ms;
            }
            Action::Status(st) => s.status = Some(st),
            Action::Link(h) => match s.links.iter_mut().find(|l| l.link == h.link) {
                Some(l) => *l = h,
                None => s.links.push(h),
            },
            Action::Prediction(p) => s.prediction = Some(p),
            Action::Event(e) => {
                if Some(e.flight_id) == s.flight_id && !s.events.iter().any(|x| x.id == e.id) {
                    s.events.push(e);
                }
            }
            Action::Events(e) => s.events = e,
            Action::Phases(e, span) => {
                s.phase_events = e;
                s.flight_span_ms = span;
            }
            Action::Job(j) => {
                if j.kind == "mission_upload" {
                    s.upload.progress = j.progress;
                    s.upload.message = j.message;
                }
            }
            Action::Replay(r) => {
                s.replay_speed = if r.speed > 0.0 {
                    r.speed
                } else {
                    s.replay_speed
                };
                s.replay = Some(r);
            }
            Action::ReplaySpeed(v) => s.replay_speed = v,
            Action::Token(t) => {
                session::set_token(t.as_deref());
                s.token = t;
            }
            Action::UploadStarted(sent) => {
                s.upload = Upload {
                    running: true,
                    sent,
                    message: "uploading…".into(),
                    ..Upload::default()
                };
            }
            Action::UploadDone(r) => {
                s.upload.running = false;
                s.uploads_done += 1;
                match r {
                    Ok(m) => {
                        s.upload.progress = 1.0;
                        s.upload.message = m.message.clone();
                        s.upload.result = Some(m);
                    }
                    Err(e) => s.upload.message = e,
                }
            }
            Action::Notice(n) => s.notice = n,
            Action::Tick(t) => s.now_ms = t,
            Action::MonteCarlo(r) => s.monte_carlo = Some(r),
            Action::ServerCheck(r) => s.server_check = Some(r),
        }
        Rc::new(s)
    }
}

/// What lives outside the render cycle: the map and the flight it shows.
pub struct Shared {
    pub map: Option<MapView>,
    pub flight_id: Option<i64>,
    pub follow_newest: bool,
    /// The flight picked in the list (when not following the newest).
    pub selected: Option<i64>,
    /// A track load is in flight; live fixes wait in `pending` until it lands.
    pub loading: bool,
    pub pending: Vec<(String, Fix)>,
    pub target: (f64, f64),
    pub tracker: Vec<Fix>,
    /// Time of the shown flight's first fix (replay positions count from it).
    pub flight_start_ms: Option<i64>,
}

pub type SharedRef = Rc<RefCell<Shared>>;

/// Sources whose tracks the console draws.
const SOURCES: [&str; 2] = ["tracker", "autopilot"];

/// Descents flown by the in-browser Monte Carlo.
const MONTE_CARLO_RUNS: usize = 50;

/// Most points of the altitude chart.
const CHART_POINTS: usize = 400;

/// The measured winds are re-estimated every this many tracker fixes.
const WIND_EVERY_FIXES: usize = 30;

/// Recomputes the flight panel's numbers after the tracker fixes changed.
/// `all` re-estimates the measured winds too (a whole track changed), otherwise they are
/// refreshed every `WIND_EVERY_FIXES` fixes.
fn publish(shared: &Shared, dispatch: &UseReducerDispatcher<Ui>, all: bool) {
    let fixes = &shared.tracker;
    let first = fixes.first().map(|f| f.time_ms);
    let series = crate::charts::altitude_series(fixes, CHART_POINTS);
    let measured_winds = (all || fixes.len().is_multiple_of(WIND_EVERY_FIXES))
        .then(|| telemetry::ascent_winds(fixes));
    dispatch.dispatch(Action::Telemetry {
        fixes: fixes.len(),
        last: fixes.last().cloned(),
        state: telemetry::flight_state(fixes, Some(shared.target)),
        alt_series: series,
        first_fix_ms: shared.flight_start_ms.or(first),
        measured_winds,
    });
}

/// Loads the flight to show (the newest, or the one picked) and draws its tracks, then
/// the live fixes that arrived meanwhile. For the flight already shown it asks only for
/// what is newer than the last fix: the gap a reconnect left.
pub async fn load_flight(shared: SharedRef, dispatch: UseReducerDispatcher<Ui>) {
    shared.borrow_mut().loading = true;
    let flights = api::flights().await.unwrap_or_default();
    dispatch.dispatch(Action::Flights(flights.clone()));
    let wanted = {
        let s = shared.borrow();
        if s.follow_newest {
            flights.iter().max_by_key(|f| f.id).map(|f| f.id)
        } else {
            s.selected
        }
    };
    let Some(id) = wanted else {
        let again = {
            let mut s = shared.borrow_mut();
            s.loading = false;
            !s.pending.is_empty()
        };
        // Fixes arrived while we found no flight: their flight exists now, look again.
        if again {
            wasm_bindgen_futures::spawn_local(load_flight(shared.clone(), dispatch.clone()));
        }
        return;
    };
    let same = shared.borrow().flight_id == Some(id);
    let mut tracks = Vec::new();
    for source in SOURCES {
        let from_ms = if same {
            let s = shared.borrow();
            let last = if source == "tracker" {
                s.tracker.last().map(|f| f.time_ms)
            } else {
                None
            };
            last.map(|t| t + 1)
        } else {
            None
        };
        let fixes = api::track(id, source, from_ms, None)
            .await
            .map(|t| t.fixes)
            .unwrap_or_default();
        tracks.push((source, from_ms, fixes));
    }
    let events = api::events(id).await.unwrap_or_default();
    let first_ms = tracks
        .iter()
        .filter(|t| t.1.is_none())
        .filter_map(|t| t.2.first().map(|f| f.time_ms))
        .min();
    let mut s = shared.borrow_mut();
    s.loading = false;
    let pending = std::mem::take(&mut s.pending);
    let new_flight = s.flight_id != Some(id);
    s.flight_id = Some(id);
    if new_flight {
        s.tracker.clear();
        if let Some(m) = s.map.as_mut() {
            m.clear_tracks();
        }
    }
    for (source, from_ms, fixes) in tracks {
        let refill = from_ms.is_some();
        let merged = if source == "tracker" {
            let last = s.tracker.last().map_or(i64::MIN, |f| f.time_ms);
            let mut all = if refill {
                s.tracker.clone()
            } else {
                Vec::new()
            };
            all.extend(fixes.into_iter().filter(|f| !refill || f.time_ms > last));
            s.tracker = all.clone();
            all
        } else {
            fixes
        };
        if let Some(m) = s.map.as_mut() {
            if !merged.is_empty() {
                m.set_track(source, merged, new_flight);
            }
        }
    }
    if new_flight || s.flight_start_ms.is_none() {
        s.flight_start_ms = first_ms;
    }
    for (source, fix) in pending {
        apply_fix(&mut s, id, &source, fix);
    }
    dispatch.dispatch(Action::Shown(id));
    dispatch.dispatch(Action::Events(events));
    if new_flight {
        let span = match (s.tracker.first(), s.tracker.last()) {
            (Some(a), Some(b)) => b.time_ms - a.time_ms,
            _ => 0,
        };
        dispatch.dispatch(Action::Phases(
            crate::replay_marks::phase_events(&s.tracker),
            span,
        ));
    }
    publish(&s, &dispatch, true);
}

/// Draws one live fix of the shown flight (newer than what is drawn).
fn apply_fix(s: &mut Shared, flight_id: i64, source: &str, fix: Fix) {
    if s.flight_id != Some(flight_id) {
        return;
    }
    if source == "tracker" {
        if s.tracker.last().is_some_and(|l| l.time_ms >= fix.time_ms) {
            return;
        }
        s.tracker.push(fix.clone());
    }
    if let Some(m) = s.map.as_mut() {
        m.push(source, fix);
    }
}

/// Starts showing `flight_id` when it is newer than the shown flight and the console
/// follows the newest (a flight can start with an autopilot status, before any fix).
fn follow_if_newer(shared: &SharedRef, dispatch: &UseReducerDispatcher<Ui>, flight_id: i64) {
    let load = {
        let mut s = shared.borrow_mut();
        let newer = s.follow_newest && s.flight_id.is_none_or(|id| flight_id > id);
        if newer && !s.loading {
            s.loading = true;
            true
        } else {
            false
        }
    };
    if load {
        wasm_bindgen_futures::spawn_local(load_flight(shared.clone(), dispatch.clone()));
    }
}

fn on_live(msg: LiveMessage, shared: &SharedRef, dispatch: &UseReducerDispatcher<Ui>) {
    match msg {
        LiveMessage::Fix {
            flight_id,
            source,
            fix,
        } => {
            let reload = {
                let mut s = shared.borrow_mut();
                if s.loading {
                    s.pending.push((source, fix));
                    false
                } else if s.flight_id == Some(flight_id) {
                    apply_fix(&mut s, flight_id, &source, fix);
                    if source == "tracker" {
                        publish(&s, dispatch, false);
                    }
                    false
                } else if s.follow_newest && s.flight_id.is_none_or(|id| flight_id > id) {
                    s.loading = true;
                    s.pending.push((source, fix));
                    true
                } else {
                    false
                }
            };
            if reload {
                wasm_bindgen_futures::spawn_local(load_flight(shared.clone(), dispatch.clone()));
            }
        }
        LiveMessage::Status { flight_id, status } => {
            if shared.borrow().flight_id == Some(flight_id) {
                dispatch.dispatch(Action::Status(status));
            } else {
                follow_if_newer(shared, dispatch, flight_id);
            }
        }
        LiveMessage::Prediction {
            flight_id,
            prediction,
        } => {
            if shared.borrow().flight_id == Some(flight_id) {
                if let Some(m) = shared.borrow().map.as_ref() {
                    m.set_live_prediction(&prediction);
                }
                dispatch.dispatch(Action::Prediction(prediction));
            }
        }
        LiveMessage::Link { health } => dispatch.dispatch(Action::Link(health)),
        LiveMessage::Event { event } => dispatch.dispatch(Action::Event(event)),
        LiveMessage::Job { job } => {
            if job.kind == "montecarlo" && job.state == "done" {
                if let (Some(r), Some(m)) = (&job.result, shared.borrow().map.as_ref()) {
                    m.set_scatter(&crate::geojson::scatter_points(r));
                }
            }
            dispatch.dispatch(Action::Job(job));
        }
    }
}

fn now_ms() -> i64 {
    js_sys::Date::now() as i64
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
    dispatch.dispatch(Action::Token(entered.clone()));
    entered
}

/// After a failed mutating request: forget a rejected token so the next try asks again.
pub fn failed(e: ApiFailure, dispatch: &UseReducerDispatcher<Ui>) -> String {
    if matches!(e, ApiFailure::Unauthorized(_)) {
        dispatch.dispatch(Action::Token(None));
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
                if restart {
                    let mut s = shared.borrow_mut();
                    if let Some(first) = s.flight_start_ms {
                        let cut = first + r.position_ms;
                        s.tracker.retain(|f| f.time_ms < cut);
                        if let Some(m) = s.map.as_mut() {
                            m.truncate_tracks(cut);
                        }
                        publish(&s, &dispatch, true);
                    }
                }
                dispatch.dispatch(Action::Replay(r))
            }
            Err(e) => {
                let m = failed(e, &dispatch);
                dispatch.dispatch(Action::Notice(format!("replay: {m}")));
            }
        }
    });
}

/// Asks the server to plan the same scenario and compares its answer with the browser's.
pub fn check_with_server(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) {
    let Some(token) = ensure_token(ui, dispatch) else {
        return;
    };
    let (toml, wind) = (ui.inputs.scenario_toml(), ui.inputs.wind_text.clone());
    let (view, dispatch) = (ui.plan.clone(), dispatch.clone());
    wasm_bindgen_futures::spawn_local(async move {
        let r = match api::plan(toml, wind, &token).await {
            Ok(geojson) => crate::server_check::compare(&view, &geojson)
                .ok_or_else(|| "the server's plan has no deployment or mission".to_string()),
            Err(e) => Err(failed(e, &dispatch)),
        };
        dispatch.dispatch(Action::ServerCheck(r));
    });
}

pub fn upload(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) {
    let Some(id) = ui.flight_id else {
        dispatch.dispatch(Action::Notice("mission: no flight to upload to".into()));
        return;
    };
    let Some(token) = ensure_token(ui, dispatch) else {
        return;
    };
    let waypoints = ui.plan.waypoints.clone();
    dispatch.dispatch(Action::UploadStarted(waypoints.clone()));
    let dispatch = dispatch.clone();
    wasm_bindgen_futures::spawn_local(async move {
        let r = api::mission(id, &MissionRequest { waypoints }, &token).await;
        let r = r.map_err(|e| failed(e, &dispatch));
        dispatch.dispatch(Action::UploadDone(r));
    });
}

#[function_component(App)]
pub fn app() -> Html {
    let map_ref = use_node_ref();
    let ui = use_reducer(Ui::default);
    let shared: SharedRef = use_mut_ref(|| Shared {
        map: None,
        flight_id: None,
        follow_newest: true,
        selected: None,
        loading: false,
        pending: Vec::new(),
        target: (0.0, 0.0),
        tracker: Vec::new(),
        flight_start_ms: None,
    })
    .clone();

    // Map (after the tile configuration), live link, clock.
    {
        let (map_ref, dispatch, shared) = (map_ref.clone(), ui.dispatcher(), shared.clone());
        use_effect_with((), move |_| {
            wasm_bindgen_futures::spawn_local(async move {
                let config = api::config().await.unwrap_or_default();
                let tiles = TileSource::from_config(&config);
                let Some(el) = map_ref.cast::<web_sys::HtmlElement>() else {
                    web_sys::console::error_1(&"map element missing".into());
                    return;
                };
                let (d1, d2, d3) = (dispatch.clone(), dispatch.clone(), dispatch.clone());
                let d4 = dispatch.clone();
                let view = MapView::new(
                    el.unchecked_ref(),
                    &tiles,
                    move |lat, lon| {
                        d1.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| {
                            i.target_lat_deg = lat;
                            i.target_lon_deg = lon;
                            i.waypoint_moves.clear();
                        })))
                    },
                    move |lat, lon| {
                        d2.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| {
                            i.launch_lat_deg = lat;
                            i.launch_lon_deg = lon;
                            i.waypoint_moves.clear();
                        })))
                    },
                    move |k, lat, lon| {
                        d4.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| {
                            i.waypoint_moves.retain(|m| m.0 != k);
                            i.waypoint_moves.push((k, lat, lon));
                        })))
                    },
                );
                match view {
                    Ok(v) => {
                        v.on_click(move |lat, lon| d3.dispatch(Action::MapClick(lat, lon)));
                        shared.borrow_mut().map = Some(v);
                        dispatch.dispatch(Action::MapReady(tiles.label().into()));
                    }
                    Err(e) => {
                        web_sys::console::error_2(&"cannot create the map".into(), &e);
                        return;
                    }
                }
                let tick = dispatch.clone();
                let interval = gloo_interval(move || tick.dispatch(Action::Tick(now_ms())));
                std::mem::forget(interval);
                let on_open = {
                    let (shared, dispatch) = (shared.clone(), dispatch.clone());
                    move || {
                        dispatch.dispatch(Action::Connected(true));
                        wasm_bindgen_futures::spawn_local(load_flight(
                            shared.clone(),
                            dispatch.clone(),
                        ));
                    }
                };
                let on_close = {
                    let dispatch = dispatch.clone();
                    move || dispatch.dispatch(Action::Connected(false))
                };
                let on_message = move |msg: LiveMessage| on_live(msg, &shared, &dispatch);
                live::run(on_open, on_close, on_message).await;
            });
        });
    }

    // Replan in the browser whenever an input changes (and once the map exists).
    {
        let (dispatch, shared) = (ui.dispatcher(), shared.clone());
        let inputs = ui.inputs.clone();
        let ready = ui.map_ready;
        use_effect_with((inputs, ready), move |(inputs, ready)| {
            let t0 = js_sys::Date::now();
            let view = plan::compute(inputs);
            let ms = js_sys::Date::now() - t0;
            let mut s = shared.borrow_mut();
            s.target = (inputs.target_lat_deg, inputs.target_lon_deg);
            if *ready {
                if let Some(m) = s.map.as_mut() {
                    m.set_plan(&view, (inputs.launch_lat_deg, inputs.launch_lon_deg));
                }
            }
            dispatch.dispatch(Action::Planned(Rc::new(view), ms));
        });
    }

    // Corridor slider and layer toggles.
    {
        let shared = shared.clone();
        let alt = ui
            .corridor
            .and_then(|i| ui.plan.corridor_alts_m.get(i).copied());
        use_effect_with((alt.map(f64::to_bits), ui.map_ready), move |_| {
            if let Some(m) = shared.borrow_mut().map.as_mut() {
                m.set_corridor_alt(alt);
            }
        });
    }
    {
        let shared = shared.clone();
        use_effect_with((ui.visible.clone(), ui.map_ready), move |(visible, _)| {
            if let Some(m) = shared.borrow().map.as_ref() {
                for (id, v) in visible {
                    m.set_visible(*id, *v);
                }
            }
        });
    }

    let dispatch = ui.dispatcher();
    let select = {
        let (dispatch, shared) = (dispatch.clone(), shared.clone());
        Callback::from(move |id: Option<i64>| {
            {
                let mut s = shared.borrow_mut();
                s.follow_newest = id.is_none();
                s.selected = id;
            }
            match id {
                Some(id) => dispatch.dispatch(Action::Select(id)),
                None => dispatch.dispatch(Action::FollowNewest),
            }
            wasm_bindgen_futures::spawn_local(load_flight(shared.clone(), dispatch.clone()));
        })
    };

    let run_monte_carlo = {
        let (shared, dispatch) = (shared.clone(), dispatch.clone());
        let inputs = ui.inputs.clone();
        let deploy = ui.plan.deploy_alt_m;
        Callback::from(move |_: MouseEvent| {
            let Some(deploy) = deploy else {
                dispatch.dispatch(Action::MonteCarlo(Err("no deployment in the plan".into())));
                return;
            };
            let r = crate::montecarlo::landing_scatter(&inputs, deploy, MONTE_CARLO_RUNS, 1);
            if let (Ok((points, _)), Some(m)) = (&r, shared.borrow().map.as_ref()) {
                m.set_scatter(points);
            }
            dispatch.dispatch(Action::MonteCarlo(r.map(|(p, cep)| (p.len(), cep))));
        })
    };

    let fit_plan = {
        let shared = shared.clone();
        Callback::from(move |_: MouseEvent| {
            if let Some(m) = shared.borrow().map.as_ref() {
                m.fit_plan();
            }
        })
    };
    let fit_descent = {
        let shared = shared.clone();
        Callback::from(move |_: MouseEvent| {
            if let Some(m) = shared.borrow().map.as_ref() {
                m.fit_descent();
            }
        })
    };

    let last = ui.last.as_ref();
    html! {
        <>
            <div id="map" ref={map_ref}></div>
            <div id="status" class="panel"
                data-fixes={ui.fixes.to_string()}
                data-lat={last.map(|f| format!("{:.6}", f.lat_deg)).unwrap_or_default()}
                data-lon={last.map(|f| format!("{:.6}", f.lon_deg)).unwrap_or_default()}
                data-units={ui.units.name()}
                data-map-ready={ui.map_ready.to_string()}
                data-tiles={ui.tiles.clone()}>
                <div class="header">
                    <b>{"Homeward"}</b>
                    <span class={if ui.connected { "link ok" } else { "link down" }}>
                        { if ui.connected { "live" } else { "connecting…" } }
                    </span>
                    <button id="units" onclick={ { let d = dispatch.clone(); move |_| d.dispatch(Action::ToggleUnits) } }>
                        { match ui.units { Units::Metric => "metric → imperial", Units::Imperial => "imperial → metric" } }
                    </button>
                </div>
                <div>{ match ui.flight_id { Some(id) => format!("flight {id}"), None => "no flight yet".into() } }</div>
                <div>{ format!("{} fixes", ui.fixes) }</div>
                if !ui.notice.is_empty() { <div class="notice">{ &ui.notice }</div> }
                { panels::flight::view(&ui) }
            </div>
            <div id="side" class="panel">
                { panels::layers::view(&ui, &dispatch) }
                { panels::planning::view(&ui, &dispatch, [&fit_plan, &fit_descent, &run_monte_carlo]) }
                { panels::flights::view(&ui, &dispatch, &shared, &select) }
                { panels::mission::view(&ui, &dispatch) }
            </div>
        </>
    }
}

/// Calls `f` every second (the link-age clock); lives as long as the page.
fn gloo_interval(f: impl Fn() + 'static) -> wasm_bindgen::closure::Closure<dyn Fn()> {
    let c = wasm_bindgen::closure::Closure::<dyn Fn()>::new(f);
    if let Some(w) = web_sys::window() {
        let _ = w.set_interval_with_callback_and_timeout_and_arguments_0(
            c.as_ref().unchecked_ref(),
            1000,
        );
    }
    c
}
