//! The planning console in a real browser: the in-browser planner draws the burst point,
//! the landing regions and the corridors; dragging the target with the mouse replans and
//! moves the corridors but not the landing region; the unit switch changes every
//! displayed value; a layer toggle hides its polygons.

mod support;

use std::time::{Duration, Instant};

use fantoccini::actions::{InputSource, MouseActions, PointerAction, MOUSE_BUTTON_LEFT};
use fantoccini::Locator;
use support::browser::Browser;
use support::{epoch, wait_for, FakeSerial, Server};

/// Leading number of a displayed value ("4727 m" → 4727).
fn number(text: &serde_json::Value) -> f64 {
    let s = text.as_str().unwrap_or_default();
    let digits: String = s
        .chars()
        .skip_while(|c| !(c.is_ascii_digit() || *c == '-' || *c == '+'))
        .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+'))
        .collect();
    digits
        .parse()
        .unwrap_or_else(|_| panic!("no number in {s:?}"))
}

const COUNTS: &str = "if (!document.getElementById('plan-summary')) return { corridors: 0 }; \
    return { \
    burst: document.querySelectorAll('path.hw-burst').length, \
    landing: document.querySelectorAll('path.hw-landing').length, \
    landing_robust: document.querySelectorAll('path.hw-landing.hw-robust').length, \
    corridors: document.querySelectorAll('path.hw-corridor').length, \
    waypoints: document.querySelectorAll('.hw-waypoint').length, \
    guided_d: [...document.querySelectorAll('path.hw-guided')].map(p => p.getAttribute('d')), \
    summary: document.getElementById('plan-summary').dataset, \
    landing_d: [...document.querySelectorAll('path.hw-landing')].map(p => p.getAttribute('d')), \
    corridor_d: [...document.querySelectorAll('path.hw-corridor')].map(p => p.getAttribute('d')), \
    target_lat: document.getElementById('target-lat').value };";

