//! The console's root component: a full-window map with a small status panel.

use std::cell::RefCell;
use std::rc::Rc;

use homeward_wire::{Fix, LiveMessage};
use wasm_bindgen::JsCast;
use yew::prelude::*;

use crate::map_view::MapView;
use crate::{api, live};

/// What the status panel shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Status {
    pub flight_id: Option<i64>,
    pub fixes: usize,
    pub last: Option<Fix>,
    pub connected: bool,
}

pub enum StatusAction {
    Connected,
    Track { flight_id: i64, fixes: Vec<Fix> },
    Fix(Fix),
}

impl Reducible for Status {
    type Action = StatusAction;

    fn reduce(self: Rc<Self>, action: StatusAction) -> Rc<Self> {
        let mut s = (*self).clone();
        match action {
            StatusAction::Connected => s.connected = true,
            StatusAction::Track { flight_id, fixes } => {
                s.flight_id = Some(flight_id);
                s.fixes = fixes.len();
                s.last = fixes.last().cloned();
            }
            StatusAction::Fix(f) => {
                s.fixes += 1;
                s.last = Some(f);
            }
        }
        Rc::new(s)
    }
}

/// Map and the flight it shows, shared by the live callbacks.
struct Console {
    view: MapView,
    flight_id: Option<i64>,
    /// A track load is in flight; live fixes wait in `pending` until it lands.
    loading: bool,
    pending: Vec<Fix>,
}

/// What became of a live fix.
enum LiveFix {
    Drawn(Fix),
    Held,
    NeedsLoad,
}

impl Console {
    /// Takes a live fix: drawn now, or held while the flight's track is (re)loading.
    fn live_fix(&mut self, flight_id: i64, fix: Fix) -> LiveFix {
        if self.loading {
            self.pending.push(fix);
            LiveFix::Held
        } else if self.flight_id == Some(flight_id) {
            self.view.push(&fix);
            LiveFix::Drawn(fix)
        } else {
            self.loading = true;
            self.pending.push(fix);
            LiveFix::NeedsLoad
        }
    }
}

/// Loads the newest flight's track into the map (on connect, and when a new flight starts),
/// then draws the live fixes that arrived meanwhile and are newer than the loaded track.
async fn load_latest(console: Rc<RefCell<Console>>, status: UseReducerDispatcher<Status>) {
    console.borrow_mut().loading = true;
    let track = match api::flights().await {
        Ok(flights) => match flights.last() {
            Some(f) => api::track(f.id).await.ok(),
            None => None,
        },
        Err(_) => None,
    };
    let mut c = console.borrow_mut();
    c.loading = false;
    let pending = std::mem::take(&mut c.pending);
    let Some(track) = track else {
        // Fixes arrived while we found no flight: their flight exists now, look again.
        if !pending.is_empty() {
            wasm_bindgen_futures::spawn_local(load_latest(console.clone(), status.clone()));
        }
        return;
    };
    let new_flight = c.flight_id != Some(track.flight_id);
    c.flight_id = Some(track.flight_id);
    c.view.set_track(&track.fixes, new_flight);
    let last_ms = track.fixes.last().map_or(i64::MIN, |f| f.time_ms);
    status.dispatch(StatusAction::Track {
        flight_id: track.flight_id,
        fixes: track.fixes,
    });
    for fix in pending.into_iter().filter(|f| f.time_ms > last_ms) {
        c.view.push(&fix);
        status.dispatch(StatusAction::Fix(fix));
    }
}

#[function_component(App)]
pub fn app() -> Html {
    let map_ref = use_node_ref();
    let status = use_reducer(Status::default);

    {
        let map_ref = map_ref.clone();
        let dispatch = status.dispatcher();
        use_effect_with((), move |_| {
            let el = map_ref.cast::<web_sys::HtmlElement>();
            match el.map(|el| MapView::new(el.unchecked_ref())) {
                Some(Ok(view)) => {
                    let console = Rc::new(RefCell::new(Console {
                        view,
                        flight_id: None,
                        loading: false,
                        pending: Vec::new(),
                    }));
                    wasm_bindgen_futures::spawn_local(async move {
                        let on_open = {
                            let (console, dispatch) = (console.clone(), dispatch.clone());
                            move || {
                                dispatch.dispatch(StatusAction::Connected);
                                wasm_bindgen_futures::spawn_local(load_latest(
                                    console.clone(),
                                    dispatch.clone(),
                                ));
                            }
                        };
                        let on_message = move |msg: LiveMessage| match msg {
                            LiveMessage::Fix { flight_id, fix, .. } => {
                                let outcome = console.borrow_mut().live_fix(flight_id, fix);
                                match outcome {
                                    LiveFix::Drawn(fix) => {
                                        dispatch.dispatch(StatusAction::Fix(fix))
                                    }
                                    LiveFix::Held => {}
                                    LiveFix::NeedsLoad => wasm_bindgen_futures::spawn_local(
                                        load_latest(console.clone(), dispatch.clone()),
                                    ),
                                }
                            }
                            // Status, predictions and link health have no view yet.
                            _ => {}
                        };
                        live::run(on_open, on_message).await;
                    });
                }
                Some(Err(e)) => web_sys::console::error_2(&"cannot create the map".into(), &e),
                None => web_sys::console::error_1(&"map element missing".into()),
            }
        });
    }

    let last = status.last.as_ref();
    html! {
        <>
            <div id="map" ref={map_ref}></div>
            <div id="status" class="panel"
                data-fixes={status.fixes.to_string()}
                data-lat={last.map(|f| format!("{:.6}", f.lat_deg)).unwrap_or_default()}
                data-lon={last.map(|f| format!("{:.6}", f.lon_deg)).unwrap_or_default()}>
                <b>{"Homeward"}</b>
                <div>{ match status.flight_id { Some(id) => format!("flight {id}"), None => "no flight yet".into() } }</div>
                <div>{ format!("{} fixes", status.fixes) }</div>
                <div>{ last.and_then(|f| f.alt_m).map(|a| format!("alt {a:.0} m")).unwrap_or_default() }</div>
                <div class={if status.connected { "link ok" } else { "link down" }}>
                    { if status.connected { "live" } else { "connecting…" } }
                </div>
            </div>
        </>
    }
}
