//! The planning panel: every prediction input, editable, in the chosen units; the wind
//! source as editable text or an uploaded file; what a map click sets; the plan summary.

use std::rc::Rc;

use homeward_planner::predict::balloon::Gas;
use homeward_planner::scenario::WindFormat;
use homeward_wire::RegionKind;
use yew::prelude::*;

use super::inputs::{checked, selected, SyncedInput, SyncedTextArea};
use crate::plan_inputs::{self as plan, PlanInputs};
use crate::requests::{check_with_server, plan_window, plan_window_hour};
use crate::state::{Action, ClickMode, Ui};
use crate::units::{self, Quantity as Kind};

type Setter = fn(&mut PlanInputs, f64);

fn field(
    ui: &Ui,
    dispatch: &UseReducerDispatcher<Ui>,
    id: &'static str,
    label: &'static str,
    value: f64,
    kind: Kind,
    set: Setter,
) -> Html {
    let (per_unit, unit) = kind.si_per_unit(ui.units);
    let decimals = match kind {
        Kind::Deg => 5,
        Kind::Plain(_) | Kind::Mass | Kind::Area => 4,
        _ => 2,
    };
    let shown = format!("{:.*}", decimals, value / per_unit);
    let d = dispatch.clone();
    let onchange = Callback::from(move |text: String| {
        if let Ok(v) = text.trim().parse::<f64>() {
            let si = v * per_unit;
            d.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| set(i, si))));
        }
    });
    html! {
        <label class="field">
            <span>{ label }</span>
            <SyncedInput id={id} value={shown} {onchange} />
            <span class="unit">{ unit }</span>
        </label>
    }
}

fn launch_time(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) -> Html {
    let iso: String = js_sys::Date::new(&(ui.inputs.launch_time_ms as f64).into())
        .to_iso_string()
        .into();
    let shown: String = iso.chars().take(16).collect();
    let d = dispatch.clone();
    let onchange = Callback::from(move |text: String| {
        let ms = js_sys::Date::parse(&format!("{text}:00Z"));
        if ms.is_finite() {
            d.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| {
                i.launch_time_ms = ms as i64
            })));
        }
    });
    html! {
        <label class="field">
            <span>{"Launch time"}</span>
            <SyncedInput id="launch-time" kind="datetime-local" value={shown} {onchange} />
            <span class="unit">{"UTC"}</span>
        </label>
    }
}

/// What the wind in the panel is: the server's offer, the built-in example, or the user's.
fn wind_label(ui: &Ui) -> String {
    let text = &ui.inputs.wind_text;
    match &ui.default_wind {
        Some(w) if &w.text == text => w.label.clone(),
        _ if text == crate::plan_inputs::DEFAULT_WIND_TABLE => {
            "the example table (made-up winds, not a forecast)".into()
        }
        _ => "your wind".into(),
    }
}

fn format_name(f: WindFormat) -> &'static str {
    match f {
        WindFormat::Table => "table",
        WindFormat::Wyoming => "wyoming",
        WindFormat::Csv => "csv",
        WindFormat::Nmea => "nmea",
        WindFormat::Gfs => "gfs",
    }
}

fn wind_source(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) -> Html {
    let on_format = {
        let d = dispatch.clone();
        Callback::from(move |e: Event| {
            let v = selected(&e);
            if let Some(f) = plan::wind_format(&v) {
                d.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| {
                    i.wind_format = f
                })));
            }
        })
    };
    let on_text = {
        let d = dispatch.clone();
        Callback::from(move |v: String| {
            d.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| {
                i.wind_text = v.clone()
            })));
        })
    };
    let on_file = {
        let d = dispatch.clone();
        Callback::from(move |e: Event| {
            let input = e.target_unchecked_into::<web_sys::HtmlInputElement>();
            let Some(file) = input.files().and_then(|f| f.get(0)) else {
                return;
            };
            let name = file.name();
            let d = d.clone();
            wasm_bindgen_futures::spawn_local(async move {
                let text = wasm_bindgen_futures::JsFuture::from(file.text()).await;
                match text.ok().and_then(|t| t.as_string()) {
                    Some(t) => {
                        let format = plan::wind_format_for_file(&name, &t);
                        d.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| {
                            i.wind_format = format;
                            i.wind_text = t.clone();
                        })))
                    }
                    None => d.dispatch(Action::Error("cannot read the wind file".into())),
                }
            });
        })
    };
    let current = format_name(ui.inputs.wind_format);
    html! {
        <fieldset>
            <legend>{"Wind source"}</legend>
            <div id="wind-label">{ wind_label(ui) }</div>
            <select id="wind-format" onchange={on_format}>
                { for ["table", "wyoming", "csv", "nmea"].iter().map(|f| html! {
                    <option value={*f} selected={*f == current}>{ *f }</option>
                }) }
            </select>
            <input id="wind-file" type="file" onchange={on_file} title="sounding, CSV or flight log" />
            <SyncedTextArea id="wind-text" onchange={on_text} value={ui.inputs.wind_text.clone()} />
        </fieldset>
    }
}

