//! What the chase car needs: the payload's position to copy into navigation (with a
//! `geo:` link), the predicted burst, landing and flight times, the car's own position
//! from the browser, and the distance, bearing and ETA to the payload and to the
//! predicted landing. Also the alert log.

use wasm_bindgen::JsCast;
use yew::prelude::*;

use super::inputs::checked;

use crate::state::{Action, Ui};
use crate::telemetry::{chase_leg, live_times, planned_times, Leg, Times};
use crate::units;

/// Where the payload is predicted to land: the live prediction, else the plan's guided
/// landing, else the target.
pub fn predicted_landing(ui: &Ui) -> (f64, f64) {
    ui.prediction
        .as_ref()
        .and_then(|p| p.landing.as_ref())
        .map(|g| (g.lat_deg, g.lon_deg))
        .or_else(|| ui.plan.guided.last().map(|p| (p.0, p.1)))
        .unwrap_or(ui.plan.target)
}

/// The times to show: from the live flight while one is under way, else the plan's.
pub fn times(ui: &Ui) -> (Times, &'static str) {
    let plan = &ui.plan;
    let live = ui
        .last
        .as_ref()
        .zip(ui.first_fix_ms)
        .filter(|_| ui.state.phase != "prelaunch" && ui.state.vertical_rate_mps.is_some());
    if let Some((last, first)) = live {
        let descent_s = plan.landing_s.zip(plan.burst_s).map(|(l, b)| l - b);
        let burst_alt = plan.burst.map_or(ui.inputs.burst_alt_m, |b| b.2);
        let mut t = live_times(
            &ui.state,
            last.time_ms,
            first,
            burst_alt,
            ui.inputs.target_alt_m,
            descent_s,
        );
        // The autopilot's word for the burst (it leaves the ascent) beats the highest fix;
        // a replay shows it once it gets there.
        let left_ascent = |e: &&homeward_wire::FlightEvent| {
            e.kind == "phase" && e.message.starts_with("ASCENT →") && e.time_ms <= last.time_ms
        };
        if let Some(e) = ui.events.iter().find(left_ascent) {
            (t.burst_ms, t.burst_seen) = (Some(e.time_ms), true);
        }
        return (t, "live");
    }
    (
        planned_times(ui.inputs.launch_time_ms, plan.burst_s, plan.landing_s),
        "planned",
    )
}

/// "12.35 km at 087°, ETA 0:14:05".
pub fn leg_text(leg: &Leg, u: units::Units) -> String {
    format!(
        "{} at {}, ETA {}",
        units::distance(leg.distance_m, u),
        units::degrees(leg.bearing_deg),
        units::duration((leg.eta_s * 1000.0) as i64)
    )
}

fn copy_to_clipboard(text: &str, dispatch: &UseReducerDispatcher<Ui>) {
    let clipboard = web_sys::window()
        .map(|w| w.navigator())
        .and_then(|n| js_sys::Reflect::get(&n, &"clipboard".into()).ok())
        .filter(|c| !c.is_undefined());
    let write = clipboard.as_ref().and_then(|c| {
        js_sys::Reflect::get(c, &"writeText".into())
            .ok()?
            .dyn_into::<js_sys::Function>()
            .ok()
    });
    match (clipboard, write) {
        (Some(c), Some(f)) => {
            let _ = f.call1(&c, &text.into());
            dispatch.dispatch(Action::Notice(format!("copied {text}")));
        }
        _ => dispatch.dispatch(Action::Error(
            "this browser cannot copy; select the text".into(),
        )),
    }
}

