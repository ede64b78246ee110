//! The console's view state: one reducer holding everything the panels render, and the
//! actions that change it.

use std::rc::Rc;

use homeward_wire::{
    AutopilotStatus, Fix, Flight, FlightEvent, JobKind, JobProgress, LinkHealth, LivePrediction,
    MissionResult, ReplayState,
};
use yew::prelude::*;

use crate::alerts::{self, Alert, AlertKind, Stage};
use crate::map_view::{LayerId, LEGEND};
use crate::plan::PlanView;
use crate::plan_inputs::PlanInputs;
use crate::telemetry::FlightState;
use crate::units::Units;

/// Where a map click puts things.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClickMode {
    Target,
    Launch,
    Nothing,
}

/// The side panel's tabs: planning, flying (mission, payload, chase), replay.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tab {
    Plan,
    Fly,
    Replay,
}

impl Tab {
    pub fn name(self) -> &'static str {
        match self {
            Tab::Plan => "plan",
            Tab::Fly => "fly",
            Tab::Replay => "replay",
        }
    }
}

/// The chase car's position from the browser's Geolocation API.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChaseFix {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub speed_mps: Option<f64>,
    pub time_ms: i64,
}

/// A link is stale after this long without data, ms (the tracker sends every second).
pub const LINK_STALE_MS: i64 = 10_000;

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
    /// (flight id, page time ms) of the last live fix seen per flight.
    pub live_seen: Vec<(i64, i64)>,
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
    /// Highest altitude of the loaded track, m.
    pub top_alt_m: Option<f64>,
    pub replay: Option<ReplayState>,
    pub replay_speed: f64,
    pub token: Option<String>,
    pub upload: Upload,
    /// Uploads finished this session (successful or not).
    pub uploads_done: u32,
    pub notice: String,
    /// The notice reports a failure (shown in red).
    pub notice_error: bool,
    pub now_ms: i64,
    pub tab: Tab,
    /// A phone-sized screen (the flight details start folded).
    pub phone: bool,
    /// The side panel's content is shown (on a phone it is a bottom sheet).
    pub sheet_open: bool,
    pub dark: bool,
    /// Keep the map centred on the payload.
    pub follow: bool,
    pub muted: bool,
    /// Follow this device's position as the chase car.
    pub chase_on: bool,
    pub chase: Option<ChaseFix>,
    /// How far each source is from the primary (`telemetry::apart`).
    pub apart: String,
    /// Every alert this session, oldest first; those from `alerts_shown_from` on are in
    /// the banner.
    pub alerts: Vec<Alert>,
    pub alerts_shown_from: usize,
    /// The banner shows the alerts until then (page clock, ms), then folds into a badge.
    pub banner_until_ms: i64,
    /// Alert sounds played (the page marks it for tests).
    pub beeps: u32,
    /// How far the shown flight has got, for the stage alerts.
    pub stage: Option<Stage>,
    pub unreachable: bool,
    /// Links already reported stale.
    pub stale_links: Vec<String>,
    /// The last in-browser Monte Carlo: (runs, CEP50 m, airframe) or what went wrong.
    pub monte_carlo: Option<Result<(usize, f64, String), String>>,
    /// The last comparison with the server's plan.
    pub server_check: Option<Result<crate::server_check::ServerCheck, String>>,
    /// The wind the server offers as the default source (the demo's forecast), if any.
    pub default_wind: Option<homeward_wire::WindOffer>,
    /// The launch window planned on the server's forecast.
    pub window: LaunchWindow,
}

/// The launch-window job and its answer.
#[derive(Clone, PartialEq, Default)]
pub struct LaunchWindow {
    pub job_id: Option<i64>,
    pub running: bool,
    pub progress: f64,
    pub message: String,
    pub result: Option<homeward_wire::WindowResult>,
    /// Launch hours asked for, from the launch time on.
    pub hours: u32,
    /// The server's plan of the hour last clicked, as shown on the map (launch ms, plan).
    pub plan: Option<(i64, Rc<PlanView>)>,
}

/// An alert stays open in the banner this long, ms (long enough to read it twice), then
/// folds into a badge that reopens it; a new alert opens the banner again.
pub const ALERT_OPEN_MS: i64 = 10_000;

