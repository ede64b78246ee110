//! The SVG charts drawn by Yew: altitude against time, and the wind profile (speed and
//! direction against altitude, forecast against measured on the ascent).

use yew::prelude::*;

use crate::charts::{path_d, speed_and_from_deg, ticks, Scale};
use crate::units::Units;

const W: f64 = 280.0;
const H: f64 = 140.0;
const PAD_L: f64 = 44.0;
const PAD_B: f64 = 18.0;

fn axes(
    x: &Scale,
    y: &Scale,
    x_label: &str,
    y_label: &str,
    y_ticks: &[f64],
    x_ticks: &[f64],
) -> Html {
    html! {
        <g class="axes">
            <line x1={PAD_L.to_string()} y1="4" x2={PAD_L.to_string()} y2={(H - PAD_B).to_string()} />
            <line x1={PAD_L.to_string()} y1={(H - PAD_B).to_string()} x2={W.to_string()} y2={(H - PAD_B).to_string()} />
            { for y_ticks.iter().map(|t| html! {
                <text x={(PAD_L - 3.0).to_string()} y={format!("{:.1}", y.px(*t) + 3.0)} text-anchor="end">{ format!("{t}") }</text>
            }) }
            { for x_ticks.iter().map(|t| html! {
                <text x={format!("{:.1}", x.px(*t))} y={(H - 5.0).to_string()} text-anchor="middle">{ format!("{t}") }</text>
            }) }
            <text x={W.to_string()} y={(H - PAD_B - 3.0).to_string()} text-anchor="end" class="label">{ x_label.to_string() }</text>
            <text x={(PAD_L + 3.0).to_string()} y="12" class="label">{ y_label.to_string() }</text>
        </g>
    }
}

/// Altitude (display units) against minutes since the first fix.
pub fn altitude_chart(series: &[(f64, f64)], units: Units) -> Html {
    if series.len() < 2 {
        return html! { <div id="alt-chart" class="chart-empty">{"altitude chart: waiting for fixes"}</div> };
    }
    let pts: Vec<(f64, f64)> = series
        .iter()
        .map(|(t, a)| (t / 60.0, units.alt_value(*a)))
        .collect();
    let x = Scale::fit(pts.iter().map(|p| p.0), PAD_L, W);
    let y = Scale::fit(pts.iter().map(|p| p.1).chain([0.0]), H - PAD_B, 4.0);
    let yt = ticks(y.d0, y.d1, 4);
    let xt = ticks(x.d0, x.d1, 4);
    html! {
        <svg id="alt-chart" class="chart" viewBox={format!("0 0 {W} {H}")} data-points={pts.len().to_string()}>
            { axes(&x, &y, "min", units.alt_unit(), &yt, &xt) }
            <path class="series alt" d={path_d(&pts, &x, &y)} />
        </svg>
    }
}

/// Wind speed and direction (blowing from) against altitude: forecast (the plan's wind
/// source) and measured (the live prediction's ascent bins), each (alt_m, east, north).
pub fn wind_chart(
    forecast: &[(f64, f64, f64)],
    measured: &[(f64, f64, f64)],
    units: Units,
) -> Html {
    type Series = Vec<(f64, f64)>;
    let conv = |w: &[(f64, f64, f64)]| -> (Series, Series) {
        w.iter()
            .map(|(z, e, n)| {
                let (s, d) = speed_and_from_deg(*e, *n);
                let alt = units.alt_value(*z);
                ((units.speed_value(s), alt), (d, alt))
            })
            .unzip()
    };
    let (fs, fd) = conv(forecast);
    let (ms, md) = conv(measured);
    let alts = || fs.iter().chain(&ms).map(|p| p.1);
    let half = W / 2.0;
    let y = Scale::fit(alts(), H - PAD_B, 4.0);
    let xs = Scale::fit(
        fs.iter().chain(&ms).map(|p| p.0).chain([0.0]),
        PAD_L,
        half - 4.0,
    );
    let xd = Scale {
        d0: 0.0,
        d1: 360.0,
        p0: half + 8.0,
        p1: W,
    };
    let yt = ticks(y.d0, y.d1, 4);
    html! {
        <svg id="wind-chart" class="chart" viewBox={format!("0 0 {W} {H}")}
            data-forecast={fs.len().to_string()} data-measured={ms.len().to_string()}>
            { axes(&xs, &y, units.speed_unit(), units.alt_unit(), &yt, &ticks(xs.d0, xs.d1, 3)) }
            <g class="axes">
                <line x1={xd.p0.to_string()} y1={(H - PAD_B).to_string()} x2={W.to_string()} y2={(H - PAD_B).to_string()} />
                { for [0.0, 180.0, 360.0].iter().map(|t| html! {
                    <text x={format!("{:.1}", xd.px(*t))} y={(H - 5.0).to_string()} text-anchor="middle">{ format!("{t}") }</text>
                }) }
                <text x={W.to_string()} y={(H - PAD_B - 3.0).to_string()} text-anchor="end" class="label">{"from °"}</text>
            </g>
            <path class="series forecast" d={path_d(&fs, &xs, &y)} />
            <path class="series measured" d={path_d(&ms, &xs, &y)} />
            <path class="series forecast" d={path_d(&fd, &xd, &y)} />
            <path class="series measured" d={path_d(&md, &xd, &y)} />
        </svg>
    }
}
