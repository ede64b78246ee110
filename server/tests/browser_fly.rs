//! The Fly view's leftovers of issue 14, in headless Chromium: the burst time is the
//! predicted one on the way up and the observed one (the highest fix) after; the header's
//! buttons draw with the fonts a machine without an emoji font has; alert banners on a
//! phone keep the map in view (one line each, folding into a badge that reopens them).

mod support;

use std::time::Duration;

use support::browser::{Browser, Screen};
use support::{track, FakeSerial, Server};
use tokio::sync::Mutex;

static TURN: Mutex<()> = Mutex::const_new(());

/// "HH:MM:SS UTC" of a Unix time, ms.
fn clock(ms: i64) -> String {
    let s = ms.div_euclid(1000).rem_euclid(86_400);
    format!("{:02}:{:02}:{:02} UTC", s / 3600, s / 60 % 60, s % 60)
}

const BURST: &str = "const b = document.getElementById('time-burst'); \
    const s = document.getElementById('status'); \
    return b ? { text: b.textContent, seen: b.dataset.seen, fixes: +s.dataset.fixes, \
      title: b.parentElement.title } : null;";

#[tokio::test(flavor = "multi_thread")]
async fn the_burst_time_is_the_predicted_one_on_the_way_up_and_the_observed_one_after() {
    let _turn = TURN.lock().await;
    let dir = tempfile::tempdir().unwrap();
    let mut tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let browser = Browser::start().await;
    browser.client.goto(&server.base).await.unwrap();
    support::write_up_and_down(&mut tracker, 0, 60);
    let up = browser
        .settled("a predicted burst on the way up", 30, BURST, |v| {
            v["fixes"] == 60 && v["text"].as_str().is_some_and(|t| t.ends_with("UTC"))
        })
        .await;
    assert_ne!(up["seen"], "true", "{up}");
    // Up at 5 m/s from 1,900 m to the planned burst, well after the last fix (10:00:59).
    assert!(up["text"].as_str().unwrap() > "10:01:00 UTC", "{up}");

    support::write_up_and_down(&mut tracker, 60, 300);
    let id = server.wait_for_flight().await;
    let down = browser
        .settled("every fix on the way down", 30, BURST, |v| {
            v["fixes"] == 300
        })
        .await;
    let fixes = track(&server, id, "tracker").await;
    let highest = fixes
        .iter()
        .max_by(|a, b| a.alt_m.unwrap().total_cmp(&b.alt_m.unwrap()))
        .unwrap();
    assert_eq!(down["text"], clock(highest.time_ms).as_str(), "{down}");
    assert_eq!(down["seen"], "true", "{down}");
    assert!(
        down["title"].as_str().unwrap().contains("observed"),
        "{down}"
    );
    println!("console: burst {up} on the way up, {down} after");
    browser.close().await;
}

/// For each button in the header and the alert banner, the characters of its label that
/// draw as the missing-glyph box: drawn on a canvas in the button's own font, they come out
/// the same as a code point no font has (U+10FFFD).
const MISSING_GLYPHS: &str = "const c = document.createElement('canvas'); c.width = 80; c.height = 60; \
    const g = c.getContext('2d'); \
    const draw = (ch, font) => { g.clearRect(0, 0, 80, 60); g.font = font; g.fillStyle = '#000'; \
      g.textBaseline = 'top'; g.fillText(ch, 4, 4); return g.getImageData(0, 0, 80, 60).data.join(''); }; \
    const out = []; \
    for (const b of document.querySelectorAll('.header button, #alerts button')) { \
      const cs = getComputedStyle(b); const font = cs.fontWeight + ' 40px ' + cs.fontFamily; \
      const none = draw('\\u{10FFFD}', font); \
      for (const ch of Array.from(b.textContent.trim())) { \
        if (ch.trim() && draw(ch, font) === none) out.push(b.id + ' ' + ch); } } \
    const m = document.getElementById('mute'); \
    if (!m) return { missing: out, mute: '', pressed: null }; \
    return { missing: out, mute: m.textContent.trim(), pressed: m.getAttribute('aria-pressed') };";

#[tokio::test(flavor = "multi_thread")]
async fn the_header_buttons_draw_with_the_fonts_a_machine_without_emoji_has() {
    let _turn = TURN.lock().await;
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let browser = Browser::start().await;
    browser.client.goto(&server.base).await.unwrap();
    // The check itself sees a box: the code point no font has against itself, and a bell.
    let control = browser
        .js("const c = document.createElement('canvas'); const g = c.getContext('2d'); \
             const draw = ch => { g.clearRect(0, 0, 300, 150); g.font = '40px sans-serif'; \
               g.fillText(ch, 4, 40); return g.getImageData(0, 0, 300, 150).data.join(''); }; \
             return { box: draw('\\u{10FFFC}') === draw('\\u{10FFFD}'), a: draw('a') === draw('\\u{10FFFD}') };")
        .await;
    assert_eq!(control["box"], true, "{control}");
    assert_eq!(control["a"], false, "{control}");
    for pressed in ["false", "true"] {
        let v = browser
            .settled("the header", 20, MISSING_GLYPHS, |v| {
                v["pressed"] == pressed && !v["mute"].as_str().unwrap_or("").is_empty()
            })
            .await;
        assert_eq!(
            v["missing"],
            serde_json::json!([]),
            "labels drawn as boxes: {v}"
        );
        println!("console: header readable with the sound {pressed} muted: {v}");
        browser.click("mute").await;
    }
    browser.close().await;
}

