//! The console's root component: the map, the status panel (link, payload position and
//! times, flight numbers), the alert banner, and the side panel's tabs: Plan (layers,
//! planning), Fly (chase car, mission, alerts), Replay (flights). On a phone the side
//! panel is a bottom sheet that folds away so the map keeps the screen.

use std::rc::Rc;

use homeward_wire::LiveMessage;
use wasm_bindgen::JsCast;
use yew::prelude::*;

use crate::flight_feed::{load_flight, on_live, Shared, SharedRef};
use crate::map_view::MapView;
use crate::panels;
use crate::plan;
use crate::plan_inputs::PlanInputs;
use crate::state::{Action, ChaseFix, Tab, Ui};
use crate::tiles::TileSource;
use crate::units::{self, Units};
use crate::{api, live};

/// Descents flown by the in-browser Monte Carlo.
const MONTE_CARLO_RUNS: usize = 50;

fn now_ms() -> i64 {
    js_sys::Date::now() as i64
}

/// Whether a CSS media query matches (phone width, dark colour scheme).
fn media(query: &str) -> bool {
    web_sys::window()
        .and_then(|w| w.match_media(query).ok().flatten())
        .is_some_and(|m| m.matches())
}

/// Phones get the bottom-sheet layout (console.css uses the same width).
const PHONE_QUERY: &str = "(max-width: 600px)";

fn local(key: &str) -> Option<String> {
    web_sys::window()?
        .local_storage()
        .ok()??
        .get_item(key)
        .ok()?
}

fn set_local(key: &str, value: &str) {
    if let Some(s) = web_sys::window().and_then(|w| w.local_storage().ok().flatten()) {
        let _ = s.set_item(key, value);
    }
}

thread_local! {
    /// One audio context for every alert sound (browsers limit how many a page opens).
    static AUDIO: Option<web_sys::AudioContext> = web_sys::AudioContext::new().ok();
}

/// A short two-tone beep (higher for a lost link or an unreachable target).
fn beep(urgent: bool) {
    AUDIO.with(|ctx| {
        let Some(ctx) = ctx else { return };
        let _ = ctx.resume();
        let t0 = ctx.current_time();
        for (k, f) in [(0.0, 880.0), (0.25, if urgent { 1320.0 } else { 660.0 })] {
            let (Ok(osc), Ok(gain)) = (ctx.create_oscillator(), ctx.create_gain()) else {
                return;
            };
            osc.frequency().set_value(f);
            gain.gain().set_value(0.25);
            let _ = osc.connect_with_audio_node(&gain);
            let _ = gain.connect_with_audio_node(&ctx.destination());
            let _ = osc.start_with_when(t0 + k);
            let _ = osc.stop_with_when(t0 + k + 0.2);
        }
    });
}

/// Starts watching this device's position (the chase car); returns the watch id.
fn watch_position(dispatch: UseReducerDispatcher<Ui>) -> Option<f64> {
    let nav = web_sys::window()?.navigator();
    let geo = js_sys::Reflect::get(&nav, &"geolocation".into()).ok()?;
    let get = |o: &wasm_bindgen::JsValue, k: &str| {
        js_sys::Reflect::get(o, &k.into())
            .ok()
            .and_then(|v| v.as_f64())
    };
    let d = dispatch.clone();
    let ok = wasm_bindgen::closure::Closure::<dyn Fn(wasm_bindgen::JsValue)>::new(
        move |pos: wasm_bindgen::JsValue| {
            let coords = js_sys::Reflect::get(&pos, &"coords".into()).unwrap_or_default();
            if let (Some(lat_deg), Some(lon_deg)) =
                (get(&coords, "latitude"), get(&coords, "longitude"))
            {
                d.dispatch(Action::Chase(ChaseFix {
                    lat_deg,
                    lon_deg,
                    speed_mps: get(&coords, "speed"),
                    time_ms: get(&pos, "timestamp").map_or_else(now_ms, |t| t as i64),
                }));
            }
        },
    );
    let err = wasm_bindgen::closure::Closure::<dyn Fn(wasm_bindgen::JsValue)>::new(
        move |e: wasm_bindgen::JsValue| {
            let m = js_sys::Reflect::get(&e, &"message".into())
                .ok()
                .and_then(|m| m.as_string())
                .unwrap_or_default();
            dispatch.dispatch(Action::Error(format!("chase car position: {m}")));
        },
    );
    let opts = js_sys::Object::new();
    let _ = js_sys::Reflect::set(&opts, &"enableHighAccuracy".into(), &true.into());
    let watch = js_sys::Reflect::get(&geo, &"watchPosition".into())
        .ok()?
        .dyn_into::<js_sys::Function>()
        .ok()?;
    let id = watch
        .call3(&geo, ok.as_ref(), err.as_ref(), &opts)
        .ok()?
        .as_f64();
    // The callbacks live as long as the watch; a page keeps at most a few.
    ok.forget();
    err.forget();
    id
}

