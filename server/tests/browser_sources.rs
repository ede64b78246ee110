//! Several sources of one flight in the console: the NS-95 balloon's two APRS trackers
//! (real packets over a TNC2 serial port) and a chase car (NMEA on its own port) are drawn
//! as their own tracks in their own colours, the status panel follows the primary payload
//! (there is no NMEA tracker) and shows how far each source is from it by the server's rule
//! (the newest fix against the primary's nearest in time), updated live as a new packet
//! arrives; when the server's primary changes (the configured one is heard after another),
//! the console follows it.

mod support;

use std::time::Duration;

use support::browser::Browser;
use support::{epoch, ns95_packets, track, wait_for, wait_until, FakeSerial, Server};
use tokio::sync::Mutex;

/// One browser at a time: the tests' timings assume the machine is not shared by two.
static TURN: Mutex<()> = Mutex::const_new(());

const STATE: &str = "const stroke = n => { \
      const p = document.querySelector('path.hw-track-' + n); \
      return p ? p.getAttribute('stroke') : null; }; \
    const a = document.getElementById('apart'); \
    const s = document.getElementById('status'); \
    const payload = document.querySelector('.hw-payload'); \
    return { ten: stroke('W3EAX-10'), eleven: stroke('W3EAX-11'), chase: stroke('chase'), \
      apart: a ? a.textContent : '', fixes: s ? +s.dataset.fixes : 0, \
      lat: s ? s.dataset.lat : '', payload: payload ? payload.className : '' };";

/// The figures of the panel's "A ↔ B 833 m · A ↔ C 6.12 km" as (A, B, metres, rounding m).
fn figures(text: &str) -> Vec<(String, String, f64, f64)> {
    text.split(" · ")
        .filter(|s| !s.trim().is_empty())
        .map(|s| {
            let (a, rest) = s.trim().split_once(" ↔ ").expect("A ↔ B");
            let mut w = rest.split(' ');
            let (b, n, unit) = (w.next().unwrap(), w.next().unwrap(), w.next().unwrap());
            let n: f64 = n.parse().unwrap();
            let (m, round) = match unit {
                "m" => (n, 0.5),
                "km" => (n * 1000.0, 5.0),
                other => panic!("unit {other} in {text:?}"),
            };
            (a.to_string(), b.to_string(), m, round)
        })
        .collect()
}

/// The server's distances of each of `others` from the primary (`/sources`: a source's
/// newest fix against the primary's fix nearest in time), m.
async fn expected(server: &Server, id: i64, others: &[&str]) -> Vec<f64> {
    let s: homeward_wire::FlightSources = server
        .get_json(&format!("/api/flights/{id}/sources"))
        .await
        .expect("the flight's sources");
    others
        .iter()
        .map(|o| {
            s.sources
                .iter()
                .find(|x| x.source.as_str() == *o)
                .and_then(|x| x.distance_to_primary_m)
                .unwrap_or_else(|| panic!("{o} measured from the primary: {s:?}"))
        })
        .collect()
}

fn agrees(shown: &[(String, String, f64, f64)], want: &[(&str, f64)]) -> bool {
    shown.len() == want.len()
        && shown.iter().zip(want).all(|((a, b, m, round), (name, d))| {
            a == "W3EAX-10" && b == name && (m - d).abs() <= round + 1e-3 * d
        })
}