/// The share of the map the alert banner covers (its children's boxes over the map's), the
/// banner's rows and their heights, and whether it is open or a badge.
const BANNER: &str = "const m = document.getElementById('map').getBoundingClientRect(); \
    const a = document.getElementById('alerts'); let area = 0; \
    for (const e of a.children) { const r = e.getBoundingClientRect(); \
      const w = Math.min(r.right, m.right) - Math.max(r.left, m.left); \
      const h = Math.min(r.bottom, m.bottom) - Math.max(r.top, m.top); \
      if (w > 0 && h > 0) area += w * h; } \
    const rows = [...a.querySelectorAll('.alert')]; \
    return { share: area / (m.width * m.height), open: a.dataset.open, kinds: a.dataset.kinds || '', \
      rows: rows.map(r => r.className), heights: rows.map(r => r.getBoundingClientRect().height), \
      badge: !!document.getElementById('alerts-badge') };";

#[tokio::test(flavor = "multi_thread")]
async fn alerts_on_a_phone_cover_little_of_the_map_and_fold_into_a_badge_that_reopens_them() {
    let _turn = TURN.lock().await;
    let dir = tempfile::tempdir().unwrap();
    let (server, mut tracker, _vehicle) = Server::start_with_vehicle(dir.path());
    let browser = Browser::start_on(Screen::Phone).await;
    browser.client.goto(&server.base).await.unwrap();
    let id = server.wait_for_flight().await;
    // The target 60 km west of the launch, into the westerly: out of reach.
    support::upload_target_out_of_reach(&server, id).await;
    support::write_up_and_down(&mut tracker, 0, 300);
    browser
        .settled("the unreachable alert", 60, BANNER, |v| {
            v["kinds"].as_str().unwrap().contains("unreachable")
        })
        .await;
    // The tracker's cable is pulled: a lost link too, three alerts or more in all.
    drop(tracker);
    support::wait_until(
        Duration::from_secs(60),
        "the lost link alerted",
        || browser.js(BANNER),
        |v| v["kinds"].as_str().unwrap_or("").contains("link-lost"),
    )
    .await;
    // The banner stays open long enough to read from here (10 s from the alert itself).
    let t0 = std::time::Instant::now();
    let open = browser
        .settled("a lost link in the banner", 60, BANNER, |v| {
            v["kinds"].as_str().unwrap().contains("link-lost")
                && !v["rows"].as_array().unwrap().is_empty()
        })
        .await;
    let shot_open = browser.screenshot("console-alerts-phone-open.png").await;
    let share = open["share"].as_f64().unwrap();
    assert!(
        share <= 0.08,
        "the banner covers {share:.3} of the map: {open}, {}",
        shot_open.display()
    );
    let heights: Vec<f64> = serde_json::from_value(open["heights"].clone()).unwrap();
    assert!(
        !heights.is_empty() && heights.iter().all(|h| *h <= 24.0),
        "one line each: {open}"
    );
    // Left alone it folds into a badge, after long enough to read it.
    let folded = browser
        .settled("the banner folded", 40, BANNER, |v| {
            v["open"] == "false" && v["badge"] == true
        })
        .await;
    assert!(
        t0.elapsed() >= Duration::from_secs(5),
        "folded {:?} after the alert was seen: {folded}",
        t0.elapsed()
    );
    assert!(folded["share"].as_f64().unwrap() < share, "{folded}");
    // The badge opens them again; the fold button folds them at once; dismissed, nothing.
    browser.click("alerts-badge").await;
    browser
        .settled("the banner reopened", 10, BANNER, |v| {
            v["open"] == "true" && !v["rows"].as_array().unwrap().is_empty()
        })
        .await;
    browser.click("alerts-fold").await;
    browser
        .settled("folded by hand", 10, BANNER, |v| v["badge"] == true)
        .await;
    browser.click("alerts-badge").await;
    browser
        .settled("reopened", 10, BANNER, |v| v["open"] == "true")
        .await;
    browser.click("alerts-dismiss").await;
    let gone = browser
        .settled("dismissed", 10, BANNER, |v| {
            v["rows"].as_array().unwrap().is_empty() && v["badge"] == false
        })
        .await;
    let shot = browser.screenshot("console-alerts-phone.png").await;
    println!(
        "console: open banner covers {share:.3} of the phone's map ({open}); folded {folded}; \
         dismissed {gone}; screenshot {}",
        shot.display()
    );
    browser.close().await;
}