fn clear_watch(id: f64) {
    let geo = web_sys::window()
        .map(|w| w.navigator())
        .and_then(|n| js_sys::Reflect::get(&n, &"geolocation".into()).ok());
    let clear = geo.as_ref().and_then(|g| {
        js_sys::Reflect::get(g, &"clearWatch".into())
            .ok()?
            .dyn_into::<js_sys::Function>()
            .ok()
    });
    if let (Some(g), Some(f)) = (geo, clear) {
        let _ = f.call1(&g, &id.into());
    }
}

#[function_component(App)]
pub fn app() -> Html {
    let map_ref = use_node_ref();
    let ui = use_reducer(|| {
        let mut ui = Ui::opening(now_ms(), crate::session::token());
        ui.dark = match local("homeward-theme").as_deref() {
            Some("dark") => true,
            Some("light") => false,
            _ => media("(prefers-color-scheme: dark)"),
        };
        ui.phone = media(PHONE_QUERY);
        ui.sheet_open = !ui.phone;
        ui.muted = local("homeward-muted").as_deref() == Some("true");
        ui
    });
    let shared: SharedRef = use_mut_ref(|| Shared {
        map: None,
        flight_id: None,
        follow_newest: true,
        selected: None,
        loading: false,
        pending: Vec::new(),
        target: (0.0, 0.0),
        tracker: Vec::new(),
        sources: Vec::new(),
        primary: "tracker".into(),
        primary_kept: false,
        flight_start_ms: None,
        live_reported_ms: Default::default(),
    })
    .clone();

    // Map (after the tile configuration), live link, clock.
    {
        let (map_ref, dispatch, shared) = (map_ref.clone(), ui.dispatcher(), shared.clone());
        use_effect_with((), move |_| {
            wasm_bindgen_futures::spawn_local(async move {
                let config = api::config().await.unwrap_or_default();
                if let Some(c) = config.stability_ceiling_m {
                    dispatch.dispatch(Action::StabilityCeiling(c));
                }
                if let Some(p) = config.default_plan.clone() {
                    dispatch.dispatch(Action::DefaultPlan(p));
                }
                if let Some(w) = config.default_wind.clone() {
                    dispatch.dispatch(Action::DefaultWind(w));
                }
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
                        let d5 = dispatch.clone();
                        v.on_user_drag(move || d5.dispatch(Action::Follow(false)));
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
        use_effect_with((inputs, ready, ui.units), move |(inputs, ready, units)| {
            let t0 = js_sys::Date::now();
            let view = plan::compute(inputs);
            let ms = js_sys::Date::now() - t0;
            let mut s = shared.borrow_mut();
            s.target = (inputs.target_lat_deg, inputs.target_lon_deg);
            if *ready {
                if let Some(m) = s.map.as_mut() {
                    let launch = (inputs.launch_lat_deg, inputs.launch_lon_deg);
                    m.set_plan(&view, launch, inputs.launch_time_ms, *units);
                }
            }
            dispatch.dispatch(Action::Planned(Rc::new(view), ms));
            // The sources' distances in the units just chosen.
            crate::flight_feed::publish_apart(&s, &dispatch);
        });
    }

    // The server's plan of a clicked launch-window hour replaces the browser's on the map.
    {
        let shared = shared.clone();
        let (launch, units) = (
            (ui.inputs.launch_lat_deg, ui.inputs.launch_lon_deg),
            ui.units,
        );
        use_effect_with(ui.window.plan.clone(), move |p| {
            if let (Some((launch_ms, view)), Some(m)) = (p, shared.borrow_mut().map.as_mut()) {
                m.set_plan(view, launch, *launch_ms, units);
                m.fit_plan();
            }
        });
    }

    // Follow the payload; theme; alert sounds; the chase car's position.
    {
        let shared = shared.clone();
        use_effect_with((ui.follow, ui.map_ready), move |(follow, _)| {
            if let Some(m) = shared.borrow_mut().map.as_mut() {
                m.set_follow(*follow);
            }
        });
    }
    use_effect_with(ui.dark, |dark| {
        let el = web_sys::window()
            .and_then(|w| w.document())
            .and_then(|d| d.document_element());
        if let Some(el) = el {
            let _ = el.set_attribute("data-theme", if *dark { "dark" } else { "light" });
        }
    });
    {
        let (dispatch, heard) = (ui.dispatcher(), use_mut_ref(|| 0usize));
        let (n, muted) = (ui.alerts.len(), ui.muted);
        let urgent = ui.alerts.last().is_some_and(|a| {
            matches!(
                a.kind,
                crate::alerts::AlertKind::LinkLost | crate::alerts::AlertKind::Unreachable
            )
        });
        use_effect_with(n, move |n| {
            let before = std::mem::replace(&mut *heard.borrow_mut(), *n);
            if *n > before && !muted {
                beep(urgent);
                dispatch.dispatch(Action::Beeped);
            }
        });
    }
    {
        let (dispatch, watch) = (ui.dispatcher(), use_mut_ref(|| None::<f64>));
        use_effect_with(ui.chase_on, move |on| {
            if let Some(id) = watch.borrow_mut().take() {
                clear_watch(id);
            }
            if *on {
                *watch.borrow_mut() = watch_position(dispatch);
            }
        });
    }
    {
        let shared = shared.clone();
        let text = ui.chase.map(|c| {
            let leg = crate::telemetry::chase_leg(
                (c.lat_deg, c.lon_deg),
                c.speed_mps,
                panels::chase::predicted_landing(&ui),
            );
            format!(
                "Chase car: {} to the predicted landing",
                panels::chase::leg_text(&leg, ui.units)
            )
        });
        let at = ui.chase.map(|c| (c.lat_deg, c.lon_deg));
        use_effect_with(
            (
                at.map(|p| (p.0.to_bits(), p.1.to_bits())),
                text,
                ui.map_ready,
            ),
            move |(_, text, _)| {
                if let Some(m) = shared.borrow_mut().map.as_mut() {
                    m.set_chase(at, text.as_deref().unwrap_or_default());
                }
            },
        );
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
            if let (Ok(sc), Some(m)) = (&r, shared.borrow().map.as_ref()) {
                m.set_scatter(&sc.points);
            }
            dispatch.dispatch(Action::MonteCarlo(
                r.map(|sc| (sc.points.len(), sc.cep50_m, sc.airframe)),
            ));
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
    let (link_class, link_text) = ui.link_status();
    let toggle = |a: Action| {
        let d = dispatch.clone();
        let a = Rc::new(std::cell::RefCell::new(Some(a)));
        move |_: MouseEvent| {
            if let Some(a) = a.borrow_mut().take() {
                d.dispatch(a);
            }
        }
    };
    let on_theme = {
        let (d, dark) = (dispatch.clone(), ui.dark);
        move |_: MouseEvent| {
            set_local("homeward-theme", if dark { "light" } else { "dark" });
            d.dispatch(Action::Dark(!dark));
        }
    };
    let on_mute = {
        let (d, muted) = (dispatch.clone(), ui.muted);
        move |_: MouseEvent| {
            set_local("homeward-muted", &(!muted).to_string());
            d.dispatch(Action::Mute(!muted));
        }
    };
    let tab = |t: Tab, label: &'static str| {
        let d = dispatch.clone();
        html! {
            <button id={format!("tab-{}", t.name())} class={classes!("tab", (ui.tab == t).then_some("active"))}
                onclick={move |_| d.dispatch(Action::Tab(t))}>{ label }</button>
        }
    };
    let banner = &ui.alerts[ui.alerts_shown_from.min(ui.alerts.len())..];
    let open = ui.alerts_open();
    html! {
        <>
            <div id="map" ref={map_ref}></div>
            <div id="alerts" data-count={ui.alerts.len().to_string()} data-beeps={ui.beeps.to_string()}
                data-kinds={ui.alerts.iter().map(|a| a.kind.name()).collect::<Vec<_>>().join(" ")}
                data-open={open.to_string()}>
                // One line each, the newest two, folding into a badge after a while: the
                // map stays visible; the alert log (Fly tab) has every message in full.
                if open {
                    { for banner.iter().rev().take(2).enumerate().map(|(i, a)| html! {
                        <div class={classes!("alert", format!("alert-{}", a.kind.name()))} role="alert"
                            title={a.message.clone()}>
                            <span class="alert-text">{ format!("{} {}", units::clock_short(a.time_ms), a.message) }</span>
                            if i == 0 {
                                <button id="alerts-fold" title="fold the alerts" onclick={toggle(Action::FoldAlerts)}>{"–"}</button>
                                <button id="alerts-dismiss" title="dismiss the alerts" onclick={toggle(Action::DismissAlerts)}>{"×"}</button>
                            }
                        </div>
                    }) }
                } else if let Some(a) = banner.last() {
                    <button id="alerts-badge" class={classes!("alert-badge", format!("kind-{}", a.kind.name()))}
                        title="show the alerts" onclick={toggle(Action::OpenAlerts)}>
                        { if banner.len() == 1 { "1 alert".to_string() } else { format!("{} alerts", banner.len()) } }</button>
                }
            </div>
            <div id="status" class="panel"
                data-fixes={ui.fixes.to_string()}
                data-lat={last.map(|f| format!("{:.6}", f.lat_deg)).unwrap_or_default()}
                data-lon={last.map(|f| format!("{:.6}", f.lon_deg)).unwrap_or_default()}
                data-units={ui.units.name()}
                data-map-ready={ui.map_ready.to_string()}
                data-tiles={ui.tiles.clone()}>
                <div class="header">
                    <b>{"Homeward"}</b>
                    <span id="link-status" class={classes!("link", link_class)} title="server connection and tracker data">
                        { link_text }
                    </span>
                    <span class="buttons">
                        <button id="follow" class={classes!(ui.follow.then_some("on"))} aria-pressed={ui.follow.to_string()}
                            title="keep the payload in the middle of the map" onclick={toggle(Action::Follow(!ui.follow))}>
                            { if ui.follow { "◎ following" } else { "◎ follow" } }</button>
                        // Words, not a bell emoji: a browser without an emoji font draws a box.
                        <button id="mute" aria-pressed={ui.muted.to_string()} title="alert sounds"
                            onclick={on_mute}>{ if ui.muted { "muted" } else { "sound on" } }</button>
                        <button id="theme" title="night / day colours" onclick={on_theme}>
                            { if ui.dark { "☀" } else { "☾" } }</button>
                        <button id="units" onclick={toggle(Action::ToggleUnits)}>
                            { match ui.units { Units::Metric => "metric → imperial", Units::Imperial => "imperial → metric" } }
                        </button>
                    </span>
                </div>
                <div class="flight-line">
                    { match ui.flight_id { Some(id) => format!("flight {id}"), None => "no flight yet".into() } }
                    { format!(" · {} fixes", ui.fixes) }
                </div>
                { panels::chase::payload(&ui, &dispatch) }
                if !ui.notice.is_empty() {
                    <div id="notice" class={classes!("notice", ui.notice_error.then_some("error"))}>{ &ui.notice }</div>
                }
                <details id="flight-details" open={!ui.phone}>
                    <summary>{"Flight"}</summary>
                    { panels::flight::view(&ui) }
                </details>
            </div>
            <div id="side" class={classes!("panel", if ui.sheet_open { "sheet-open" } else { "sheet-closed" })}
                data-tab={ui.tab.name()}>
                <nav id="tabs">
                    { tab(Tab::Plan, "Plan") }
                    { tab(Tab::Fly, "Fly") }
                    { tab(Tab::Replay, "Replay") }
                    <button id="sheet-toggle" title="show or fold the panel" onclick={toggle(Action::Sheet(!ui.sheet_open))}>
                        { if ui.sheet_open { "▾" } else { "▴" } }</button>
                </nav>
                <div class="tab-pane" id="pane-plan" hidden={ui.tab != Tab::Plan}>
                    { panels::layers::view(&ui, &dispatch) }
                    { panels::planning::view(&ui, &dispatch, [&fit_plan, &fit_descent, &run_monte_carlo]) }
                </div>
                <div class="tab-pane" id="pane-fly" hidden={ui.tab != Tab::Fly}>
                    { panels::chase::view(&ui, &dispatch) }
                    { panels::mission::view(&ui, &dispatch) }
                </div>
                <div class="tab-pane" id="pane-replay" hidden={ui.tab != Tab::Replay}>
                    { panels::flights::view(&ui, &dispatch, &shared, &select) }
                </div>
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