fn click_mode(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) -> Html {
    let radio = |mode: ClickMode, label: &'static str, id: &'static str| {
        let d = dispatch.clone();
        html! {
            <label><input type="radio" name="click" id={id} checked={ui.click == mode}
                onchange={move |_| d.dispatch(Action::SetClick(mode))} />{ label }</label>
        }
    };
    html! {
        <div class="click-mode">
            {"Map click sets: "}
            { radio(ClickMode::Target, "target", "click-target") }
            { radio(ClickMode::Launch, "launch", "click-launch") }
            { radio(ClickMode::Nothing, "nothing", "click-nothing") }
        </div>
    }
}

fn server_check(ui: &Ui) -> Html {
    match &ui.server_check {
        None => html! {},
        Some(Ok(c)) => html! {
            <div id="server-check" data-agrees={c.agrees().to_string()} class={if c.agrees() { "" } else { "error" }}>
                { format!("server plan: {} mission items (browser {}), deployment differs by {}, waypoints by up to {}",
                    c.server_items, c.browser_items, units::distance(c.deploy_diff_m, ui.units),
                    units::distance(c.max_offset_m, ui.units)) }
            </div>
        },
        Some(Err(e)) => {
            html! { <div id="server-check" data-agrees="false" class="error">{ format!("server plan: {e}") }</div> }
        }
    }
}

fn monte_carlo(ui: &Ui) -> Html {
    match &ui.monte_carlo {
        None => html! {},
        Some(Ok((runs, cep50, airframe))) => html! {
            <div id="mc-summary" data-runs={runs.to_string()} data-airframe={airframe.clone()}>
                { format!("{runs} simulated descents of the {airframe} airframe flying the firmware guidance: half land within {} of the target", units::distance(*cep50, ui.units)) }
            </div>
        },
        Some(Err(e)) => html! { <div id="mc-summary" class="error" data-runs="0">{ e }</div> },
    }
}

/// The airframe and the speeds its trim gives the planner (sea level).
fn airframe(ui: &Ui) -> Html {
    let i = &ui.inputs;
    let trim = match i.parafoil().canopy() {
        Ok(c) => format!(
            "airspeed {}, sink {} at sea level (its trim)",
            units::speed(c.airspeed_mps, ui.units),
            units::vertical_rate(c.sink_mps, ui.units)
        ),
        Err(e) => e.to_string(),
    };
    html! { <div id="airframe" class="field" data-airframe={i.airframe.clone()}>{ format!("{}: {trim}", i.airframe) }</div> }
}

