//! Mission upload: the planned waypoints and parameters for review, the upload with progress
//! per item, and what the autopilot read back (the mission, its home = the target, each
//! parameter) beside what the plan holds.

use yew::prelude::*;

use crate::requests::{set_token, upload};
use crate::state::Ui;
use crate::units;

/// Whether two waypoints agree to what the autopilot stores (1e-7° and centimetres).
fn same(a: &homeward_wire::Waypoint, b: &homeward_wire::Waypoint) -> bool {
    (a.lat_deg - b.lat_deg).abs() < 2e-7
        && (a.lon_deg - b.lon_deg).abs() < 2e-7
        && (a.alt_m - b.alt_m).abs() < 0.05
}

/// Status of item `i` of `n` at upload progress `p`.
fn item_state(i: usize, n: usize, p: f64, done: bool) -> &'static str {
    if done || (i as f64 + 1.0) <= p * n as f64 + 1e-9 {
        "sent"
    } else {
        "waiting"
    }
}

pub fn view(ui: &Ui, dispatch: &UseReducerDispatcher<Ui>) -> Html {
    let u = ui.units;
    let up = &ui.upload;
    let list = if up.sent.is_empty() {
        &ui.plan.waypoints
    } else {
        &up.sent
    };
    let n = list.len();
    let done = up.result.as_ref().is_some_and(|r| r.ok);
    let on_upload = {
        let (ui, d) = (ui.clone(), dispatch.clone());
        move |_| upload(&ui, &d)
    };
    let forget = {
        let d = dispatch.clone();
        move |_| set_token(&d, None)
    };
    html! {
        <details id="mission" open=true>
            <summary>{"Mission"}</summary>
            <button id="mission-upload" onclick={on_upload} disabled={up.running || ui.plan.waypoints.is_empty()}>
                { format!("Upload {} waypoints", ui.plan.waypoints.len()) }
            </button>
            if ui.token.is_some() { <button id="forget-token" onclick={forget}>{"forget token"}</button> }
            <table class="waypoints">
                <tr><th>{"#"}</th><th>{"lat"}</th><th>{"lon"}</th><th>{"alt"}</th><th>{"upload"}</th><th>{"read back"}</th></tr>
                { for list.iter().enumerate().map(|(i, w)| {
                    let state = if up.running || up.result.is_some() { item_state(i, n, up.progress, done) } else { "" };
                    // The last item is the target: it goes as the vehicle's home, not as a waypoint.
                    let back = up.result.as_ref().map(|r| match (r.read_back.get(i), &r.target) {
                        (Some(b), _) if same(w, b) => "✓ match",
                        (Some(_), _) => "✗ differs",
                        (None, Some(t)) if i + 1 == n && same(w, t) => "✓ match (home)",
                        (None, _) => "✗ missing",
                    });
                    html! {
                        <tr class="waypoint" data-state={state}>
                            <td>{ i + 1 }</td>
                            <td>{ format!("{:.5}", w.lat_deg) }</td>
                            <td>{ format!("{:.5}", w.lon_deg) }</td>
                            <td>{ units::altitude(w.alt_m, u) }</td>
                            <td>{ state }</td>
                            <td class="read-back">{ back.unwrap_or("") }</td>
                        </tr>
                    }
                }) }
            </table>
            <table class="params" id="mission-params">
                <tr><th>{"parameter"}</th><th>{"plan"}</th><th>{"vehicle"}</th></tr>
                { for ui.plan.params.iter().map(|p| {
                    let back = up.result.as_ref().and_then(|r| r.params.iter().find(|b| b.name == p.name));
                    html! {
                        <tr class="param" data-name={p.name.clone()} data-matches={back.map(|b| b.matches.to_string()).unwrap_or_default()}>
                            <td>{ &p.name }</td>
                            <td>{ format!("{}", p.value as f32) }</td>
                            <td>{ back.and_then(|b| b.read_back).map(|v| format!("{}{}", v as f32, if back.is_some_and(|b| b.matches) { " ✓" } else { " ✗" })).unwrap_or_default() }</td>
                        </tr>
                    }
                }) }
            </table>
            <progress id="mission-progress" max="1" value={up.progress.to_string()}></progress>
            <div id="mission-result" data-uploads={ui.uploads_done.to_string()} data-ok={up.result.as_ref().map(|r| r.ok.to_string()).unwrap_or_default()}>
                { &up.message }
                if let Some(r) = &up.result {
                    { format!(" — {} frames, {} retries, {} read back", r.frames_sent, r.retries, r.read_back.len()) }
                }
            </div>
        </details>
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halfway_through_four_items_the_first_two_are_sent() {
        let s: Vec<_> = (0..4).map(|i| item_state(i, 4, 0.5, false)).collect();
        assert_eq!(s, ["sent", "sent", "waiting", "waiting"]);
        assert_eq!(item_state(3, 4, 0.0, true), "sent");
    }

    #[test]
    fn a_read_back_rounded_to_the_autopilots_precision_still_matches() {
        let a = homeward_wire::Waypoint {
            lat_deg: 39.5450001,
            lon_deg: -103.163,
            alt_m: 1500.0,
        };
        let b = homeward_wire::Waypoint {
            lat_deg: 39.545,
            lon_deg: -103.1630001,
            alt_m: 1500.01,
        };
        assert!(same(&a, &b));
        assert!(!same(&a, &homeward_wire::Waypoint { alt_m: 1510.0, ..b }));
    }
}
