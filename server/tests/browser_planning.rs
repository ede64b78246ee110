//! The planning console in a real browser: the in-browser planner draws the burst point,
//! the landing regions and the corridors; dragging the target or a waypoint with the mouse
//! replans; the unit switch changes every displayed value; the altitude slider and the
//! layer toggles; the in-browser Monte Carlo; an uploaded sounding as the wind source.
//! The tests take turns (one browser and one server at a time on a small machine).

mod support;

use std::time::{Duration, Instant};
use tokio::sync::Mutex;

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

/// One browser at a time.
static TURN: Mutex<()> = Mutex::const_new(());

/// A server (with a silent tracker the test may write to) and a browser showing the
/// console with its plan drawn.
struct Console {
    tracker: FakeSerial,
    _server: Server,
    browser: Browser,
    _dir: tempfile::TempDir,
}

impl Console {
    async fn open() -> (Console, serde_json::Value) {
        let dir = tempfile::tempdir().unwrap();
        let tracker = FakeSerial::new();
        let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
        let browser = Browser::start().await;
        let t0 = Instant::now();
        browser.client.goto(&server.base).await.unwrap();
        // The map is drawn in an effect and the summary in the render after it, so one
        // snapshot may catch the map a plan ahead of the summary: wait for them to agree.
        let first = wait_for(
            Duration::from_secs(20),
            "the planned layers, as many as the plan summary counts",
            || async {
                let v = browser.js(COUNTS).await;
                let drawn = |layer: &str, counted: &str| {
                    v[layer].as_u64().unwrap_or(0) > 0
                        && v["summary"][counted].as_str().and_then(|s| s.parse().ok())
                            == v[layer].as_u64()
                };
                (drawn("corridors", "corridors") && drawn("waypoints", "waypoints")).then_some(v)
            },
        )
        .await;
        println!(
            "console: plan layers drawn {} ms after navigation, replanned in {} ms in the browser",
            t0.elapsed().as_millis(),
            first["summary"]["computeMs"].as_str().unwrap_or("?")
        );
        let c = Console {
            tracker,
            _server: server,
            browser,
            _dir: dir,
        };
        (c, first)
    }

    async fn click(&self, id: &str) {
        self.browser
            .client
            .find(Locator::Id(id))
            .await
            .unwrap()
            .click()
            .await
            .unwrap();
    }

    /// Drags the first element matching `css` by (dx, dy) px in three mouse moves.
    async fn drag(&self, css: &str, dx: f64, dy: f64) {
        let element = self.browser.client.find(Locator::Css(css)).await.unwrap();
        let step = |f: f64| PointerAction::MoveBy {
            duration: Some(Duration::from_millis(50)),
            x: dx * f,
            y: dy * f,
        };
        let drag = MouseActions::new("mouse".into())
            .then(PointerAction::MoveToElement {
                element,
                duration: None,
                x: 0.0,
                y: 0.0,
            })
            .then(PointerAction::Down {
                button: MOUSE_BUTTON_LEFT,
            })
            .then(step(0.2))
            .then(step(0.4))
            .then(step(0.4))
            .then(PointerAction::Up {
                button: MOUSE_BUTTON_LEFT,
            });
        self.browser.client.perform_actions(drag).await.unwrap();
    }

    /// Clicks the map (dx, dy) px from its centre.
    async fn click_map(&self, dx: f64, dy: f64) {
        let map = self.browser.client.find(Locator::Id("map")).await.unwrap();
        let click = MouseActions::new("mouse".into())
            .then(PointerAction::MoveToElement {
                element: map,
                duration: None,
                x: dx,
                y: dy,
            })
            .then(PointerAction::Down {
                button: MOUSE_BUTTON_LEFT,
            })
            .then(PointerAction::Up {
                button: MOUSE_BUTTON_LEFT,
            });
        self.browser.client.perform_actions(click).await.unwrap();
    }