#[tokio::test(flavor = "multi_thread")]
async fn dragging_the_target_replans_the_corridors_in_the_browser() {
    let dir = tempfile::tempdir().unwrap();
    let mut tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let browser = Browser::start().await;

    let t0 = Instant::now();
    browser.client.goto(&server.base).await.unwrap();
    let first = wait_for(Duration::from_secs(20), "the planned layers", || async {
        let v = browser.js(COUNTS).await;
        (v["corridors"].as_u64().unwrap_or(0) > 0).then_some(v)
    })
    .await;
    println!(
        "console: plan layers drawn {} ms after navigation, replanned in {} ms in the browser",
        t0.elapsed().as_millis(),
        first["summary"]["computeMs"].as_str().unwrap_or("?")
    );
    // One burst marker, a nominal and a robust landing region, and as many corridor
    // polygons on the map as the plan summary counts.
    assert_eq!(first["burst"], 1, "burst markers");
    assert_eq!(first["landing"], 2, "landing regions");
    assert_eq!(first["landing_robust"], 1, "robust landing regions");
    let corridors: u64 = first["summary"]["corridors"]
        .as_str()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(first["corridors"].as_u64().unwrap(), corridors);
    let waypoints: u64 = first["summary"]["waypoints"]
        .as_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!(waypoints > 0);
    assert_eq!(first["waypoints"].as_u64().unwrap(), waypoints);

    browser
        .client
        .find(Locator::Id("fit-plan"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_millis(600)).await;
    let shot = browser.screenshot("console-plan.png").await;
    println!("console: screenshot {}", shot.display());
    // Zoomed in on the guided descent for the drags.
    browser
        .client
        .find(Locator::Id("fit-descent"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_millis(600)).await;
    let shot = browser.screenshot("console-descent.png").await;
    println!("console: screenshot {}", shot.display());

    let before = browser.js(COUNTS).await;

    // Drag the target marker 25 px left and 15 px up with the mouse.
    let target = browser
        .client
        .find(Locator::Css(".hw-target"))
        .await
        .unwrap();
    let step = |x, y| PointerAction::MoveBy {
        duration: Some(Duration::from_millis(50)),
        x,
        y,
    };
    let drag = MouseActions::new("mouse".into())
        .then(PointerAction::MoveToElement {
            element: target,
            duration: None,
            x: 0.0,
            y: 0.0,
        })
        .then(PointerAction::Down {
            button: MOUSE_BUTTON_LEFT,
        })
        .then(step(-5.0, -3.0))
        .then(step(-10.0, -6.0))
        .then(step(-10.0, -6.0))
        .then(PointerAction::Up {
            button: MOUSE_BUTTON_LEFT,
        });
    browser.client.perform_actions(drag).await.unwrap();
    let after = wait_for(
        Duration::from_secs(10),
        "a replan after the drag",
        || async {
            let v = browser.js(COUNTS).await;
            (v["target_lat"] != before["target_lat"] && v["corridors"].as_u64().unwrap_or(0) > 0)
                .then_some(v)
        },
    )
    .await;
    // Up on the screen is north: the target's latitude grew.
    let lat = |v: &serde_json::Value| v["target_lat"].as_str().unwrap().parse::<f64>().unwrap();
    assert!(lat(&after) > lat(&before), "target moved north");
    assert_ne!(
        after["corridor_d"], before["corridor_d"],
        "corridors follow the target"
    );
    assert_eq!(
        after["landing_d"], before["landing_d"],
        "the landing region does not"
    );

    // Dragging the first waypoint bends the guided path; the corridors stay.
    let waypoint = browser
        .client
        .find(Locator::Css(".hw-waypoint-drag"))
        .await
        .unwrap();
    let drag = MouseActions::new("mouse".into())
        .then(PointerAction::MoveToElement {
            element: waypoint,
            duration: None,
            x: 0.0,
            y: 0.0,
        })
        .then(PointerAction::Down {
            button: MOUSE_BUTTON_LEFT,
        })
        .then(step(0.0, -5.0))
        .then(step(0.0, -10.0))
        .then(step(0.0, -10.0))
        .then(PointerAction::Up {
            button: MOUSE_BUTTON_LEFT,
        });
    browser.client.perform_actions(drag).await.unwrap();
    let bent = wait_for(
        Duration::from_secs(10),
        "the guided path through the moved waypoint",
        || async {
            let v = browser.js(COUNTS).await;
            (v["guided_d"] != after["guided_d"]).then_some(v)
        },
    )
    .await;
    assert_eq!(
        bent["corridor_d"], after["corridor_d"],
        "corridors unchanged by a waypoint"
    );

    // A fix from the tracker gives the flight panel an altitude to show.
    for i in 0..3 {
        tracker.write(
            epoch(
                &format!("1000{i:02}"),
                39.6,
                -104.0 + 0.004 * i as f64,
                1600.0,
            )
            .as_bytes(),
        );
    }
    let texts = "return { alt: document.getElementById('flight-alt').textContent, \
        deploy: document.getElementById('plan-deploy').textContent, \
        burst: document.getElementById('burst-alt').value, \
        units: document.getElementById('status').dataset.units };";
    let metric = wait_for(
        Duration::from_secs(10),
        "the tracker's altitude",
        || async {
            let v = browser.js(texts).await;
            v["alt"]
                .as_str()
                .is_some_and(|a| a.ends_with(" m"))
                .then_some(v)
        },
    )
    .await;
    assert_eq!(metric["alt"], "1600 m");
    browser
        .client
        .find(Locator::Id("units"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    let imperial = wait_for(Duration::from_secs(5), "imperial units", || async {
        let v = browser.js(texts).await;
        (v["units"] == "imperial").then_some(v)
    })
    .await;
    // 1600 m is 5249 ft; 28 km burst is 91863.52 ft; the deployment altitude scales alike.
    assert_eq!(imperial["alt"], "5249 ft");
    assert_eq!(imperial["burst"], "91863.52");
    let ratio = number(&imperial["deploy"]) / number(&metric["deploy"]);
    assert!(
        (ratio - 1.0 / 0.3048).abs() < 0.001,
        "deploy altitude ratio {ratio}"
    );
    assert!(imperial["deploy"].as_str().unwrap().ends_with(" ft"));

    // The altitude slider shows one stage's corridor (nominal and robust) at a time.
    let set_slider = |v: u32| {
        format!(
            "const s = document.getElementById('corridor-alt'); s.value = '{v}'; \
             s.dispatchEvent(new Event('input', {{ bubbles: true }})); return true;"
        )
    };
    browser.js(&set_slider(1)).await;
    let one = wait_for(Duration::from_secs(5), "one corridor stage", || async {
        let v = browser
            .js(
                "return { n: document.querySelectorAll('path.hw-corridor').length, \
                          label: document.getElementById('corridor-label').textContent };",
            )
            .await;
        v["label"]
            .as_str()
            .is_some_and(|l| l.starts_with("corridor at"))
            .then_some(v)
    })
    .await;
    let n = one["n"].as_u64().unwrap();
    assert!((1..=2).contains(&n), "one stage's corridors: {one}");
    browser.js(&set_slider(0)).await;

    // Hiding the corridor layer takes its polygons off the map.
    browser
        .client
        .find(Locator::Css("input[data-layer=Corridors]"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    let hidden = wait_for(Duration::from_secs(5), "corridors hidden", || async {
        let v = browser.js(COUNTS).await;
        (v["corridors"] == 0).then_some(v)
    })
    .await;
    assert_eq!(hidden["landing"], 2, "other layers stay");

    // Monte Carlo in the browser: one scatter point per simulated descent.
    let t_mc = Instant::now();
    browser
        .client
        .find(Locator::Id("run-monte-carlo"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    let mc = wait_for(
        Duration::from_secs(60),
        "the Monte Carlo scatter",
        || async {
            let v = browser
                .js("const m = document.getElementById('mc-summary'); \
                 return { runs: m ? m.dataset.runs : null, text: m ? m.textContent : '', \
                          points: document.querySelectorAll('path.hw-scatter').length };")
                .await;
            v["runs"].is_string().then_some(v)
        },
    )
    .await;
    println!(
        "console: in-browser Monte Carlo of {} descents in {} ms: {}",
        mc["runs"].as_str().unwrap_or("?"),
        t_mc.elapsed().as_millis(),
        mc["text"].as_str().unwrap_or("")
    );
    assert_eq!(mc["runs"], "50", "{}", mc["text"]);
    assert_eq!(mc["points"], 50);

    // Uploading a sounding (a real Wyoming TEXT:LIST file) makes it the wind source.
    let wind_d = "return { format: document.getElementById('wind-format').value, \
        d: [...document.querySelectorAll('#wind-chart path.forecast')].map(p => p.getAttribute('d')) };";
    let before = browser.js(wind_d).await;
    let sounding = std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| support::repo_root().join("../shared/data"))
        .join("wind/wyoming_textlist_03808_Camborne_2012-06-22_12Z.txt");
    browser
        .client
        .find(Locator::Id("wind-file"))
        .await
        .unwrap()
        .send_keys(&sounding.canonicalize().unwrap().to_string_lossy())
        .await
        .unwrap();
    let after = wait_for(
        Duration::from_secs(10),
        "the sounding as wind source",
        || async {
            let v = browser.js(wind_d).await;
            (v["format"] == "wyoming").then_some(v)
        },
    )
    .await;
    assert_ne!(after["d"], before["d"], "the wind chart shows the sounding");
    browser.close().await;
}