/// A flight counts as live while fixes arrived within this long, ms.
pub const LIVE_WINDOW_MS: i64 = 30_000;

impl Ui {
    /// "live", "replay" or "" for a flight in the list: live fixes within the last
    /// `LIVE_WINDOW_MS`, and a replay of it playing.
    pub fn flight_activity(&self, flight_id: i64) -> &'static str {
        let recent = self
            .live_seen
            .iter()
            .any(|(id, t)| *id == flight_id && self.now_ms - t < LIVE_WINDOW_MS);
        let replaying = self
            .replay
            .as_ref()
            .is_some_and(|r| r.flight_id == flight_id && r.playing);
        match (recent, replaying) {
            (_, true) => "replay",
            (true, false) => "live",
            _ => "",
        }
    }

    /// The header's link word and its class: `live` (green) only while a link delivers
    /// data; a server with no tracker, or a silent or lost one, says so.
    pub fn link_status(&self) -> (&'static str, &'static str) {
        let fresh = |l: &LinkHealth| {
            l.connected
                && l.last_rx_ms
                    .is_some_and(|t| self.now_ms - t < LINK_STALE_MS)
        };
        if !self.connected {
            ("down", "offline")
        } else if self.replay.as_ref().is_some_and(|r| r.playing) {
            ("replay", "replay")
        } else if self.links.iter().any(fresh) {
            ("ok", "live")
        } else if self.links.iter().any(|l| l.connected) {
            ("stale", "no data")
        } else if self.links.is_empty() {
            ("idle", "no tracker")
        } else {
            ("down", "link lost")
        }
    }

    fn alert(&mut self, kind: AlertKind, message: String) {
        self.alerts.push(Alert {
            kind,
            message,
            time_ms: self.now_ms,
        });
        self.banner_until_ms = self.now_ms + ALERT_OPEN_MS;
    }

    /// Whether the banner shows the alerts not dismissed (else a badge, or nothing).
    pub fn alerts_open(&self) -> bool {
        self.alerts.len() > self.alerts_shown_from && self.now_ms < self.banner_until_ms
    }

    /// Moves the flight to `stage`, alerting for each stage passed. Only a return to the
    /// ground before launch (a replay restarting) goes back: a noisy rate read near a
    /// transition must not alert twice.
    fn reach(&mut self, stage: Stage) {
        for kind in alerts::stage_alerts(self.stage, stage) {
            let what = match kind {
                AlertKind::Burst => "Burst: the payload is falling",
                AlertKind::Deployment => "Canopy deployed",
                _ => "Landed",
            };
            let at = self
                .last
                .as_ref()
                .and_then(|f| f.alt_m)
                .map(|a| format!(" at {}", crate::units::altitude(a, self.units)))
                .unwrap_or_default();
            self.alert(kind, format!("{what}{at}"));
        }
        if self.stage.is_none_or(|s| stage > s || stage == 0) {
            self.stage = Some(stage);
        }
    }

    /// The console as it opens at `now_ms`: the example plan launching at the next whole
    /// hour, and the token kept from earlier in the session.
    pub fn opening(now_ms: i64, token: Option<String>) -> Self {
        const HOUR_MS: i64 = 3_600_000;
        let mut ui = Ui {
            token,
            now_ms,
            ..Ui::default()
        };
        ui.inputs.launch_time_ms = (now_ms + HOUR_MS - 1).div_euclid(HOUR_MS) * HOUR_MS;
        ui
    }
}

