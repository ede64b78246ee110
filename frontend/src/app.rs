//! The console's root component: the map, and the panels around it (layers and legend,
//! planning, flight, flights and replay, mission).

use std::rc::Rc;

use homeward_wire::LiveMessage;
use wasm_bindgen::JsCast;
use yew::prelude::*;

use crate::flight_feed::{load_flight, on_live, Shared, SharedRef};
use crate::map_view::MapView;
use crate::panels;
use crate::plan;
use crate::plan_inputs::PlanInputs;
use crate::state::{Action, Ui};
use crate::tiles::TileSource;
use crate::units::Units;
use crate::{api, live};

/// Descents flown by the in-browser Monte Carlo.
const MONTE_CARLO_RUNS: usize = 50;

fn now_ms() -> i64 {
    js_sys::Date::now() as i64
}

#[function_component(App)]
pub fn app() -> Html {
    let map_ref = use_node_ref();
    let ui = use_reducer(|| Ui::opening(now_ms(), crate::session::token()));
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
        live_reported_ms: Default::default(),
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
