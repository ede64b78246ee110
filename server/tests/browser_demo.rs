//! The run command's default, in a real browser: with no device the server flies its demo
//! flight, and the console's map follows it — the track grows, the tracker marker moves and
//! the autopilot's phase leaves PRELAUNCH.

mod support;

use std::time::Duration;

use support::browser::Browser;
use support::{wait_for, Server};

#[tokio::test(flavor = "multi_thread")]
async fn the_demo_flight_moves_on_the_console_map() {
    let dir = tempfile::tempdir().unwrap();
    // 100× real time: off the pad after 6 s, then climbing and drifting east.
    let server = Server::start(dir.path(), &["--demo-speed", "100"]);
    let browser = Browser::start().await;
    browser.client.goto(&server.base).await.unwrap();
    let read = || async {
        browser
            // Before the console's first render there is no status element yet.
            .js("const s = document.getElementById('status'); \
                 if (!s) return {fixes: 0, lon: null, marker: null, phase: ''}; \
                 const m = document.querySelector('.hw-position-tracker'); \
                 return {fixes: +s.dataset.fixes, lon: +s.dataset.lon, \
                         marker: m ? new DOMMatrix(getComputedStyle(m).transform).m41 : null, \
                         phase: (document.getElementById('flight-phase') || {}).textContent || ''};")
            .await
    };
    let first = wait_for(
        Duration::from_secs(30),
        "the demo's first fixes on the map",
        || async {
            let v = read().await;
            (v["fixes"].as_u64().unwrap_or(0) > 0 && !v["marker"].is_null()).then_some(v)
        },
    )
    .await;
    let later = wait_for(
        Duration::from_secs(60),
        "the balloon drifting east under the marker",
        || async {
            let v = read().await;
            let moved = v["marker"]
                .as_f64()
                .zip(first["marker"].as_f64())
                .is_some_and(|(a, b)| a - b > 20.0);
            (moved && v["lon"].as_f64() > first["lon"].as_f64()).then_some(v)
        },
    )
    .await;
    assert!(
        later["fixes"].as_u64() > first["fixes"].as_u64(),
        "the track grew: {first} → {later}"
    );
    let shot = browser.screenshot("console-demo.png").await;
    println!(
        "demo: {} → {} fixes, screenshot {}",
        first["fixes"],
        later["fixes"],
        shot.display()
    );
    browser.close().await;
}

/// The untouched demo, as a new user sees it: the server plans and uploads the flight, it
/// lands, and the flights list says how far from the target.
#[tokio::test(flavor = "multi_thread")]
async fn the_untouched_demo_lands_and_the_console_shows_its_miss() {
    let dir = tempfile::tempdir().unwrap();
    // 300× real time (50× on the pad): landed in about 25 s.
    let server = Server::start(dir.path(), &["--demo-speed", "300"]);
    let browser = Browser::start().await;
    browser.client.goto(&server.base).await.unwrap();
    let miss = wait_for(
        Duration::from_secs(90),
        "the demo's miss in the flights list",
        || async {
            let v = browser
                .js("const m = document.querySelector('.flight .miss'); \
                     return m ? {miss: +m.dataset.missM, text: m.textContent} : null;")
                .await;
            (!v.is_null()).then_some(v)
        },
    )
    .await;
    let wind = browser
        .js("return document.getElementById('wind-label').textContent;")
        .await;
    assert_eq!(
        wind, "the demo flight's forecast (server)",
        "the panel plans on the demo's forecast, labelled"
    );
    let shot = browser.screenshot("console-demo-landed.png").await;
    println!("demo: console shows {miss}, screenshot {}", shot.display());
    let m = miss["miss"].as_f64().unwrap();
    // The bound of demo_flight.rs (the thesis spiral's drift in a wind 1 m/s off the forecast).
    assert!(m < 400.0, "{miss}");
    assert!(
        miss["text"].as_str().unwrap().contains("from the target"),
        "{miss}"
    );
    browser.close().await;
}
