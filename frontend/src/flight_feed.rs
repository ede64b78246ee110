//! Live data into the map and the flight panel: loading the shown flight's tracks (whole,
//! or only what a reconnect missed), live fixes, statuses and predictions from the
//! WebSocket. The map and the tracks live in `Shared`, outside Yew's render cycle.

use std::cell::RefCell;
use std::rc::Rc;

use homeward_wire::{Fix, JobKind, JobState, LiveMessage, Source};
use yew::prelude::*;

use crate::api;
use crate::map_view::MapView;
use crate::state::{Action, Ui};
use crate::telemetry;

/// What lives outside the render cycle: the map and the flight it shows.
pub struct Shared {
    pub map: Option<MapView>,
    pub flight_id: Option<i64>,
    pub follow_newest: bool,
    /// The flight picked in the list (when not following the newest).
    pub selected: Option<i64>,
    /// A track load is in flight; live fixes wait in `pending` until it lands.
    pub loading: bool,
    pub pending: Vec<(Source, Fix)>,
    pub target: (f64, f64),
    /// The primary's fixes: the payload the panels follow.
    pub tracker: Vec<Fix>,
    /// The shown flight's sources (tracker and autopilot always; payloads, chase car).
    pub sources: Vec<Source>,
    /// The source the others are measured from: the flight's primary as the server says
    /// (the tracker or payload with most fixes), else the tracker.
    pub primary: String,
    /// The server keeps the primary although another source has more fixes: it is the
    /// configured one, heard, and stays; else the primary changes when another overtakes it.
    pub primary_kept: bool,
    /// Time of the shown flight's first fix (replay positions count from it).
    pub flight_start_ms: Option<i64>,
    /// When each flight last got a live fix reported to the panels (page clock, ms).
    pub live_reported_ms: std::collections::HashMap<i64, i64>,
}

pub type SharedRef = Rc<RefCell<Shared>>;

/// A flight's live activity is reported to the flights list at most this often, ms.
const LIVE_REPORT_MS: i64 = 5_000;

/// Most points of the altitude chart.
const CHART_POINTS: usize = 400;

/// The measured winds are re-estimated every this many tracker fixes.
const WIND_EVERY_FIXES: usize = 30;

/// Recomputes the flight panel's numbers after the tracker fixes changed.
/// `all` re-estimates the measured winds too (a whole track changed), otherwise they are
/// refreshed every `WIND_EVERY_FIXES` fixes.
pub fn publish(shared: &Shared, dispatch: &UseReducerDispatcher<Ui>, all: bool) {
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
    let (primary, listed) = api::sources(id).await;
    let count = |source: &Source| listed.iter().find(|l| &l.0 == source).map_or(0, |l| l.1);
    let primary_kept = listed
        .iter()
        .any(|(l, n)| candidate(l) && *n > count(&primary));
    let primary = primary.as_str().to_string();
    // A reconnect asks only for the primary's fixes it missed (unless the primary changed).
    let keep = same && shared.borrow().primary == primary;
    let mut sources = vec![Source::Tracker, Source::Autopilot];
    for (l, _) in listed {
        if !sources.contains(&l) {
            sources.push(l);
        }
    }
    let mut tracks = Vec::new();
    for source in sources.clone() {
        let from_ms = if keep && source.as_str() == primary {
            shared.borrow().tracker.last().map(|f| f.time_ms + 1)
        } else {
            None
        };
        let fixes = api::track(id, &source, from_ms, None)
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
    s.sources = sources;
    if new_flight {
        s.tracker.clear();
        if let Some(m) = s.map.as_mut() {
            m.clear_tracks();
        }
    }
    if let Some(m) = s.map.as_mut() {
        m.set_primary(&primary);
    }
    s.primary = primary;
    s.primary_kept = primary_kept;
    for (source, from_ms, fixes) in tracks {
        let is_primary = source.as_str() == s.primary;
        let merged = if from_ms.is_some() {
            refilled(&s.tracker, fixes)
        } else {
            fixes
        };
        if is_primary {
            s.tracker = merged.clone();
        }
        if let Some(m) = s.map.as_mut() {
            if !merged.is_empty() {
                m.set_track(source.as_str(), merged, new_flight);
            }
        }
    }
    if new_flight || s.flight_start_ms.is_none() {
        s.flight_start_ms = first_ms;
    }
    let mut recheck = false;
    for (source, fix) in pending {
        recheck |= apply_fix(&mut s, id, &source, fix);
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
            crate::replay_marks::top_alt_m(&s.tracker),
        ));
    }
    publish(&s, &dispatch, true);
    publish_apart(&s, &dispatch);
    drop(s);
    if recheck {
        recheck_primary(&shared, &dispatch);
    }
}