/// The payload's position and the times, for the status panel.
pub fn payload(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) -> Html {
    let (t, source) = times(ui);
    let clock = |ms: Option<i64>| ms.map(units::clock_utc).unwrap_or_else(|| "–".into());
    let pos = ui.last.as_ref().map(|f| (f.lat_deg, f.lon_deg));
    html! {
        <div id="payload" class="payload">
            if let Some((lat, lon)) = pos {
                <div class="payload-pos">
                    <span id="payload-pos" class="copyable" title="payload position (tracker), decimal degrees">
                        { units::position(lat, lon) }</span>
                    <button id="payload-copy" title="copy for car navigation" onclick={ {
                        let d = dispatch.clone();
                        move |_| copy_to_clipboard(&units::position(lat, lon), &d)
                    } }>{"copy"}</button>
                    <a id="payload-geo" href={units::geo_uri(lat, lon)} title="open in the maps app">{"geo:"}</a>
                    <a id="payload-osm" target="_blank" rel="noopener"
                        href={format!("https://www.openstreetmap.org/?mlat={lat:.6}&mlon={lon:.6}#map=14/{lat:.5}/{lon:.5}")}>{"map"}</a>
                </div>
            }
            if !ui.apart.is_empty() {
                <div id="apart" class="times" title="distance of each source's newest fix from the primary's fix nearest to it in time (as the server's /sources)">
                    { ui.apart.clone() }</div>
            }
            <div id="times" class="times" data-source={source}>
                <span title={if t.burst_seen { "observed burst time (highest fix)".to_string() } else { format!("{source} burst time") }}>
                    {"burst "}<b id="time-burst" data-seen={t.burst_seen.to_string()}>{ clock(t.burst_ms) }</b></span>
                <span title={format!("{source} landing time")}>{" · landing "}<b id="time-landing">{ clock(t.landing_ms) }</b></span>
                <span title="launch to landing">{" · flight "}<b id="time-flight">{ t.flight_ms.map(units::duration).unwrap_or_else(|| "–".into()) }</b></span>
            </div>
        </div>
    }
}

/// The chase car panel (Fly tab) with the alert log.
pub fn view(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) -> Html {
    let u = ui.units;
    let on_gps = {
        let d = dispatch.clone();
        Callback::from(move |e: Event| {
            let on = checked(&e);
            d.dispatch(Action::ChaseOn(on));
        })
    };
    let legs = ui.chase.map(|c| {
        let car = (c.lat_deg, c.lon_deg);
        let to_payload = ui
            .last
            .as_ref()
            .map(|f| chase_leg(car, c.speed_mps, (f.lat_deg, f.lon_deg)));
        let to_landing = chase_leg(car, c.speed_mps, predicted_landing(ui));
        (c, to_payload, to_landing)
    });
    html! {
        <details id="chase" open=true>
            <summary>{"Chase car"}</summary>
            <label><input type="checkbox" id="chase-gps" checked={ui.chase_on} onchange={on_gps} />
                {" use this device's position"}</label>
            if let Some((c, to_payload, to_landing)) = legs {
                <table class="readout">
                    <tr><th>{"Car"}</th><td id="chase-pos">{ units::position(c.lat_deg, c.lon_deg) }</td></tr>
                    <tr><th>{"To payload"}</th><td id="chase-payload">
                        { to_payload.map(|l| leg_text(&l, u)).unwrap_or_else(|| "no payload fix yet".into()) }</td></tr>
                    <tr><th>{"To landing"}</th><td id="chase-landing">{ leg_text(&to_landing, u) }</td></tr>
                </table>
            } else if ui.chase_on {
                <div class="hint">{"waiting for this device's position…"}</div>
            }
            <div class="hint">{ format!("Straight-line distance; ETA at the car's speed, or {} when parked.",
                units::speed(crate::telemetry::CHASE_ROAD_SPEED_MPS, u)) }</div>
            <div id="alert-log" class="alert-log">
                <b>{"Alerts"}</b>
                if ui.alerts.is_empty() { <div class="hint">{"none yet"}</div> }
                { for ui.alerts.iter().rev().map(|a| html! {
                    <div class={classes!("logged", format!("alert-{}", a.kind.name()))}>
                        { format!("{} {}", units::clock_utc(a.time_ms), a.message) }</div>
                }) }
            </div>
        </details>
    }
}