fn summary(ui: &Ui) -> Html {
    let p = &ui.plan;
    let u = ui.units;
    let count = |kind: RegionKind| p.regions.iter().filter(|r| r.kind == kind).count();
    let times = crate::telemetry::planned_times(ui.inputs.launch_time_ms, p.burst_s, p.landing_s);
    let from_server = ui
        .window
        .plan
        .as_ref()
        .is_some_and(|(_, w)| Rc::ptr_eq(w, p));
    html! {
        <div id="plan-summary" class="summary"
            data-landing-regions={count(RegionKind::Landing).to_string()}
            data-corridors={count(RegionKind::Corridor).to_string()}
            data-waypoints={p.waypoints.len().to_string()}
            data-source={if from_server { "server" } else { "browser" }}
            data-compute-ms={format!("{:.1}", ui.plan_ms)}>
            if from_server {
                <div id="plan-source">{"planned by the server on its forecast (launch window)"}</div>
            } else {
                <div>{ format!("replanned in the browser in {:.0} ms", ui.plan_ms) }</div>
            }
            if let Some(l) = times.landing_ms {
                <div id="plan-times">{ format!("burst {}, landing {}, flight {}",
                    times.burst_ms.map(units::clock_utc).unwrap_or_else(|| "–".into()),
                    units::clock_utc(l), times.flight_ms.map(units::duration).unwrap_or_default()) }</div>
            }
            if let Some(b) = p.burst { <div>{ format!("burst {} at {:.4}, {:.4}", units::altitude(b.2, u), b.0, b.1) }</div> }
            if let Some(a) = p.deploy_alt_m { <div id="plan-deploy">{ format!("deploy at {}", units::altitude(a, u)) }</div> }
            <div>{ format!("{} waypoints, {} corridor polygons", p.waypoints.len(), count(RegionKind::Corridor)) }</div>
            if let Some(m) = p.guided_miss_m { <div>{ format!("guided miss {}", units::distance(m, u)) }</div> }
            if let (Some(l), Some(d)) = (p.unguided_landing, p.deployment) {
                <div>{ format!("parachute would land {} from deployment",
                    units::distance(homeward_planner::geo::ground_distance_m(d.0, d.1, l.0, l.1), u)) }</div>
            }
            if let Some(e) = &p.error { <div class="error" id="plan-error">{ e }</div> }
        </div>
    }
}

fn ascent(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) -> Html {
    let i = &ui.inputs;
    let f = |id, label, value, kind, set: Setter| field(ui, dispatch, id, label, value, kind, set);
    let on_balloon = {
        let d = dispatch.clone();
        Callback::from(move |e: Event| {
            let on = checked(&e);
            d.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| {
                i.balloon = on.then_some(plan::DEFAULT_BALLOON);
            })));
        })
    };
    let on_gas = {
        let d = dispatch.clone();
        Callback::from(move |e: Event| {
            let hydrogen = selected(&e) == "hydrogen";
            d.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| {
                if let Some(b) = &mut i.balloon {
                    b.gas = if hydrogen { Gas::Hydrogen } else { Gas::Helium };
                }
            })));
        })
    };
    html! {
        <fieldset><legend>{"Ascent"}</legend>
            <label class="field"><span>{"Balloon physics"}</span>
                <input id="balloon" type="checkbox" checked={i.balloon.is_some()} onchange={on_balloon} /></label>
            if let Some(b) = i.balloon {
                { f("balloon-mass", "Balloon mass", b.balloon_mass_kg, Kind::Mass, |i, v| if let Some(b) = &mut i.balloon { b.balloon_mass_kg = v }) }
                { f("burst-diameter", "Burst diameter", b.burst_diameter_m, Kind::Length, |i, v| if let Some(b) = &mut i.balloon { b.burst_diameter_m = v }) }
                { f("balloon-cd", "Balloon drag coefficient", b.drag_coefficient, Kind::Plain(""), |i, v| if let Some(b) = &mut i.balloon { b.drag_coefficient = v }) }
                { f("payload-mass", "Payload mass", b.payload_mass_kg, Kind::Mass, |i, v| if let Some(b) = &mut i.balloon { b.payload_mass_kg = v }) }
                { f("free-lift", "Free lift", b.free_lift_kg, Kind::Mass, |i, v| if let Some(b) = &mut i.balloon { b.free_lift_kg = v }) }
                <label class="field"><span>{"Gas"}</span>
                    <select id="gas" onchange={on_gas}>
                        <option value="helium" selected={b.gas == Gas::Helium}>{"helium"}</option>
                        <option value="hydrogen" selected={b.gas == Gas::Hydrogen}>{"hydrogen"}</option>
                    </select></label>
            } else {
                { f("ascent-rate", "Ascent rate", i.ascent_rate_mps, Kind::Rate, |i, v| i.ascent_rate_mps = v) }
                { f("burst-alt", "Burst altitude", i.burst_alt_m, Kind::Length, |i, v| i.burst_alt_m = v) }
            }
            if let Some(c) = i.cut_alt_m {
                { f("cut-alt", "Cut-down altitude", c, Kind::Length, |i, v| i.cut_alt_m = Some(v)) }
            }
        </fieldset>
    }
}