/// Shows the flight as it was at `cut_ms` (a replay starting or seeking): the tracks are
/// cut there at once, then reloaded up to there from the API (a seek forward needs fixes
/// the console had cut earlier); replayed fixes arriving meanwhile wait and are drawn after.
pub async fn show_until(
    shared: SharedRef,
    dispatch: UseReducerDispatcher<Ui>,
    flight_id: i64,
    cut_ms: i64,
) {
    {
        let mut s = shared.borrow_mut();
        s.loading = true;
        s.tracker.retain(|f| f.time_ms < cut_ms);
        if let Some(m) = s.map.as_mut() {
            m.truncate_tracks(cut_ms);
        }
    }
    let mut tracks = Vec::new();
    let sources = shared.borrow().sources.clone();
    for source in sources {
        let mut fixes = api::track(flight_id, &source, None, None)
            .await
            .map(|t| t.fixes)
            .unwrap_or_default();
        fixes.retain(|f| f.time_ms < cut_ms);
        tracks.push((source, fixes));
    }
    let mut s = shared.borrow_mut();
    s.loading = false;
    if s.flight_id != Some(flight_id) {
        return;
    }
    for (source, fixes) in tracks {
        if source.as_str() == s.primary {
            s.tracker = fixes.clone();
        }
        if let Some(m) = s.map.as_mut() {
            m.set_track(source.as_str(), fixes, false);
        }
    }
    let mut recheck = false;
    for (source, fix) in std::mem::take(&mut s.pending) {
        recheck |= apply_fix(&mut s, flight_id, &source, fix);
    }
    publish(&s, &dispatch, true);
    publish_apart(&s, &dispatch);
    drop(s);
    if recheck {
        recheck_primary(&shared, &dispatch);
    }
}

/// The shown fixes followed by the fetched ones that are newer than the last shown: what
/// a reconnect missed, without duplicating what arrived live meanwhile.
pub fn refilled(shown: &[Fix], fetched: Vec<Fix>) -> Vec<Fix> {
    let last = shown.last().map_or(i64::MIN, |f| f.time_ms);
    let mut all = shown.to_vec();
    all.extend(fetched.into_iter().filter(|f| f.time_ms > last));
    all
}

/// How far the sources are from the primary, for the status panel.
pub fn publish_apart(s: &Shared, dispatch: &UseReducerDispatcher<Ui>) {
    let Some(m) = s.map.as_ref() else { return };
    let tracks: Vec<(&str, &[Fix])> = s
        .sources
        .iter()
        .map(|x| (x.as_str(), m.fixes(x.as_str())))
        .collect();
    dispatch.dispatch(Action::Apart(telemetry::apart(
        &s.primary, &tracks, m.units,
    )));
}

/// A source the server may pick as the primary: the tracker or a payload.
fn candidate(source: &Source) -> bool {
    !matches!(source, Source::Chase | Source::Autopilot)
}

/// Draws one live fix of the shown flight (newer than what its source's track has). True
/// when the fix may change the flight's primary as the server picks it (the configured
/// source once it is heard, else the tracker or payload with most fixes): it comes from a
/// tracker or payload not heard before, or from one with as many fixes as the primary or
/// more (a tie may go either way), unless the server kept its primary against one with more.
fn apply_fix(s: &mut Shared, flight_id: i64, source: &Source, fix: Fix) -> bool {
    if s.flight_id != Some(flight_id) {
        return false;
    }
    let new = !s.sources.contains(source);
    if new {
        s.sources.push(source.clone());
    }
    let Some(m) = s.map.as_mut() else {
        return false;
    };
    // A fix the loaded track has already (it arrived while the track was fetched).
    if m.fixes(source.as_str())
        .last()
        .is_some_and(|l| l.time_ms >= fix.time_ms)
    {
        return false;
    }
    if source.as_str() == s.primary {
        s.tracker.push(fix.clone());
    }
    m.push(source.as_str(), fix);
    let level = m.fixes(source.as_str()).len() >= m.fixes(&s.primary).len();
    candidate(source) && source.as_str() != s.primary && (new || (level && !s.primary_kept))
}