    /// Frames the guided descent (where the drags happen) and waits for the view to settle.
    async fn show_descent(&self) {
        self.click("fit-descent").await;
        tokio::time::sleep(Duration::from_millis(600)).await;
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn the_plan_draws_one_burst_two_landing_regions_and_the_counted_corridors() {
    let _turn = TURN.lock().await;
    let (c, first) = Console::open().await;
    // One burst marker and a nominal and a robust landing region (`open` waited for as
    // many corridor polygons and waypoints on the map as the plan summary counts).
    assert_eq!(first["burst"], 1, "burst markers");
    assert_eq!(first["landing"], 2, "landing regions");
    assert_eq!(first["landing_robust"], 1, "robust landing regions");

    c.click("fit-plan").await;
    tokio::time::sleep(Duration::from_millis(600)).await;
    let shot = c.browser.screenshot("console-plan.png").await;
    println!("console: screenshot {}", shot.display());
    c.show_descent().await;
    let shot = c.browser.screenshot("console-descent.png").await;
    println!("console: screenshot {}", shot.display());
    c.browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn dragging_the_target_moves_the_corridors_but_not_the_landing_region() {
    let _turn = TURN.lock().await;
    let (c, _) = Console::open().await;
    c.show_descent().await;
    let before = c.browser.js(COUNTS).await;

    // Drag the target marker 25 px left and 15 px up with the mouse.
    c.drag(".hw-target", -25.0, -15.0).await;
    let after = wait_for(
        Duration::from_secs(10),
        "a replan after the drag",
        || async {
            let v = c.browser.js(COUNTS).await;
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

    c.browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn dragging_a_waypoint_bends_the_guided_path_and_keeps_the_corridors() {
    let _turn = TURN.lock().await;
    let (c, _) = Console::open().await;
    c.show_descent().await;
    // Dragging the first waypoint 25 px north bends the guided path; the corridors stay.
    let after = c.browser.js(COUNTS).await;
    c.drag(".hw-waypoint-drag", 0.0, -25.0).await;
    let bent = wait_for(
        Duration::from_secs(10),
        "the guided path through the moved waypoint",
        || async {
            let v = c.browser.js(COUNTS).await;
            (v["guided_d"] != after["guided_d"]).then_some(v)
        },
    )
    .await;
    assert_eq!(
        bent["corridor_d"], after["corridor_d"],
        "corridors unchanged by a waypoint"
    );

    c.browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_unit_switch_changes_the_flight_panel_the_inputs_and_the_plan_summary() {
    let _turn = TURN.lock().await;
    let (mut c, _) = Console::open().await;
    // A fix from the tracker gives the flight panel an altitude to show.
    for i in 0..3 {
        c.tracker.write(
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
            let v = c.browser.js(texts).await;
            v["alt"]
                .as_str()
                .is_some_and(|a| a.ends_with(" m"))
                .then_some(v)
        },
    )
    .await;
    assert_eq!(metric["alt"], "1600 m");
    c.click("units").await;
    let imperial = wait_for(Duration::from_secs(5), "imperial units", || async {
        let v = c.browser.js(texts).await;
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

    c.browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_altitude_slider_shows_one_stage_and_the_toggle_hides_all_corridors() {
    let _turn = TURN.lock().await;
    let (c, _) = Console::open().await;
    // The altitude slider shows one stage's corridor (nominal and robust) at a time.
    let set_slider = |v: u32| {
        format!(
            "const s = document.getElementById('corridor-alt'); s.value = '{v}'; \
             s.dispatchEvent(new Event('input', {{ bubbles: true }})); return true;"
        )
    };
    c.browser.js(&set_slider(1)).await;
    let one = wait_for(Duration::from_secs(5), "one corridor stage", || async {
        let v = c
            .browser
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
    c.browser.js(&set_slider(0)).await;

    // Hiding the corridor layer takes its polygons off the map.
    c.browser
        .client
        .find(Locator::Css("input[data-layer=Corridors]"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    let hidden = wait_for(Duration::from_secs(5), "corridors hidden", || async {
        let v = c.browser.js(COUNTS).await;
        (v["corridors"] == 0).then_some(v)
    })
    .await;
    assert_eq!(hidden["landing"], 2, "other layers stay");

    c.browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_browser_monte_carlo_draws_one_landing_per_descent() {
    let _turn = TURN.lock().await;
    let (c, _) = Console::open().await;
    // Monte Carlo in the browser: one scatter point per simulated descent.
    let t_mc = Instant::now();
    c.click("run-monte-carlo").await;
    let mc = wait_for(
        Duration::from_secs(60),
        "the Monte Carlo scatter",
        || async {
            let v = c
                .browser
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

    c.browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn an_uploaded_sounding_becomes_the_wind_source() {
    let _turn = TURN.lock().await;
    let (c, _) = Console::open().await;
    // Uploading a sounding (a real Wyoming TEXT:LIST file) makes it the wind source.
    let wind_d = "return { format: document.getElementById('wind-format').value, \
        d: [...document.querySelectorAll('#wind-chart path.forecast')].map(p => p.getAttribute('d')) };";
    let before = c.browser.js(wind_d).await;
    let sounding = std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| support::repo_root().join("../shared/data"))
        .join("wind/wyoming_textlist_03808_Camborne_2012-06-22_12Z.txt");
    c.browser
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
            let v = c.browser.js(wind_d).await;
            (v["format"] == "wyoming").then_some(v)
        },
    )
    .await;
    assert_ne!(after["d"], before["d"], "the wind chart shows the sounding");
    c.browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_map_click_sets_the_target_or_in_launch_mode_the_launch() {
    let _turn = TURN.lock().await;
    let (c, _) = Console::open().await;
    c.show_descent().await;
    let inputs = "return { target: document.getElementById('target-lat').value, \
        launch: document.getElementById('launch-lat').value };";
    let before = c.browser.js(inputs).await;
    // 120 px above the map's centre (clear of the side panel and the flight panel).
    c.click_map(100.0, -120.0).await;
    let moved = wait_for(
        Duration::from_secs(5),
        "the target at the click",
        || async {
            let v = c.browser.js(inputs).await;
            (v["target"] != before["target"]).then_some(v)
        },
    )
    .await;
    assert_eq!(moved["launch"], before["launch"], "the launch stays");
    let lat = |v: &serde_json::Value, k: &str| v[k].as_str().unwrap().parse::<f64>().unwrap();
    assert!(
        lat(&moved, "target") > lat(&before, "target"),
        "clicked north of the centre"
    );

    c.click("click-launch").await;
    c.click_map(100.0, 120.0).await;
    let launched = wait_for(
        Duration::from_secs(5),
        "the launch at the click",
        || async {
            let v = c.browser.js(inputs).await;
            (v["launch"] != before["launch"]).then_some(v)
        },
    )
    .await;
    assert_eq!(launched["target"], moved["target"], "the target stays");
    c.browser.close().await;
}