pub fn view(
    ui: &Ui,
    dispatch: &UseReducerDispatcher<Ui>,
    [fit_plan, fit_descent, run_monte_carlo]: [&Callback<MouseEvent>; 3],
) -> Html {
    let i = &ui.inputs;
    let f = |id, label, value, kind, set: Setter| field(ui, dispatch, id, label, value, kind, set);
    let deploy = i.deploy_alt_m.unwrap_or(f64::NAN);
    let on_auto = {
        let d = dispatch.clone();
        let shown = ui.plan.deploy_alt_m;
        Callback::from(move |e: Event| {
            let auto = checked(&e);
            d.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| {
                i.deploy_alt_m = if auto { None } else { shown.or(Some(3000.0)) };
            })));
        })
    };
    html! {
        <details id="planning" open=true>
            <summary>{"Planning"}</summary>
            { click_mode(ui, dispatch) }
            <button id="fit-plan" onclick={fit_plan.clone()}>{"Whole flight"}</button>
            <button id="fit-descent" onclick={fit_descent.clone()}>{"Guided descent"}</button>
            <button id="run-monte-carlo" onclick={run_monte_carlo.clone()}>{"Monte Carlo landings"}</button>
            <button id="check-server" onclick={ { let (ui, d) = (ui.clone(), dispatch.clone()); move |_| check_with_server(&ui, &d) } }>
                {"Check with the server"}</button>
            { monte_carlo(ui) }
            { server_check(ui) }
            { launch_window(ui, dispatch) }
            { summary(ui) }
            <fieldset><legend>{"Launch"}</legend>
                { f("launch-lat", "Latitude", i.launch_lat_deg, Kind::Deg, |i, v| i.launch_lat_deg = v) }
                { f("launch-lon", "Longitude", i.launch_lon_deg, Kind::Deg, |i, v| i.launch_lon_deg = v) }
                { f("launch-alt", "Altitude", i.launch_alt_m, Kind::Length, |i, v| i.launch_alt_m = v) }
                { launch_time(ui, dispatch) }
            </fieldset>
            { ascent(ui, dispatch) }
            <fieldset><legend>{"Free fall"}</legend>
                { f("mass", "Mass", i.mass_kg, Kind::Mass, |i, v| i.mass_kg = v) }
                { f("cd", "Drag coefficient", i.drag_coefficient, Kind::Plain(""), |i, v| i.drag_coefficient = v) }
                { f("area", "Area", i.area_m2, Kind::Area, |i, v| i.area_m2 = v) }
            </fieldset>
            <fieldset><legend>{"Parafoil"}</legend>
                { airframe(ui) }
                <label class="field"><span>{"Automatic deployment"}</span>
                    <input id="deploy-auto" type="checkbox" checked={i.deploy_alt_m.is_none()} onchange={on_auto} /></label>
                if i.deploy_alt_m.is_some() {
                    { f("deploy-alt", "Deployment altitude", deploy, Kind::Length, |i, v| i.deploy_alt_m = Some(v)) }
                }
                { f("capture", "Capture radius", i.capture_radius_m, Kind::Length, |i, v| i.capture_radius_m = v) }
                { f("final-agl", "Final approach above target", i.final_approach_agl_m, Kind::Length, |i, v| i.final_approach_agl_m = v) }
                { f("parachute-rate", "Parachute rate (comparison)", i.parachute_rate_mps, Kind::Rate, |i, v| i.parachute_rate_mps = v) }
            </fieldset>
            <fieldset><legend>{"Target"}</legend>
                { f("target-lat", "Latitude", i.target_lat_deg, Kind::Deg, |i, v| i.target_lat_deg = v) }
                { f("target-lon", "Longitude", i.target_lon_deg, Kind::Deg, |i, v| i.target_lon_deg = v) }
                { f("target-alt", "Ground altitude", i.target_alt_m, Kind::Length, |i, v| i.target_alt_m = v) }
            </fieldset>
            <fieldset><legend>{"Uncertainty"}</legend>
                { f("u-wind-speed", "Wind speed ±", i.uncertainty.wind_speed_mps, Kind::Speed, |i, v| i.uncertainty.wind_speed_mps = v) }
                { f("u-wind-dir", "Wind direction ±", i.uncertainty.wind_direction_deg, Kind::Deg, |i, v| i.uncertainty.wind_direction_deg = v) }
                { f("u-start", "Start point ±", i.uncertainty.start_m, Kind::Length, |i, v| i.uncertainty.start_m = v) }
                { f("u-airspeed", "Airspeed shortfall", i.uncertainty.airspeed_shortfall_mps, Kind::Speed, |i, v| i.uncertainty.airspeed_shortfall_mps = v) }
                { f("u-margin", "Safety margin", i.uncertainty.margin_m, Kind::Length, |i, v| i.uncertainty.margin_m = v) }
                { f("stage", "Stage height", i.stage_m, Kind::Length, |i, v| i.stage_m = v.max(10.0)) }
            </fieldset>
            { wind_source(ui, dispatch) }
        </details>
    }
}

