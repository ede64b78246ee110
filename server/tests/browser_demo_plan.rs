//! The loop a new user closes on the demo, in a real browser: the console opens on the
//! demo's own flight (the server's scenario and forecast), plans it in the browser, the user
//! uploads that mission while the demo vehicle waits on the pad, and the flights list shows
//! how far from the target it landed.

mod support;

use std::time::{Duration, Instant};

use support::browser::Browser;
use support::{wait_for, Server};

const STATE: &str = "const r = document.getElementById('mission-result'); \
    const s = document.getElementById('plan-summary'); \
    const v = id => (document.getElementById(id) || {}).value; \
    const m = document.querySelector('.flight .miss'); \
    return { ok: r ? r.dataset.ok : '', text: r ? r.textContent : '', \
      phase: (document.getElementById('flight-phase') || {}).textContent || '', \
      planned: s ? +s.dataset.waypoints : 0, \
      burst: v('burst-alt'), cut: v('cut-alt'), deploy: v('deploy-alt'), \
      target_lat: v('target-lat'), target_lon: v('target-lon'), \
      airframe: (document.getElementById('airframe') || {dataset: {}}).dataset.airframe, \
      wind: (document.getElementById('wind-label') || {}).textContent, \
      miss: m ? +m.dataset.missM : null, miss_text: m ? m.textContent : '' };";

#[tokio::test(flavor = "multi_thread")]
async fn the_user_plans_the_demo_in_the_console_uploads_it_on_the_pad_and_sees_it_land() {
    let t0 = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    // 300× in flight; on the pad at most 50× (the vehicle's protocol timeouts), 3000 s of
    // pad time: the demo's own upload would go after 30 s, the launch after 60 s (on a busy
    // machine the console has planned after ~11 s and the upload is done after ~21 s).
    let server = Server::start(dir.path(), &["--demo-speed", "300", "--demo-pad-s", "3000"]);
    let browser = Browser::start().await;
    browser.client.goto(&server.base).await.unwrap();
    let ready = wait_for(
        Duration::from_secs(25),
        "the demo on the pad and its flight planned in the console",
        || async {
            let v = browser.js(STATE).await;
            (v["phase"] == "PRELAUNCH" && v["planned"].as_u64().unwrap_or(0) > 0).then_some(v)
        },
    )
    .await;
    // The panel opened on the server's flight, not the built-in example.
    let number = |k: &str| {
        ready[k]
            .as_str()
            .unwrap_or("")
            .parse::<f64>()
            .unwrap_or(f64::NAN)
    };
    assert_eq!(number("burst"), 14_000.0, "{ready}");
    assert_eq!(number("cut"), 12_000.0, "{ready}");
    assert_eq!(number("deploy"), 4_000.0, "{ready}");
    assert_eq!(ready["airframe"], "thesis-parafoil", "{ready}");
    assert_eq!(
        ready["wind"], "the demo flight's forecast (server)",
        "{ready}"
    );
    let planned_at = t0.elapsed();

    browser.click("tab-fly").await;
    browser.click("mission-upload").await;
    browser
        .client
        .send_alert_text(&server.token())
        .await
        .unwrap();
    browser.client.accept_alert().await.unwrap();
    let sent = wait_for(Duration::from_secs(30), "the upload result", || async {
        let v = browser.js(STATE).await;
        (v["ok"] != "").then_some(v)
    })
    .await;
    assert_eq!(sent["ok"], "true", "upload failed: {}", sent["text"]);
    assert_eq!(sent["phase"], "PRELAUNCH", "uploaded on the pad: {sent}");
    let uploaded_at = t0.elapsed();

    let landed = wait_for(
        Duration::from_secs(150),
        "the demo's miss in the flights list",
        || async {
            let v = browser.js(STATE).await;
            (!v["miss"].is_null()).then_some(v)
        },
    )
    .await;
    let shot = browser.screenshot("console-demo-user-plan.png").await;
    let id = server.wait_for_flight().await;
    let events: Vec<homeward_wire::FlightEvent> = server
        .get_json(&format!("/api/flights/{id}/events"))
        .await
        .unwrap();
    let uploads = events.iter().filter(|e| e.kind == "mission_result").count();
    let flight: homeward_wire::Flight = server
        .get_json(&format!("/api/flights/{id}"))
        .await
        .unwrap();
    let miss = landed["miss"].as_f64().unwrap();
    println!(
        "demo with the user's plan: planned at {:.1} s, uploaded at {:.1} s, landed {miss:.1} m \
         from the target at {:.1} s; screenshot {}",
        planned_at.as_secs_f64(),
        uploaded_at.as_secs_f64(),
        t0.elapsed().as_secs_f64(),
        shot.display()
    );
    // The user's upload was the only one: the demo did not send its own plan.
    assert_eq!(uploads, 1, "{events:#?}");
    let (lat, lon) = (number("target_lat"), number("target_lon"));
    let target = flight.target.expect("the uploaded target");
    assert!(
        (target.lat_deg - lat).abs() < 1e-5 && (target.lon_deg - lon).abs() < 1e-5,
        "the flight's target is the console's: {target:?} vs {lat}, {lon}"
    );
    assert_eq!(flight.miss_m.map(|m| m.round()), Some(miss.round()));
    assert!(
        landed["miss_text"]
            .as_str()
            .unwrap()
            .contains("from the target"),
        "{landed}"
    );
    // The bound of demo_flight.rs for the demo's own plan: the same plan, the same vehicle.
    assert!(miss < 50.0, "{landed}");
    browser.close().await;
}