impl Default for Ui {
    fn default() -> Self {
        Self {
            units: Units::Metric,
            inputs: PlanInputs::default(),
            plan: Rc::new(PlanView::default()),
            plan_ms: 0.0,
            corridor: None,
            visible: LEGEND.iter().map(|(id, _, _)| (*id, true)).collect(),
            click: ClickMode::Target,
            map_ready: false,
            tiles: String::new(),
            connected: false,
            flights: Vec::new(),
            live_seen: Vec::new(),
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
            top_alt_m: None,
            replay: None,
            replay_speed: 10.0,
            token: None,
            upload: Upload::default(),
            uploads_done: 0,
            notice: String::new(),
            notice_error: false,
            now_ms: 0,
            tab: Tab::Plan,
            phone: false,
            sheet_open: true,
            dark: false,
            follow: false,
            muted: false,
            chase_on: false,
            chase: None,
            apart: Default::default(),
            alerts: Vec::new(),
            alerts_shown_from: 0,
            banner_until_ms: 0,
            beeps: 0,
            stage: None,
            unreachable: false,
            stale_links: Vec::new(),
            monte_carlo: None,
            server_check: None,
            default_wind: None,
            window: LaunchWindow {
                hours: 24,
                ..LaunchWindow::default()
            },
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
    LiveSeen(i64, i64),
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
    /// Phase events found in the track, its span (ms) and its highest altitude (m).
    Phases(Vec<FlightEvent>, i64, Option<f64>),
    Job(JobProgress),
    Replay(ReplayState),
    ReplaySpeed(f64),
    Token(Option<String>),
    UploadStarted(Vec<homeward_wire::Waypoint>),
    UploadDone(Result<MissionResult, String>),
    /// The server's default wind source: taken if the panel still has the built-in example.
    DefaultWind(homeward_wire::WindOffer),
    /// The server's default flight (the demo's scenario): taken if the panel's inputs are
    /// still the built-in example's.
    DefaultPlan(homeward_wire::PlanDefaults),
    /// The server's figure for the default canopy's stability ceiling.
    StabilityCeiling(f64),
    Notice(String),
    /// A failure for the status line (red).
    Error(String),
    Tick(i64),
    /// A launch-window job started on the server.
    WindowStarted(i64),
    WindowHours(u32),
    /// The server planned a window hour on its forecast: show that plan.
    WindowPlan(i64, Rc<PlanView>),
    /// The window job as last read from the server.
    WindowProgress(JobProgress),
    WindowFailed(String),
    Tab(Tab),
    Sheet(bool),
    Dark(bool),
    Follow(bool),
    Mute(bool),
    ChaseOn(bool),
    Chase(ChaseFix),
    Apart(String),
    DismissAlerts,
    /// Fold the banner into its badge now, or open it again for `ALERT_OPEN_MS`.
    FoldAlerts,
    OpenAlerts,
    Beeped,
    MonteCarlo(Result<(usize, f64, String), String>),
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
            Action::Connected(c) => {
                if s.connected && !c {
                    s.alert(AlertKind::LinkLost, "Connection to the server lost".into());
                }
                s.connected = c;
            }
            Action::Flights(f) => s.flights = f,
            Action::DefaultPlan(p) => {
                let example = PlanInputs {
                    wind_format: s.inputs.wind_format,
                    wind_text: s.inputs.wind_text.clone(),
                    launch_time_ms: s.inputs.launch_time_ms,
                    stability_ceiling_m: s.inputs.stability_ceiling_m,
                    ..PlanInputs::default()
                };
                if s.inputs == example {
                    s.inputs = s.inputs.with_defaults(&p);
                }
            }
            Action::StabilityCeiling(c) => s.inputs.stability_ceiling_m = Some(c),
            Action::DefaultWind(w) => {
                let format = crate::plan_inputs::wind_format(&w.format);
                if let (Some(f), true) = (
                    format,
                    s.inputs.wind_text == crate::plan_inputs::DEFAULT_WIND_TABLE,
                ) {
                    s.inputs.wind_format = f;
                    s.inputs.wind_text = w.text.clone();
                }
                s.default_wind = Some(w);
            }
            Action::LiveSeen(id, t) => match s.live_seen.iter_mut().find(|x| x.0 == id) {
                Some(x) => x.1 = t,
                None => s.live_seen.push((id, t)),
            },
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
                    s.stage = None;
                    s.unreachable = false;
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
                // The autopilot's phase, when it reports one, is the better witness.
                if s.status.is_none() {
                    if let Some(stage) = alerts::tracker_stage(s.state.phase, s.stage) {
                        s.reach(stage);
                    }
                }
            }
            Action::Status(st) => {
                if let Some(stage) = alerts::autopilot_stage(&st.phase.to_string()) {
                    s.reach(stage);
                }
                s.status = Some(st);
            }
            Action::Link(h) => {
                let was_up = s.links.iter().any(|l| l.link == h.link && l.connected);
                if was_up && !h.connected {
                    let m = format!("The {} link is lost ({})", h.link, h.device);
                    s.alert(AlertKind::LinkLost, m);
                }
                match s.links.iter_mut().find(|l| l.link == h.link) {
                    Some(l) => *l = h,
                    None => s.links.push(h),
                }
            }
            Action::Prediction(p) => {
                let (lat, lon) = (s.inputs.target_lat_deg, s.inputs.target_lon_deg);
                let rings = p
                    .reachable_region
                    .as_ref()
                    .map(crate::geojson::polygon_rings)
                    .unwrap_or_default();
                // The server's verdict on the uploaded target, else the panel's target.
                let reachable = p.target_reachable.or_else(|| {
                    (!rings.is_empty())
                        .then(|| rings.iter().any(|r| alerts::ring_contains(r, lat, lon)))
                });
                if let Some(reachable) = reachable {
                    if !reachable && !s.unreachable {
                        let best = p.best_landing.map_or(String::new(), |b| {
                            format!(": best landing left {:.5}, {:.5}", b.lat_deg, b.lon_deg)
                        });
                        s.alert(
                            AlertKind::Unreachable,
                            format!("The target is outside the region the payload can still reach{best}"),
                        );
                    }
                    s.unreachable = !reachable;
                }
                s.prediction = Some(p);
            }
            Action::Event(e) => {
                if Some(e.flight_id) == s.flight_id && !s.events.iter().any(|x| x.id == e.id) {
                    s.events.push(e);
                }
            }
            Action::Events(e) => s.events = e,
            Action::Phases(e, span, top) => {
                s.phase_events = e;
                s.flight_span_ms = span;
                s.top_alt_m = top;
            }
            Action::Job(j) => {
                if j.kind == JobKind::MissionUpload {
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
            Action::Token(t) => s.token = t,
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
            Action::Notice(n) => {
                s.notice = n;
                s.notice_error = false;
            }
            Action::Error(n) => {
                s.notice = n;
                s.notice_error = true;
            }
            Action::Tick(t) => {
                s.now_ms = t;
                let stale: Vec<String> = s
                    .links
                    .iter()
                    .filter(|l| l.connected && l.last_rx_ms.is_some_and(|r| t - r >= LINK_STALE_MS))
                    .map(|l| l.link.clone())
                    .collect();
                for link in &stale {
                    if !s.stale_links.contains(link) {
                        let secs = LINK_STALE_MS / 1000;
                        s.alert(
                            AlertKind::LinkLost,
                            format!("No data from the {link} for {secs} s"),
                        );
                    }
                }
                s.stale_links = stale;
            }
            Action::Tab(t) => {
                s.tab = t;
                s.sheet_open = true;
            }
            Action::Sheet(open) => s.sheet_open = open,
            Action::Dark(d) => s.dark = d,
            Action::Follow(f) => s.follow = f,
            Action::Mute(m) => s.muted = m,
            Action::ChaseOn(on) => {
                s.chase_on = on;
                if !on {
                    s.chase = None;
                }
            }
            Action::Chase(c) => s.chase = Some(c),
            Action::Apart(a) => s.apart = a,
            Action::DismissAlerts => s.alerts_shown_from = s.alerts.len(),
            Action::FoldAlerts => s.banner_until_ms = s.now_ms,
            Action::OpenAlerts => s.banner_until_ms = s.now_ms + ALERT_OPEN_MS,
            Action::Beeped => s.beeps += 1,
            Action::MonteCarlo(r) => s.monte_carlo = Some(r),
            Action::ServerCheck(r) => s.server_check = Some(r),
            Action::WindowStarted(id) => {
                s.window = LaunchWindow {
                    job_id: Some(id),
                    running: true,
                    message: "planning the window…".into(),
                    hours: s.window.hours,
                    ..LaunchWindow::default()
                };
            }
            Action::WindowHours(h) => s.window.hours = h.clamp(1, 168),
            Action::WindowPlan(launch_ms, p) => {
                s.plan = p.clone();
                s.window.plan = Some((launch_ms, p));
            }
            Action::WindowProgress(j) => {
                if s.window.job_id == Some(j.job_id) {
                    s.window.running = !j.state.is_finished();
                    s.window.progress = j.progress;
                    if let Some(r) = j.result.and_then(|r| serde_json::from_value(r).ok()) {
                        s.window.result = Some(r);
                    }
                    s.window.message = j.message;
                }
            }
            Action::WindowFailed(m) => {
                s.window.running = false;
                s.window.message = m;
            }
        }
        Rc::new(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn act(ui: Ui, a: Action) -> Ui {
        (*Rc::new(ui).reduce(a)).clone()
    }

    #[test]
    fn the_console_opens_on_a_launch_at_the_next_whole_hour() {
        // 2024-06-01 12:34:56 UTC → 13:00:00.
        let ui = Ui::opening(1_717_245_296_000, None);
        assert_eq!(ui.inputs.launch_time_ms, 1_717_246_800_000);
        assert_eq!(
            Ui::opening(1_717_246_800_000, None).inputs.launch_time_ms,
            1_717_246_800_000
        );
    }

    #[test]
    fn a_map_click_sets_what_the_click_mode_says_and_drops_hand_moved_waypoints() {
        let mut ui = Ui::default();
        ui.inputs.waypoint_moves.push((1, 39.0, -103.0));
        let ui = act(ui, Action::MapClick(39.5, -103.5));
        assert_eq!(
            (ui.inputs.target_lat_deg, ui.inputs.target_lon_deg),
            (39.5, -103.5)
        );
        assert!(ui.inputs.waypoint_moves.is_empty());
        let ui = act(ui, Action::SetClick(ClickMode::Launch));
        let ui = act(ui, Action::MapClick(39.7, -104.1));
        assert_eq!(
            (ui.inputs.launch_lat_deg, ui.inputs.launch_lon_deg),
            (39.7, -104.1)
        );
        assert_eq!(ui.inputs.target_lat_deg, 39.5);
        let before = ui.inputs.clone();
        let ui = act(ui, Action::SetClick(ClickMode::Nothing));
        let ui = act(ui, Action::MapClick(1.0, 2.0));
        assert_eq!(ui.inputs, before);
    }

    #[test]
    fn toggling_a_layer_twice_shows_it_again() {
        let shown = |ui: &Ui| {
            ui.visible
                .iter()
                .find(|(i, _)| *i == LayerId::Corridors)
                .unwrap()
                .1
        };
        let ui = act(Ui::default(), Action::Toggle(LayerId::Corridors));
        assert!(!shown(&ui));
        assert!(shown(&act(ui, Action::Toggle(LayerId::Corridors))));
    }

    #[test]
    fn link_health_replaces_the_same_links_entry() {
        let health = |link: &str, records| LinkHealth {
            link: link.into(),
            records,
            ..LinkHealth::default()
        };
        let ui = act(Ui::default(), Action::Link(health("tracker", 1)));
        let ui = act(ui, Action::Link(health("autopilot", 5)));
        let ui = act(ui, Action::Link(health("tracker", 2)));
        let records: Vec<_> = ui
            .links
            .iter()
            .map(|l| (l.link.as_str(), l.records))
            .collect();
        assert_eq!(records, [("tracker", 2), ("autopilot", 5)]);
    }

    #[test]
    fn an_event_is_kept_once_and_only_for_the_shown_flight() {
        let event = |id, flight_id| FlightEvent {
            id,
            flight_id,
            time_ms: 0,
            kind: "burst".into(),
            message: "burst".into(),
        };
        let ui = act(Ui::default(), Action::Shown(3));
        let ui = act(ui, Action::Event(event(1, 3)));
        let ui = act(ui, Action::Event(event(1, 3)));
        let ui = act(ui, Action::Event(event(2, 4)));
        assert_eq!(ui.events.len(), 1);
    }

    #[test]
    fn a_flight_with_recent_fixes_is_live_and_a_replayed_one_says_so() {
        let mut ui = act(Ui::default(), Action::LiveSeen(2, 100_000));
        ui.now_ms = 110_000;
        assert_eq!(ui.flight_activity(2), "live");
        assert_eq!(ui.flight_activity(1), "");
        ui.now_ms = 100_000 + LIVE_WINDOW_MS;
        assert_eq!(ui.flight_activity(2), "");
        let ui = act(
            ui,
            Action::Replay(ReplayState {
                flight_id: 2,
                playing: true,
                speed: 10.0,
                position_ms: 0,
                duration_ms: 1000,
            }),
        );
        assert_eq!(ui.flight_activity(2), "replay");
    }

    #[test]
    fn a_mission_upload_job_moves_the_progress_bar() {
        let ui = act(
            Ui::default(),
            Action::Job(JobProgress {
                job_id: 1,
                kind: JobKind::MissionUpload,
                state: homeward_wire::JobState::Running,
                progress: 0.5,
                message: "3 of 6".into(),
                result: None,
            }),
        );
        assert_eq!(ui.upload.progress, 0.5);
    }

    #[test]
    fn the_window_takes_only_its_own_jobs_answer() {
        let progress = |job_id, state, result: Option<serde_json::Value>| JobProgress {
            job_id,
            kind: JobKind::Window,
            state,
            progress: 1.0,
            message: "1 of 1 launch times reach the target".into(),
            result,
        };
        let result = serde_json::json!({
            "forecast": {"run": "2017-04-24T06:00:00Z", "valid_from_ms": 0, "valid_to_ms": 0, "source": "x"},
            "entries": [{"launch_time": "2017-04-25T18:00:00Z", "launch_unix_s": 1493143200,
                "reachable": true, "margin_m": 2800.0, "burst": null, "deployment": null,
                "guided_miss_m": 23.0, "nearest_reachable": null, "error": null}]
        });
        let ui = act(Ui::default(), Action::WindowStarted(7));
        assert!(ui.window.running);
        assert_eq!(ui.window.hours, 24, "the hours asked for stay");
        // Another console's window job changes nothing here.
        let ui = act(
            ui,
            Action::WindowProgress(progress(
                8,
                homeward_wire::JobState::Done,
                Some(result.clone()),
            )),
        );
        assert!(ui.window.running && ui.window.result.is_none());
        let ui = act(
            ui,
            Action::WindowProgress(progress(7, homeward_wire::JobState::Done, Some(result))),
        );
        assert!(!ui.window.running);
        let r = ui.window.result.as_ref().expect("the entries");
        assert_eq!(r.entries.len(), 1);
        assert!(r.entries[0].reachable);
    }

    fn health(link: &str, connected: bool, last_rx_ms: Option<i64>) -> LinkHealth {
        LinkHealth {
            link: link.into(),
            device: "/dev/pts/9".into(),
            connected,
            last_rx_ms,
            ..LinkHealth::default()
        }
    }

    #[test]
    fn the_header_says_live_only_while_a_link_delivers_data() {
        let mut ui = Ui {
            now_ms: 100_000,
            ..Ui::default()
        };
        assert_eq!(ui.link_status(), ("down", "offline"));
        ui = act(ui, Action::Connected(true));
        assert_eq!(ui.link_status(), ("idle", "no tracker"));
        ui = act(ui, Action::Link(health("tracker", true, None)));
        assert_eq!(ui.link_status(), ("stale", "no data"));
        ui = act(ui, Action::Link(health("tracker", true, Some(99_000))));
        assert_eq!(ui.link_status(), ("ok", "live"));
        ui = act(ui, Action::Tick(99_000 + LINK_STALE_MS));
        assert_eq!(ui.link_status(), ("stale", "no data"));
        ui = act(ui, Action::Link(health("tracker", false, Some(99_000))));
        assert_eq!(ui.link_status(), ("down", "link lost"));
    }

    #[test]
    fn a_link_that_drops_or_goes_silent_alerts_once() {
        let ui = act(
            Ui::default(),
            Action::Link(health("tracker", true, Some(0))),
        );
        let ui = act(ui, Action::Tick(5_000));
        assert!(ui.alerts.is_empty());
        let ui = act(ui, Action::Tick(LINK_STALE_MS));
        let ui = act(ui, Action::Tick(LINK_STALE_MS + 1000));
        assert_eq!(ui.alerts.len(), 1, "{:?}", ui.alerts);
        let ui = act(ui, Action::Link(health("tracker", false, Some(0))));
        let kinds: Vec<_> = ui.alerts.iter().map(|a| a.kind).collect();
        assert_eq!(kinds, [AlertKind::LinkLost, AlertKind::LinkLost]);
    }

    #[test]
    fn autopilot_phases_alert_burst_deployment_and_landing_once_each() {
        let status = |phase: &str| {
            Action::Status(AutopilotStatus {
                time_ms: 0,
                phase: phase.parse().expect("a firmware phase name"),
                servo_us: None,
                mission_current: None,
                error_counts: Vec::new(),
                wind_east_mps: None,
                wind_north_mps: None,
            })
        };
        let mut ui = Ui::default();
        for p in [
            "ASCENT",
            "ASCENT",
            "RELEASE",
            "FREE_FALL",
            "DEPLOY",
            "CONTROL",
            "LANDED",
        ] {
            ui = act(ui, status(p));
        }
        let kinds: Vec<_> = ui.alerts.iter().map(|a| a.kind.name()).collect();
        assert_eq!(kinds, ["burst", "deployment", "landing"]);
        let ui = act(ui, Action::DismissAlerts);
        assert_eq!(ui.alerts_shown_from, 3);
    }

    #[test]
    fn a_reachable_region_without_the_target_alerts_until_it_contains_it_again() {
        let region = |lat0: f64| {
            let ring = serde_json::json!([
                [-103.2, lat0],
                [-103.1, lat0],
                [-103.1, lat0 + 0.1],
                [-103.2, lat0 + 0.1],
                [-103.2, lat0]
            ]);
            LivePrediction {
                computed_at_ms: 0,
                burst: None,
                landing: None,
                landing_if_released_now: None,
                sea_level_descent_rate_mps: None,
                measured_winds: Vec::new(),
                reachable_region: Some(
                    serde_json::json!({ "type": "FeatureCollection", "features": [
                    { "type": "Feature", "properties": {}, "geometry": { "type": "Polygon", "coordinates": [ring] } }
                ] }),
                ),
                target_reachable: None,
                best_landing: None,
            }
        };
        // The default target is 39.545 N, 103.163 W.
        let ui = act(Ui::default(), Action::Prediction(region(39.50)));
        assert!(ui.alerts.is_empty(), "{:?}", ui.alerts);
        let ui = act(ui, Action::Prediction(region(39.60)));
        let ui = act(ui, Action::Prediction(region(39.61)));
        assert_eq!(ui.alerts.len(), 1);
        assert_eq!(ui.alerts[0].kind, AlertKind::Unreachable);
    }

    #[test]
    fn the_servers_wind_replaces_the_built_in_example_but_never_the_users_wind() {
        let offer = homeward_wire::WindOffer {
            label: "the demo flight's forecast (server)".into(),
            format: "table".into(),
            text: "alt_unit = m\nspeed_unit = mps\nstep = 500\nspeed = 5\ndirection = 270\n".into(),
        };
        let ui = act(Ui::default(), Action::DefaultWind(offer.clone()));
        assert_eq!(ui.inputs.wind_text, offer.text);
        let mut mine = Ui::default();
        mine.inputs.wind_text = "alt_unit = m\n".into();
        let ui = act(mine, Action::DefaultWind(offer));
        assert_eq!(ui.inputs.wind_text, "alt_unit = m\n");
    }

    #[test]
    fn the_servers_verdict_on_the_uploaded_target_warns_with_the_best_landing_left() {
        let p = |reachable: bool| LivePrediction {
            computed_at_ms: 0,
            burst: None,
            landing: None,
            landing_if_released_now: None,
            sea_level_descent_rate_mps: None,
            measured_winds: Vec::new(),
            reachable_region: None,
            target_reachable: Some(reachable),
            best_landing: (!reachable).then_some(homeward_wire::GeoPoint {
                lat_deg: 39.5,
                lon_deg: -103.25,
                alt_m: None,
                time_ms: None,
            }),
        };
        let ui = act(Ui::default(), Action::Prediction(p(true)));
        assert!(ui.alerts.is_empty());
        let ui = act(ui, Action::Prediction(p(false)));
        let ui = act(ui, Action::Prediction(p(false)));
        assert_eq!(ui.alerts.len(), 1, "once while it stays out of reach");
        assert!(
            ui.alerts[0]
                .message
                .contains("best landing left 39.50000, -103.25000"),
            "{}",
            ui.alerts[0].message
        );
    }
}
