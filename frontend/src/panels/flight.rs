//! The flight panel: the numbers a flight director watches, link health, the autopilot's
//! servo output, and the altitude and wind charts.

use homeward_wire::StoreState;
use yew::prelude::*;

use super::chart_view::{altitude_chart, wind_chart};
use crate::state::Ui;
use crate::telemetry::age_s;
use crate::units;

fn row(id: &'static str, label: &'static str, value: Option<String>) -> Html {
    html! {
        <tr><th>{ label }</th><td id={id}>{ value.unwrap_or_else(|| "–".into()) }</td></tr>
    }
}

pub fn view(ui: &Ui) -> Html {
    let u = ui.units;
    let s = &ui.state;
    let phase = ui
        .status
        .as_ref()
        .map(|st| st.phase.to_string())
        .unwrap_or_else(|| s.phase.to_string());
    let sl_rate = ui
        .prediction
        .as_ref()
        .and_then(|p| p.sea_level_descent_rate_mps)
        .or(s.sea_level_descent_rate_mps);
    // The server's estimate when it sends one, else the console's own from the fixes.
    let measured = ui
        .prediction
        .as_ref()
        .map(|p| p.measured_winds.clone())
        .filter(|w| !w.is_empty())
        .unwrap_or_else(|| ui.measured_winds.to_vec());
    html! {
        <div id="flight">
            <table class="readout">
                { row("flight-alt", "Altitude", s.alt_m.map(|a| units::altitude(a, u))) }
                { row("flight-vrate", "Vertical rate", s.vertical_rate_mps.map(|v| units::vertical_rate(v, u))) }
                { row("flight-slrate", "Descent (sea level)", sl_rate.map(|v| units::vertical_rate(-v, u))) }
                { row("flight-speed", "Ground speed", s.ground_speed_mps.map(|v| units::speed(v, u))) }
                { row("flight-course", "Course", s.course_deg.map(units::degrees)) }
                { row("flight-phase", "Phase", Some(phase)) }
                { row("flight-target", "To target", s.distance_to_target_m.zip(s.bearing_to_target_deg)
                    .map(|(d, b)| format!("{} at {}", units::distance(d, u), units::degrees(b)))) }
                { row("flight-servo", "Servo", ui.status.as_ref().and_then(|st| st.servo_us).map(|us| format!("{us} µs"))) }
                { row("flight-onboard-wind", "On-board wind", ui.status.as_ref()
                    .and_then(|st| st.wind_east_mps.zip(st.wind_north_mps))
                    .map(|(e, n)| format!("{} from {}", units::speed(e.hypot(n), u),
                        units::degrees((e.atan2(n).to_degrees() + 180.0).rem_euclid(360.0))))) }
                { for ui.status.iter().flat_map(|st| st.error_counts.iter()).map(|(k, n)| html! {
                    <tr><th>{ k.clone() }</th><td>{ n }</td></tr>
                }) }
            </table>
            <table class="links" id="links">
                { for ui.links.iter().map(|l| html! {
                    <tr class={if l.connected { "ok" } else { "down" }}>
                        <th>{ l.link.clone() }</th>
                        <td>{ age_s(ui.now_ms, l.last_rx_ms).map(|a| format!("{a:.0} s ago")).unwrap_or_else(|| "no data".into()) }</td>
                        <td title="records / bad checksum / malformed / reconnects">
                            { format!("{} rec, {} bad, {} junk, {} reconn", l.records, l.bad_checksum, l.malformed, l.reconnects) }
                        </td>
                        // The store refusing writes: the records wait in the server's spool, or are lost.
                        if l.store != StoreState::Ok {
                            <td class="store-down" title={l.store_error.clone().unwrap_or_default()}>
                                { format!("store {}: {} waiting, {} lost", l.store.as_str(), l.spooled_records, l.dropped_records) }
                            </td>
                        }
                    </tr>
                }) }
            </table>
            { altitude_chart(&ui.alt_series, u) }
            { wind_chart(&ui.plan.forecast_winds, &measured, u) }
        </div>
    }
}
