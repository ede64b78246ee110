//! The console as a chase team uses it (issue 14), in headless Chromium at desktop and
//! phone sizes: planning fields keep what is typed while live fixes arrive, the map
//! follows the payload, the payload's position, the predicted times and the chase car's
//! distance and ETA, alerts (a target out of reach too), the phone layout and the night
//! theme, the offline base map.
//! Screenshots go to target/screenshots/. The tests take turns (one browser at a time).

mod support;

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use fantoccini::Locator;
use support::browser::{Browser, Screen};
use support::{epoch, wait_for, FakeSerial, Server};
use tokio::sync::Mutex;

static TURN: Mutex<()> = Mutex::const_new(());

/// A tracker sending one fix every `period` from a thread, moving `step_deg` east each
/// time from (lat, lon) at `alt_m`, until dropped.
struct Feed {
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Feed {
    fn start(
        tracker: &mut FakeSerial,
        period: Duration,
        from: (f64, f64, f64),
        step_deg: f64,
    ) -> Feed {
        let stop = Arc::new(AtomicBool::new(false));
        let mut out = std::fs::File::from(tracker.master_clone());
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            let mut k = 0u32;
            while !flag.load(Ordering::Relaxed) {
                let t = 120_000 + k;
                let hhmmss = format!("{:02}{:02}{:02}", t / 3600 % 24, t / 60 % 60, t % 60);
                let lon = from.1 + step_deg * k as f64;
                let _ = out.write_all(epoch(&hhmmss, from.0, lon, from.2).as_bytes());
                let _ = out.flush();
                k += 1;
                std::thread::sleep(period);
            }
        });
        Feed {
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for Feed {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// A server and a browser showing its console.
struct Console {
    /// The tracker on a pseudo-terminal (none: the server flies its demo).
    tracker: Option<FakeSerial>,
    server: Server,
    browser: Browser,
    _dir: tempfile::TempDir,
}

impl Console {
    /// A server with a silent tracker on a pseudo-terminal.
    async fn open(screen: Screen) -> Console {
        Self::open_with(screen, false, None).await
    }

    /// A server flying its demo at `demo_speed` × real time when given one (else with a
    /// tracker pseudo-terminal), the page seen in the night colours when `dark`.
    async fn open_with(screen: Screen, dark: bool, demo_speed: Option<&str>) -> Console {
        let dir = tempfile::tempdir().unwrap();
        let (tracker, server) = match demo_speed {
            Some(speed) => (None, Server::start(dir.path(), &["--demo-speed", speed])),
            None => {
                let t = FakeSerial::new();
                let s = Server::start(dir.path(), &["--tracker", &t.path]);
                (Some(t), s)
            }
        };
        let browser = Browser::start_on(screen).await;
        browser.set_dark(dark).await;
        let t0 = Instant::now();
        browser.client.goto(&server.base).await.unwrap();
        wait_for(Duration::from_secs(20), "the console's map", || async {
            let v = browser
                .js("const s = document.getElementById('status'); \
                     return s ? s.dataset.mapReady === 'true' : false;")
                .await;
            v.as_bool().unwrap_or(false).then_some(())
        })
        .await;
        let paint = browser
            .js(
                "const p = performance.getEntriesByName('first-contentful-paint')[0]; \
                 return p ? p.startTime : null;",
            )
            .await;
        println!(
            "console ({screen:?}): map ready {} ms after navigation, first contentful paint {paint} ms",
            t0.elapsed().as_millis()
        );
        Console {
            tracker,
            server,
            browser,
            _dir: dir,
        }
    }

    async fn js(&self, body: &str) -> serde_json::Value {
        self.browser.js(body).await
    }

    /// Waits until the script (a `return` body) gives something other than null/false.
    async fn until(&self, what: &str, secs: u64, body: &str) -> serde_json::Value {
        wait_for(Duration::from_secs(secs), what, || async {
            let v = self.browser.js(body).await;
            (!v.is_null() && v != false).then_some(v)
        })
        .await
    }

    async fn click(&self, css: &str) {
        self.browser
            .client
            .find(Locator::Css(css))
            .await
            .unwrap_or_else(|e| panic!("no {css}: {e}"))
            .click()
            .await
            .unwrap_or_else(|e| panic!("cannot click {css}: {e}"));
    }

    async fn fixes(&self) -> u64 {
        self.browser
            .js("const s = document.getElementById('status'); return s ? +s.dataset.fixes : 0;")
            .await
            .as_u64()
            .unwrap_or(0)
    }

    async fn wait_fixes(&self, n: u64, what: &str) -> u64 {
        wait_for(Duration::from_secs(20), what, || async {
            let f = self.fixes().await;
            (f >= n).then_some(f)
        })
        .await
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn a_burst_altitude_typed_at_human_speed_survives_live_updates() {
    let _turn = TURN.lock().await;
    let mut c = Console::open(Screen::Desktop).await;
    let _feed = Feed::start(
        c.tracker.as_mut().unwrap(),
        Duration::from_millis(200),
        (39.6, -104.0, 1600.0),
        0.0001,
    );
    let before = c.wait_fixes(2, "live fixes on the console").await;
    let field = c
        .browser
        .client
        .find(Locator::Id("burst-alt"))
        .await
        .unwrap();
    field.click().await.unwrap();
    c.browser
        .js("document.getElementById('burst-alt').select(); return null;")
        .await;
    // 150 ms per key, as a person types, while fixes re-render the console.
    for key in "30000".chars() {
        field.send_keys(&key.to_string()).await.unwrap();
        tokio::time::sleep(Duration::from_millis(150)).await;
    }
    // Several live renders later the field still holds the uncommitted text.
    c.wait_fixes(before + 8, "more live fixes while the text is uncommitted")
        .await;
    let typed = c
        .browser
        .js("return document.getElementById('burst-alt').value;")
        .await;
    assert_eq!(typed, "30000", "the half-typed field was not reset");
    // WebDriver's Enter key commits the field.
    field.send_keys("\u{E007}").await.unwrap();
    let summary = wait_for(Duration::from_secs(10), "the replan at 30000 m", || async {
        let v = c
            .browser
            .js("return document.getElementById('plan-summary').textContent;")
            .await;
        v.as_str()
            .is_some_and(|s| s.contains("burst 30000 m"))
            .then_some(v)
    })
    .await;
    let value = c
        .browser
        .js("return document.getElementById('burst-alt').value;")
        .await;
    assert_eq!(
        value, "30000.00",
        "the committed value reads back: {summary}"
    );
    let _ = &c.server;
    c.browser.close().await;
}

/// Rectangles of the map, the two panels and the burst point, and the share of the map
/// no panel covers (panels do not overlap each other).
const LAYOUT: &str = "const r = id => { const e = document.getElementById(id); \
      if (!e) return null; const b = e.getBoundingClientRect(); \
      return { l: b.left, t: b.top, r: b.right, b: b.bottom, w: b.width, h: b.height }; }; \
    const map = r('map'), st = r('status'), side = r('side'); \
    const clip = p => p ? Math.max(0, Math.min(p.r, map.r) - Math.max(p.l, map.l)) * \
                          Math.max(0, Math.min(p.b, map.b) - Math.max(p.t, map.t)) : 0; \
    const vw = window.innerWidth, vh = window.innerHeight; \
    const free = (Math.min(map.w, vw) * Math.min(map.h, vh) - clip(st) - clip(side)) / (vw * vh); \
    const burst = document.querySelector('path.hw-burst'); \
    let bc = null; if (burst) { const b = burst.getBoundingClientRect(); \
      bc = { x: (b.left + b.right) / 2, y: (b.top + b.bottom) / 2 }; } \
    const inside = (p, q) => p && q && q.x >= p.l && q.x <= p.r && q.y >= p.t && q.y <= p.b; \
    const inMap = bc && bc.x >= 0 && bc.x <= vw && bc.y >= 0 && bc.y <= vh; \
    return { vw, vh, free, burstShown: !!inMap, burstCovered: inside(st, bc) || inside(side, bc), \
      theme: document.documentElement.dataset.theme, \
      bg: getComputedStyle(document.getElementById('status')).backgroundColor, \
      sheet: document.getElementById('side').className };";

/// Mean of the RGB channels of a CSS `rgb(…)`/`rgba(…)` colour, 0–255.
fn brightness(css: &serde_json::Value) -> f64 {
    let s = css.as_str().unwrap_or_default();
    let v: Vec<f64> = s
        .trim_start_matches(|c: char| !c.is_ascii_digit())
        .split([',', ')'])
        .filter_map(|p| p.trim().parse().ok())
        .take(3)
        .collect();
    assert_eq!(v.len(), 3, "not an rgb colour: {s}");
    v.iter().sum::<f64>() / 3.0
}

#[tokio::test(flavor = "multi_thread")]
async fn on_a_phone_at_night_the_map_keeps_the_screen_and_panels_fold_into_tabs() {
    let _turn = TURN.lock().await;
    let c = Console::open_with(Screen::Phone, true, None).await;
    let closed = c.js(LAYOUT).await;
    assert_eq!(
        (closed["vw"].as_f64(), closed["vh"].as_f64()),
        (Some(390.0), Some(844.0)),
        "{closed}"
    );
    assert_eq!(
        closed["theme"], "dark",
        "the night theme follows the system: {closed}"
    );
    assert!(brightness(&closed["bg"]) < 80.0, "dark panels: {closed}");
    assert!(
        closed["sheet"].as_str().unwrap().contains("sheet-closed"),
        "{closed}"
    );
    assert!(
        closed["free"].as_f64().unwrap() > 0.7,
        "the folded panels leave the map: {closed}"
    );

    // The Plan tab opens the sheet; "Whole flight" frames the flight where no panel is.
    c.click("#tab-plan").await;
    c.browser
        .settled(
            "the sheet open",
            10,
            "return document.getElementById('side').className;",
            |v| v.as_str().is_some_and(|s| s.contains("sheet-open")),
        )
        .await;
    c.click("#fit-plan").await;
    let open = c
        .browser
        .settled(
            "the whole flight framed beside the open sheet",
            15,
            LAYOUT,
            |v| v["burstShown"] == true,
        )
        .await;
    assert!(open["free"].as_f64().unwrap() > 0.35, "{open}");
    assert_eq!(
        open["burstCovered"], false,
        "the burst point is not under a panel: {open}"
    );

    // The mission upload is one tab away, on screen without scrolling.
    c.click("#tab-fly").await;
    let upload = c
        .js(
            "const b = document.getElementById('mission-upload').getBoundingClientRect(); \
             return { top: b.top, bottom: b.bottom, h: window.innerHeight };",
        )
        .await;
    assert!(
        upload["bottom"].as_f64().unwrap() <= upload["h"].as_f64().unwrap()
            && upload["top"].as_f64().unwrap() > 0.0,
        "the upload button is visible: {upload}"
    );
    let shot = c.browser.screenshot("console-phone-night-plan.png").await;
    println!(
        "console: phone layout {closed} → {open}, screenshot {}",
        shot.display()
    );

    // The toggle goes back to day colours.
    c.click("#theme").await;
    let day = c
        .until(
            "the day theme",
            5,
            "return document.documentElement.dataset.theme === 'light' ? \
        getComputedStyle(document.getElementById('status')).backgroundColor : null;",
        )
        .await;
    assert!(brightness(&day) > 200.0, "light panels: {day}");
    let _ = &c.server;
    c.browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn planning_at_a_desk_shows_the_base_map_explained_shapes_and_times() {
    let _turn = TURN.lock().await;
    let c = Console::open(Screen::Desktop).await;
    let t0 = Instant::now();
    c.until(
        "the base map",
        20,
        "return document.getElementById('map').dataset.basemap === '3' ? true : null;",
    )
    .await;
    println!(
        "console: base map drawn {} ms after the map",
        t0.elapsed().as_millis()
    );
    let grid = c
        .js("return document.querySelectorAll('.grid-tile').length;")
        .await;
    assert_eq!(grid, 0, "no grid band or giant labels");
    c.click("#fit-plan").await;
    let layout = c
        .browser
        .settled("the flight framed", 15, LAYOUT, |v| v["burstShown"] == true)
        .await;
    assert_eq!(
        layout["burstCovered"], false,
        "the flight panel leaves the burst point: {layout}"
    );

    // Every legend swatch is a colour the map draws with, and the legend says what
    // nominal and robust mean.
    let legend = c
        .js("const sw = [...document.querySelectorAll('.legend .swatch')].map(s => s.dataset.colour); \
             const drawn = [...document.querySelectorAll('path.hw-burst, path.hw-ascent, path.hw-landing, path.hw-guided, path.hw-free-fall')] \
               .map(p => p.getAttribute('fill') !== 'none' && p.classList.contains('hw-burst') ? p.getAttribute('fill') : p.getAttribute('stroke')); \
             return { sw, drawn, note: document.getElementById('regions-note').textContent };")
        .await;
    let swatches = legend["sw"].as_array().unwrap();
    for colour in legend["drawn"].as_array().unwrap() {
        assert!(
            swatches.contains(colour),
            "{colour} is in the legend: {legend}"
        );
    }
    let note = legend["note"].as_str().unwrap();
    assert!(
        note.contains("Nominal") && note.contains("Robust"),
        "{note}"
    );

    // Shapes explain themselves on hover: the burst says its altitude and time. The pointer
    // event goes to the burst's own path (at this zoom the nominal landing region can lie
    // over the point under it, and would answer a real pointer instead).
    let tip = c
        .until(
            "the burst tooltip",
            10,
            "const b = document.querySelector('path.hw-burst'); \
             b.dispatchEvent(new MouseEvent('mouseover', { bubbles: true, view: window })); \
             const t = [...document.querySelectorAll('.leaflet-tooltip')].map(t => t.textContent) \
               .find(t => t.includes('burst')); return t || null;",
        )
        .await;
    let tip = tip.as_str().unwrap();
    assert!(
        tip.contains("burst at 28000 m") && tip.contains("UTC"),
        "{tip}"
    );

    // The plan's times: burst 5282 s (1:28:02) after the launch at the next whole hour.
    let times = c
        .js("return document.getElementById('plan-times').textContent;")
        .await;
    let times = times.as_str().unwrap();
    assert!(
        times.contains(":28:0") && times.contains("UTC, landing"),
        "{times}"
    );
    let flight = times.rsplit("flight ").next().unwrap();
    assert!(
        flight.split(':').count() == 3 && flight > "1:28:02",
        "{times}"
    );

    // The Monte Carlo names the airframe it flew; in imperial units the summary reads miles
    // or feet, and the tooltip feet.
    c.click("#run-monte-carlo").await;
    let mc = c
        .until(
            "the Monte Carlo summary",
            60,
            "const m = document.getElementById('mc-summary'); return m ? m.textContent : null;",
        )
        .await;
    assert!(
        mc.as_str().unwrap().contains("thesis-parafoil airframe"),
        "{mc}"
    );
    c.click("#units").await;
    let mc = c
        .until(
            "the summary in imperial units",
            5,
            "const t = document.getElementById('mc-summary').textContent; \
        return / (ft|mi) /.test(t) ? t : null;",
        )
        .await;
    assert!(!mc.as_str().unwrap().contains(" km "), "{mc}");
    let shot = c.browser.screenshot("console-planning-desktop.png").await;
    println!("console: planning at a desk, screenshot {}", shot.display());
    let _ = &c.server;
    c.browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_header_says_live_only_while_the_tracker_delivers_and_alerts_when_it_is_lost() {
    let _turn = TURN.lock().await;
    let mut c = Console::open(Screen::Desktop).await;
    let link = "const l = document.getElementById('link-status'); \
        return { text: l.textContent.trim(), class: l.className, colour: getComputedStyle(l).color, \
          alerts: document.getElementById('alerts').dataset.kinds, beeps: +document.getElementById('alerts').dataset.beeps };";
    let silent = c
        .until(
            "the link table",
            10,
            &format!("const v = (() => {{ {link} }})(); return v.text !== 'offline' ? v : null;"),
        )
        .await;
    assert_ne!(
        silent["text"], "live",
        "a silent tracker is not live: {silent}"
    );
    assert!(
        !silent["class"].as_str().unwrap().contains("ok"),
        "{silent}"
    );
    let feed = Feed::start(
        c.tracker.as_mut().unwrap(),
        Duration::from_millis(300),
        (39.6, -104.0, 1600.0),
        0.0,
    );
    let live = c
        .until(
            "live",
            10,
            &format!("const v = (() => {{ {link} }})(); return v.text === 'live' ? v : null;"),
        )
        .await;
    assert!(live["class"].as_str().unwrap().contains("ok"), "{live}");
    // The tracker's cable is pulled: not live any more, an alert and its sound.
    drop(feed);
    drop(c.tracker.take());
    let lost = c
        .until(
            "the link lost",
            20,
            &format!(
                "const v = (() => {{ {link} }})(); \
            return v.text !== 'live' && (v.alerts || '').includes('link-lost') ? v : null;"
            ),
        )
        .await;
    assert!(!lost["class"].as_str().unwrap().contains("ok"), "{lost}");
    assert!(
        lost["beeps"].as_u64().unwrap() >= 1,
        "an alert sound: {lost}"
    );
    let banner = c
        .js("return [...document.querySelectorAll('#alerts .alert')].map(a => a.className);")
        .await;
    assert!(banner.to_string().contains("alert-link-lost"), "{banner}");
    println!("console: header {silent} → {live} → {lost}");
    c.browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_night_chase_on_a_phone_follows_the_payload_with_distances_and_alerts() {
    let _turn = TURN.lock().await;
    // The demo at 150×: ascent to 12 km, cut-down, free fall, canopy at 4 km, landing.
    let c = Console::open_with(Screen::Phone, true, Some("150")).await;
    // The chase car waits 20 km south-west of the launch.
    c.browser.set_position(&c.server.base, 39.50, -104.20).await;
    c.click("#tab-fly").await;
    c.click("#chase-gps").await;
    c.click("#follow").await;
    c.click("#sheet-toggle").await;
    // The sound muted before the flight's alerts: they show, silently. (That an alert beeps
    // unmuted is the link test's; here burst, deployment and landing come seconds apart at
    // this speed, too close to mute between them on a loaded machine.)
    c.click("#mute").await;
    c.until(
        "the sound muted",
        5,
        "return document.getElementById('mute').getAttribute('aria-pressed') === 'true' ? true : null;",
    )
    .await;

    // The payload marker carries its position; the panel has it to copy and as a geo: link.
    let payload = c
        .until("the payload on the map", 30, "const m = document.querySelector('.hw-payload .hw-payload-pos'); \
            const s = document.getElementById('status'); \
            if (!m || !m.textContent || +s.dataset.fixes < 5) return null; \
            return { marker: m.textContent, panel: document.getElementById('payload-pos').textContent, \
              geo: document.getElementById('payload-geo').getAttribute('href'), lat: +s.dataset.lat, lon: +s.dataset.lon };")
        .await;
    let geo = payload["geo"].as_str().unwrap();
    let (lat, lon) = (
        payload["lat"].as_f64().unwrap(),
        payload["lon"].as_f64().unwrap(),
    );
    // Compared as numbers: a prefix of the rounded latitude fails whenever it rounds up.
    let geo_ll: Vec<f64> = geo
        .trim_start_matches("geo:")
        .split(',')
        .map(|p| p.parse().unwrap())
        .collect();
    assert!(
        (geo_ll[0] - lat).abs() < 1e-5 && (geo_ll[1] - lon).abs() < 1e-5,
        "{payload}"
    );
    let panel_text = payload["panel"].as_str().unwrap();
    let parsed: Vec<f64> = panel_text.split(", ").map(|p| p.parse().unwrap()).collect();
    assert!(
        (parsed[0] - lat).abs() < 0.01 && (parsed[1] - lon).abs() < 0.01,
        "{payload}"
    );

    // The chase car: distance, bearing and ETA to the payload and to the predicted landing.
    let chase = c
        .until("the chase legs", 15, "const p = document.getElementById('chase-payload'), l = document.getElementById('chase-landing'); \
            return p && l && p.textContent.includes('ETA') ? { payload: p.textContent, landing: l.textContent } : null;")
        .await;
    // The launch is ~20 km north-east of the car.
    let km: f64 = chase["payload"]
        .as_str()
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((10.0..40.0).contains(&km), "{chase}");
    assert!(
        chase["payload"].as_str().unwrap().contains(" at 0"),
        "a bearing to the north-east: {chase}"
    );

    // Followed: the payload stays in the middle of the map while it drifts east.
    let off = c
        .until("the payload in the middle of the map", 20, "const m = document.querySelector('.hw-payload'), \
            map = document.getElementById('map'); if (!m) return null; \
            const a = m.getBoundingClientRect(), b = map.getBoundingClientRect(); \
            const d = Math.hypot(a.left + a.width / 2 - (b.left + b.width / 2), a.top + a.height / 2 - (b.top + b.height / 2)); \
            return d < 40 ? d : null;")
        .await;

    // Burst, deployment and the times; then the landing.
    let alerts = "const a = document.getElementById('alerts'); \
        return { kinds: a.dataset.kinds || '', beeps: +a.dataset.beeps, count: +a.dataset.count, \
          burst: document.getElementById('time-burst').textContent, landing: document.getElementById('time-landing').textContent, \
          flight: document.getElementById('time-flight').textContent, header: document.getElementById('link-status').textContent };";
    let deployed = c
        .until(
            "burst and deployment alerts",
            90,
            &format!(
                "const v = (() => {{ {alerts} }})(); \
            return v.kinds.includes('burst') && v.kinds.includes('deployment') ? v : null;"
            ),
        )
        .await;
    assert!(
        deployed["landing"].as_str().unwrap().ends_with("UTC"),
        "a landing time: {deployed}"
    );
    assert_eq!(deployed["header"], "live", "{deployed}");
    let marker = c
        .js("return document.querySelectorAll('.hw-landing-marker').length;")
        .await;
    assert_eq!(marker, 1, "the predicted landing is marked");
    let shot = c.browser.screenshot("console-chase-phone-night.png").await;
    let landed = c
        .until(
            "the landing alert",
            90,
            &format!(
                "const v = (() => {{ {alerts} }})(); return v.kinds.includes('landing') ? v : null;"
            ),
        )
        .await;
    assert!(
        landed["count"].as_u64().unwrap() >= 3,
        "burst, deployment and landing alerts: {landed}"
    );
    assert_eq!(landed["beeps"], 0, "muted: no sound: {landed}");
    println!(
        "console: chase {chase}, payload {off:.0} px from the middle, alerts {landed}; screenshot {}",
        shot.display()
    );
    c.browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_target_out_of_reach_of_the_descent_raises_an_alert_with_the_best_landing_left() {
    let _turn = TURN.lock().await;
    let dir = tempfile::tempdir().unwrap();
    let (server, mut tracker, _vehicle) = Server::start_with_vehicle(dir.path());
    let browser = Browser::start_on(Screen::Desktop).await;
    browser.client.goto(&server.base).await.unwrap();
    let id = server.wait_for_flight().await;
    // The target 60 km west of the launch, into the westerly: out of reach.
    support::upload_target_out_of_reach(&server, id).await;
    // Up at 5 m/s for 3 minutes, then down at 5 m/s, drifting east at 10 m/s.
    support::write_up_and_down(&mut tracker, 0, 300);
    // The sound is counted in the render after the banner's: wait for both.
    let alert = wait_for(Duration::from_secs(30), "the unreachable alert and its sound", || async {
        let v = browser
            .js("const a = document.getElementById('alerts'); \
                 const b = [...a.querySelectorAll('.alert-unreachable')].map(x => x.textContent); \
                 return (a.dataset.kinds || '').includes('unreachable') && b.length && +a.dataset.beeps >= 1 ? \
                   { kinds: a.dataset.kinds, beeps: +a.dataset.beeps, banner: b[0] } : null;")
            .await;
        (!v.is_null()).then_some(v)
    })
    .await;
    assert!(
        alert["banner"]
            .as_str()
            .unwrap()
            .contains("best landing left"),
        "{alert}"
    );
    assert!(alert["beeps"].as_u64().unwrap() >= 1, "{alert}");
    let shot = browser.screenshot("console-unreachable-desktop.png").await;
    println!("console: {alert}, screenshot {}", shot.display());
    browser.close().await;
}
