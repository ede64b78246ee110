//! Flights (live and past), replay controls with a seek bar marked with the flight's
//! events, and the export links.

use homeward_wire::ReplayControl;
use yew::prelude::*;

use super::inputs::selected;

use crate::api::export_url;
use crate::flight_feed::SharedRef;
use crate::replay_marks::{marks, seek_position_ms};
use crate::requests::{import_flight, replay};
use crate::state::{Action, Ui};
use crate::units;

/// Replay speeds offered, × real time.
const SPEEDS: [f64; 5] = [1.0, 5.0, 10.0, 50.0, 100.0];

fn replay_controls(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>, shared: &SharedRef) -> Html {
    let r = ui.replay.as_ref();
    let duration = r.map_or(ui.flight_span_ms, |r| r.duration_ms);
    // Position: what the server said, or how far the shown track has got.
    let position = match (r, ui.last.as_ref(), ui.first_fix_ms) {
        (Some(r), Some(l), Some(f)) if r.playing => (l.time_ms - f).max(r.position_ms),
        (Some(r), _, _) => r.position_ms,
        _ => 0,
    };
    let start = ui.first_fix_ms.unwrap_or(0);
    // The server's events, plus the phases found in the track where it has none of them.
    let mut events = ui.events.clone();
    for p in &ui.phase_events {
        if !events.iter().any(|e| e.kind == p.kind) {
            let mut p = p.clone();
            if let (true, Some(top)) = (p.kind == "burst", ui.top_alt_m) {
                p.message = format!("burst at {}", units::altitude(top, ui.units));
            }
            events.push(p);
        }
    }
    let m = marks(&events, start, duration);
    let play = {
        let (ui, d, sh) = (ui.clone(), dispatch.clone(), shared.clone());
        move |_| {
            replay(
                &ui,
                &d,
                &sh,
                ReplayControl::Play {
                    speed: ui.replay_speed,
                },
            )
        }
    };
    let pause = {
        let (ui, d, sh) = (ui.clone(), dispatch.clone(), shared.clone());
        move |_| replay(&ui, &d, &sh, ReplayControl::Pause)
    };
    let stop = {
        let (ui, d, sh) = (ui.clone(), dispatch.clone(), shared.clone());
        move |_| replay(&ui, &d, &sh, ReplayControl::Stop)
    };
    let on_speed = {
        let d = dispatch.clone();
        Callback::from(move |e: Event| {
            let v = selected(&e);
            if let Ok(v) = v.parse() {
                d.dispatch(Action::ReplaySpeed(v));
            }
        })
    };
    let on_seek = {
        let (ui, d, sh) = (ui.clone(), dispatch.clone(), shared.clone());
        Callback::from(move |e: MouseEvent| {
            let el = e.target_unchecked_into::<web_sys::HtmlElement>();
            let rect = el.get_bounding_client_rect();
            if rect.width() > 0.0 {
                let f = (e.client_x() as f64 - rect.left()) / rect.width();
                let position_ms = seek_position_ms(f, duration);
                replay(&ui, &d, &sh, ReplayControl::Seek { position_ms });
            }
        })
    };
    let fraction = if duration > 0 {
        (position as f64 / duration as f64).clamp(0.0, 1.0)
    } else {
        0.0
    };
    html! {
        <div id="replay" class="replay">
            <button id="replay-play" onclick={play}>{"▶ play"}</button>
            <button id="replay-pause" onclick={pause}>{"❚❚"}</button>
            <button id="replay-stop" onclick={stop}>{"■"}</button>
            <select id="replay-speed" onchange={on_speed}>
                { for SPEEDS.iter().map(|s| html! {
                    <option value={s.to_string()} selected={*s == ui.replay_speed}>{ format!("{s}×") }</option>
                }) }
            </select>
            <div id="seek" class="seek" onclick={on_seek} title="click to seek">
                <div class="seek-fill" style={format!("width:{:.1}%", fraction * 100.0)}></div>
                { for m.iter().map(|k| html! {
                    <div class={classes!("seek-mark", k.kind.clone())} style={format!("left:{:.1}%", k.fraction * 100.0)}
                        title={k.label.clone()}></div>
                }) }
            </div>
            <div class="seek-time">{ format!("{} / {}", units::duration(position), units::duration(duration)) }</div>
        </div>
    }
}

pub fn view(
    ui: &Ui,
    dispatch: &UseReducerDispatcher<Ui>,
    shared: &SharedRef,
    select: &Callback<Option<i64>>,
) -> Html {
    let newest = {
        let s = select.clone();
        move |_| s.emit(None)
    };
    let on_import = {
        let (ui, d, s) = (ui.clone(), dispatch.clone(), select.clone());
        Callback::from(move |e: Event| {
            let input = e.target_unchecked_into::<web_sys::HtmlInputElement>();
            if let Some(file) = input.files().and_then(|f| f.get(0)) {
                import_flight(&ui, &d, file, s.clone());
            }
        })
    };
    html! {
        <details id="flights" open=true>
            <summary>{"Flights"}</summary>
            <label><input type="checkbox" id="follow-newest" checked={ui.follow_newest} onchange={newest} />
                {"follow the newest (live)"}</label>
            <label class="import">{"Import a recorded flight: "}
                <input type="file" id="import-file" onchange={on_import} /></label>
            <ul class="flight-list">
                { for ui.flights.iter().rev().map(|f| {
                    let s = select.clone();
                    let id = f.id;
                    let current = ui.flight_id == Some(f.id);
                    html! {
                        <li class={classes!("flight", current.then_some("current"))} data-flight={f.id.to_string()}
                            onclick={move |_| s.emit(Some(id))}>
                            { format!("#{} {} ({} fixes)", f.id, f.name, f.fix_count) }
                            if let Some(m) = f.miss_m {
                                <span class="miss" data-miss-m={format!("{m:.1}")}>{ format!(" landed {} from the target", crate::units::distance(m, ui.units)) }</span>
                            }
                            if !ui.flight_activity(f.id).is_empty() {
                                <span class={classes!("activity", ui.flight_activity(f.id))}>{ ui.flight_activity(f.id) }</span>
                            }
                        </li>
                    }
                }) }
            </ul>
            if let Some(id) = ui.flight_id {
                { replay_controls(ui, dispatch, shared) }
                <div class="exports">
                    {"Export: "}
                    { for ["gpx", "kml", "csv", "geojson"].iter().map(|f| html! {
                        <a class="export" href={export_url(id, f)} download="">{ f.to_uppercase() }</a>
                    }) }
                </div>
            }
        </details>
    }
}