#[tokio::test(flavor = "multi_thread")]
async fn two_payloads_and_the_chase_car_get_their_own_colours_and_distances() {
    let _turn = TURN.lock().await;
    let dir = tempfile::tempdir().unwrap();
    let mut tnc = FakeSerial::new();
    let mut car = FakeSerial::new();
    let server = Server::start(
        dir.path(),
        &[
            "--tracker",
            &format!("tnc2:{}", tnc.path),
            "--chase",
            &car.path,
            "--callsign",
            "W3EAX-10",
            "--callsign",
            "W3EAX-11",
        ],
    );
    // W3EAX-10 is the first callsign and has the most fixes (5; W3EAX-11's second packet is
    // a digipeated copy of its first): the flight's primary.
    for p in ns95_packets("W3EAX-10", 5)
        .into_iter()
        .chain(ns95_packets("W3EAX-11", 3))
    {
        tnc.write(format!("{p}\r\n").as_bytes());
    }
    car.write(epoch("150000", 39.70, -77.30, 250.0).as_bytes());
    let id = server.wait_for_flight().await;
    wait_for(Duration::from_secs(20), "every fix stored", || async {
        let s: homeward_wire::FlightSources = server
            .get_json(&format!("/api/flights/{id}/sources"))
            .await?;
        let n = |name: &str| {
            s.sources
                .iter()
                .find(|x| x.source.as_str() == name)
                .map(|x| x.fixes)
        };
        (n("W3EAX-10") == Some(5) && n("W3EAX-11") == Some(2) && n("chase") == Some(1))
            .then_some(())
    })
    .await;

    let browser = Browser::start().await;
    browser.client.goto(&server.base).await.unwrap();
    let v = wait_until(
        Duration::from_secs(30),
        "three tracks and two distances",
        || browser.js(STATE),
        |v| v["chase"].is_string() && figures(v["apart"].as_str().unwrap_or("")).len() == 2,
    )
    .await;
    let colours = [&v["ten"], &v["eleven"], &v["chase"]];
    assert!(colours.iter().all(|c| c.is_string()), "{v}");
    assert!(
        colours[0] != colours[1] && colours[0] != colours[2] && colours[1] != colours[2],
        "each source its own colour: {v}"
    );
    // With no NMEA tracker the panels follow the primary payload: its fixes, its position.
    let primary = track(&server, id, "W3EAX-10").await;
    assert_eq!(v["fixes"], primary.len(), "{v}");
    let lat = format!("{:.6}", primary.last().unwrap().lat_deg);
    assert_eq!(v["lat"], lat.as_str(), "{v}");
    assert!(
        v["payload"]
            .as_str()
            .unwrap()
            .contains("hw-position-W3EAX-10"),
        "{v}"
    );
    let d = expected(&server, id, &["W3EAX-11", "chase"]).await;
    let shown = figures(v["apart"].as_str().unwrap());
    assert!(
        agrees(&shown, &[("W3EAX-11", d[0]), ("chase", d[1])]),
        "{shown:?} against {d:?}"
    );

    // A later packet of W3EAX-11 (15:00:30 UTC, 34,936 ft) moves its figure live.
    let later = ns95_packets("W3EAX-11", 30).pop().unwrap();
    tnc.write(format!("{later}\r\n").as_bytes());
    wait_for(Duration::from_secs(20), "the new fix stored", || async {
        (track(&server, id, "W3EAX-11").await.len() == 3).then_some(())
    })
    .await;
    let d2 = expected(&server, id, &["W3EAX-11"]).await[0];
    assert!(
        (d2 - d[0]).abs() > 100.0,
        "the later fix is elsewhere: {d2} m, was {d:?}"
    );
    let v = wait_until(
        Duration::from_secs(20),
        "the W3EAX-11 distance updated",
        || browser.js(STATE),
        |v| {
            let f = figures(v["apart"].as_str().unwrap_or(""));
            agrees(&f, &[("W3EAX-11", d2), ("chase", d[1])])
        },
    )
    .await;
    assert_eq!(v["ten"], colours[0].clone(), "colours stay: {v}");

    // In imperial units the same distances read in feet or miles at once.
    browser.click("units").await;
    wait_until(
        Duration::from_secs(10),
        "the distances in imperial units",
        || browser.js(STATE),
        |v| {
            let text = v["apart"].as_str().unwrap_or("");
            text.contains("W3EAX-10 ↔ chase") && (text.ends_with(" mi") || text.ends_with(" ft"))
        },
    )
    .await;
    browser.close().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_console_follows_the_configured_primary_once_it_is_heard_after_another() {
    // W3EAX-10 is the configured primary (the first callsign), but W3EAX-11 is heard first:
    // the server picks W3EAX-10 at its first fix.
    follows_the_servers_primary(&["W3EAX-10", "W3EAX-11"], 0).await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_console_follows_a_payload_that_overtakes_the_primary() {
    // The configured primary is never heard: the server picks the payload with most fixes,
    // W3EAX-11 (2) until W3EAX-10's third fix. Both are heard before the console opens, so
    // only W3EAX-10's count can tell it to ask again.
    follows_the_servers_primary(&["N0CALL-9", "W3EAX-11", "W3EAX-10"], 1).await;
}

/// W3EAX-11 heard first (2 fixes), then W3EAX-10 (5; the first `early` of them before the
/// console opens): the console shows W3EAX-11 as the payload, then follows the server to
/// W3EAX-10 (`callsigns` decide when it changes).
async fn follows_the_servers_primary(callsigns: &[&str], early: usize) {
    let _turn = TURN.lock().await;
    let dir = tempfile::tempdir().unwrap();
    let (server, mut tnc) = Server::start_on_tnc(dir.path(), callsigns);
    let ten = ns95_packets("W3EAX-10", 5);
    let mut packets = ns95_packets("W3EAX-11", 3);
    packets.extend_from_slice(&ten[..early]);
    for p in packets {
        tnc.write(format!("{p}\r\n").as_bytes());
    }
    let id = server.wait_for_flight().await;
    wait_for(
        Duration::from_secs(20),
        "the early fixes stored",
        || async {
            let eleven = track(&server, id, "W3EAX-11").await.len();
            // A payload not heard yet is no source of the flight (its track is refused).
            let tens = match early {
                0 => 0,
                _ => track(&server, id, "W3EAX-10").await.len(),
            };
            (eleven == 2 && tens == early).then_some(())
        },
    )
    .await;
    let browser = Browser::start().await;
    browser.client.goto(&server.base).await.unwrap();
    let follows = |call: &'static str, n: u64| {
        move |v: &serde_json::Value| {
            v["fixes"] == n
                && v["payloads"] == 1
                && v["payload"].as_str().is_some_and(|p| {
                    p.split_whitespace()
                        .any(|c| c == format!("hw-position-{call}"))
                })
        }
    };
    let state = format!(
        "const v = (() => {{ {STATE} }})(); \
        v.payloads = document.querySelectorAll('.hw-payload').length; return v;"
    );
    let first = browser
        .settled("the console on W3EAX-11", 30, &state, |v| {
            follows("W3EAX-11", 2)(v) && (early == 0 || v["ten"].is_string())
        })
        .await;

    for p in &ten[early..] {
        tnc.write(format!("{p}\r\n").as_bytes());
    }
    wait_for(
        Duration::from_secs(20),
        "W3EAX-10 the server's primary",
        || async {
            let s: homeward_wire::FlightSources = server
                .get_json(&format!("/api/flights/{id}/sources"))
                .await?;
            let n = s
                .sources
                .iter()
                .find(|x| x.source.as_str() == "W3EAX-10")?
                .fixes;
            (s.primary.as_ref().map(|p| p.as_str()) == Some("W3EAX-10") && n == 5).then_some(())
        },
    )
    .await;
    let v = browser
        .settled("the console on W3EAX-10", 30, &state, |v| {
            follows("W3EAX-10", 5)(v)
                && v["apart"]
                    .as_str()
                    .is_some_and(|a| a.starts_with("W3EAX-10 ↔ W3EAX-11"))
        })
        .await;
    let primary = track(&server, id, "W3EAX-10").await;
    let lat = format!("{:.6}", primary.last().unwrap().lat_deg);
    assert_eq!(v["lat"], lat.as_str(), "{v}");
    let d = expected(&server, id, &["W3EAX-11"]).await;
    let shown = figures(v["apart"].as_str().unwrap());
    assert!(
        agrees(&shown, &[("W3EAX-11", d[0])]),
        "{shown:?} against {d:?}"
    );
    println!("console: {first} then {v}");
    browser.close().await;
}
