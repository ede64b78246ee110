//! The launch-window panel in headless Chromium: the console's scenario, moved under the
//! real GFS sample the server loaded (`--wind`), planned at every launch hour on the server;
//! one bar per hour, coloured by reachability; a click makes that hour the launch time and
//! shows the server's plan of it.

mod support;

use std::time::Duration;

use support::browser::Browser;
use support::{wait_until, Server};

#[tokio::test(flavor = "multi_thread")]
async fn the_window_panel_plans_the_hours_and_a_click_loads_one() {
    let dir = tempfile::tempdir().unwrap();
    let (server, _tracker) = Server::start_with_florida_forecast(dir.path());
    let browser = Browser::start().await;
    browser.client.goto(&server.base).await.unwrap();
    wait_until(
        Duration::from_secs(30),
        "the browser's first plan",
        || browser.js("const s = document.getElementById('plan-summary'); return s ? +s.dataset.waypoints : 0;"),
        |v| v.as_u64().unwrap_or(0) > 0,
    )
    .await;
    // The scenario of tests/cli_window.rs, typed into the panel's fields (SI units).
    let fields = [
        ("launch-lat", "28.60"),
        ("launch-lon", "-82.40"),
        ("launch-alt", "20"),
        ("target-lat", "28.66"),
        ("target-lon", "-81.70"),
        ("target-alt", "10"),
        ("u-wind-speed", "1"),
        ("u-wind-dir", "5"),
        ("u-start", "500"),
        ("u-airspeed", "0.5"),
        ("u-margin", "100"),
        ("launch-time", "2017-04-25T18:00"),
        ("window-hours", "10"),
    ];
    for (id, value) in fields {
        browser
            .js(&format!(
                "const e = document.getElementById('{id}'); e.value = '{value}'; \
                 e.dispatchEvent(new Event('change', {{bubbles: true}})); return true;"
            ))
            .await;
    }
    browser.click("plan-window").await;
    browser
        .client
        .send_alert_text(&server.token())
        .await
        .unwrap();
    browser.client.accept_alert().await.unwrap();
    let panel = wait_until(
        Duration::from_secs(60),
        "ten launch hours in the window panel",
        || {
            browser.js(
                "const p = document.getElementById('launch-window'); \
                 const bars = [...p.querySelectorAll('.window-hour')]; \
                 return { running: p.dataset.running, status: document.getElementById('window-status').textContent, \
                   bars: bars.map(b => ({ go: b.classList.contains('go'), margin: b.dataset.marginM, ms: +b.dataset.launchMs })) };",
            )
        },
        |v| v["running"] == "false" && v["bars"].as_array().is_some_and(|b| b.len() == 10),
    )
    .await;
    let status = panel["status"].as_str().unwrap_or_default();
    assert!(status.contains("GFS run 2017-04-24T06:00:00Z"), "{status}");
    for b in panel["bars"].as_array().unwrap() {
        // Green exactly where the aim is inside the robust region.
        let inside = b["margin"]
            .as_str()
            .and_then(|m| m.parse::<f64>().ok())
            .is_some_and(|m| m >= -1.0);
        assert_eq!(b["go"].as_bool(), Some(inside), "{b}");
    }
    browser.screenshot("launch_window.png").await;

    // 2017-04-26T00:00Z, the seventh bar: it becomes the console's launch time.
    browser
        .js("document.querySelector('.window-hour[data-launch-ms=\"1493164800000\"]').click(); return true;")
        .await;
    wait_until(
        Duration::from_secs(10),
        "the clicked hour as the launch time",
        || browser.js("return document.getElementById('launch-time').value;"),
        |v| v == "2017-04-26T00:00",
    )
    .await;
    // ... and the map and the summary show the server's plan of that hour on its forecast.
    let summary = wait_until(
        Duration::from_secs(30),
        "the server's plan of the clicked hour",
        || {
            browser.js(
                "const s = document.getElementById('plan-summary'); \
                 return { source: s.dataset.source, waypoints: +s.dataset.waypoints, text: s.textContent };",
            )
        },
        |v| v["source"] == "server" && v["waypoints"].as_u64().unwrap_or(0) > 0,
    )
    .await;
    assert!(
        summary["text"]
            .as_str()
            .unwrap_or_default()
            .contains("guided miss"),
        "{summary}"
    );
    browser.screenshot("launch_window_hour.png").await;
    browser.close().await;
}