/// The launch window on the server's forecast: one bar per launch hour from the launch
/// time on, coloured go / no-go, its length the margin inside (or outside) the robust
/// landing region; a click makes that hour the console's launch time.
fn launch_window(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) -> Html {
    let w = &ui.window;
    let on_plan = {
        let (ui, d) = (ui.clone(), dispatch.clone());
        Callback::from(move |_| plan_window(&ui, &d))
    };
    let on_hours = {
        let d = dispatch.clone();
        Callback::from(move |text: String| {
            if let Ok(h) = text.trim().parse::<u32>() {
                d.dispatch(Action::WindowHours(h));
            }
        })
    };
    let entries = w
        .result
        .as_ref()
        .map(|r| r.entries.as_slice())
        .unwrap_or_default();
    let widest = entries
        .iter()
        .filter_map(|e| e.margin_m)
        .fold(1.0_f64, |m, v| m.max(v.abs()));
    let bars = entries.iter().map(|e| {
        let class = if e.reachable {
            "window-hour go"
        } else {
            "window-hour no-go"
        };
        let launch_ms = e.launch_unix_s * 1000;
        let (ui, d) = (ui.clone(), dispatch.clone());
        let onclick = Callback::from(move |_| {
            d.dispatch(Action::Edit(Rc::new(move |i: &mut PlanInputs| {
                i.launch_time_ms = launch_ms
            })));
            // The browser replans with its own winds; the server's plan of the hour follows.
            plan_window_hour(&ui, &d, launch_ms);
        });
        let margin = e.margin_m.map_or("no region".to_string(), |m| {
            format!("{:+.1} km", m / 1000.0)
        });
        let width = e.margin_m.map_or(0.0, |m| 100.0 * m.abs() / widest);
        let hour: String = e.launch_time.chars().skip(5).take(11).collect();
        let verdict = if e.reachable { "GO" } else { "no-go" };
        html! {
            <li>
                <button class={class} {onclick} data-launch-ms={launch_ms.to_string()}
                        data-margin-m={e.margin_m.map(|m| format!("{m:.0}")).unwrap_or_default()}
                        title={e.error.clone().unwrap_or_default()}>
                    <span class="window-time">{ hour.replace('T', " ") }{"Z"}</span>
                    <span class="window-verdict">{ verdict }</span>
                    <span class="window-bar" style={format!("width: {width:.0}%")}></span>
                    <span class="window-margin">{ margin }</span>
                </button>
            </li>
        }
    });
    let forecast = w
        .result
        .as_ref()
        .map(|r| format!(" · GFS run {}", r.forecast.run))
        .unwrap_or_default();
    html! {
        <fieldset id="launch-window" data-running={w.running.to_string()} data-entries={entries.len().to_string()}>
            <legend>{"Launch window (server forecast)"}</legend>
            <label class="field"><span>{"Launch hours"}</span>
                <SyncedInput id="window-hours" value={w.hours.to_string()} onchange={on_hours} />
                <span class="unit">{"h"}</span></label>
            <button id="plan-window" onclick={on_plan} disabled={w.running}>{"Plan the window"}</button>
            <p id="window-status">{ &w.message }{ forecast }</p>
            <ol id="window-list">{ for bars }</ol>
        </fieldset>
    }
}