/// Asks the server again which source is the flight's primary (and reloads the tracks if
/// it changed), unless a load is under way.
fn recheck_primary(shared: &SharedRef, dispatch: &UseReducerDispatcher<Ui>) {
    let load = !std::mem::replace(&mut shared.borrow_mut().loading, true);
    if load {
        wasm_bindgen_futures::spawn_local(load_flight(shared.clone(), dispatch.clone()));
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

pub fn on_live(msg: LiveMessage, shared: &SharedRef, dispatch: &UseReducerDispatcher<Ui>) {
    match msg {
        LiveMessage::Fix {
            flight_id,
            source,
            fix,
        } => {
            let now = js_sys::Date::now() as i64;
            let report = {
                let mut s = shared.borrow_mut();
                let last = s.live_reported_ms.get(&flight_id).copied();
                let due = last.is_none_or(|t| now - t >= LIVE_REPORT_MS);
                if due {
                    s.live_reported_ms.insert(flight_id, now);
                }
                due
            };
            if report {
                dispatch.dispatch(Action::LiveSeen(flight_id, now));
            }
            let (reload, recheck) = {
                let mut s = shared.borrow_mut();
                if s.loading {
                    s.pending.push((source, fix));
                    (false, false)
                } else if s.flight_id == Some(flight_id) {
                    let recheck = apply_fix(&mut s, flight_id, &source, fix);
                    if source.as_str() == s.primary {
                        publish(&s, dispatch, false);
                    }
                    if source != Source::Autopilot {
                        publish_apart(&s, dispatch);
                    }
                    (false, recheck)
                } else if s.follow_newest && s.flight_id.is_none_or(|id| flight_id > id) {
                    s.loading = true;
                    s.pending.push((source, fix));
                    (true, false)
                } else {
                    (false, false)
                }
            };
            if reload {
                wasm_bindgen_futures::spawn_local(load_flight(shared.clone(), dispatch.clone()));
            }
            if recheck {
                recheck_primary(shared, dispatch);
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
                    m.set_live_prediction(&prediction, "Predicted landing (live prediction)");
                }
                dispatch.dispatch(Action::Prediction(prediction));
            }
        }
        LiveMessage::Link { health } => dispatch.dispatch(Action::Link(health)),
        LiveMessage::Event { event } => {
            // The flights list carries each flight's target, landing and miss: fetch it anew.
            if crate::alerts::changes_outcome(&event) {
                let d = dispatch.clone();
                wasm_bindgen_futures::spawn_local(async move {
                    if let Ok(f) = api::flights().await {
                        d.dispatch(Action::Flights(f));
                    }
                });
            }
            dispatch.dispatch(Action::Event(event))
        }
        LiveMessage::Job { job } => {
            if job.kind == JobKind::Montecarlo && job.state == JobState::Done {
                if let (Some(r), Some(m)) = (&job.result, shared.borrow().map.as_ref()) {
                    m.set_scatter(&crate::geojson::scatter_points(r));
                }
            }
            dispatch.dispatch(Action::Job(job));
        }
        LiveMessage::Replay { replay, .. } => dispatch.dispatch(Action::Replay(replay)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fix(t_s: i64) -> Fix {
        Fix {
            time_ms: t_s * 1000,
            lat_deg: 39.6,
            lon_deg: -104.0,
            alt_m: Some(1600.0),
            course_deg: None,
            speed_mps: None,
        }
    }

    #[test]
    fn a_refill_appends_only_what_the_console_missed() {
        let shown = vec![fix(1), fix(2), fix(3)];
        // The server answers from the last shown fix on (it may repeat it).
        let all = refilled(&shown, vec![fix(3), fix(4), fix(5)]);
        let times: Vec<i64> = all.iter().map(|f| f.time_ms / 1000).collect();
        assert_eq!(times, [1, 2, 3, 4, 5]);
    }

    #[test]
    fn a_refill_of_an_empty_track_takes_everything() {
        assert_eq!(refilled(&[], vec![fix(7), fix(8)]).len(), 2);
    }
}
