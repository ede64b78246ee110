//! Live planning end to end: fixes of a rising balloon on the tracker PTY come back over
//! the WebSocket as predictions of its burst and of its landing if released now.

mod support;

use std::time::Duration;

use futures_util::StreamExt;
use homeward_server::live_planning::LivePlanConfig;
use homeward_wire::{LiveMessage, LivePrediction};
use support::{epoch, FakeSerial, Server};
use tokio::net::TcpStream;
use tokio_tungstenite::{MaybeTlsStream, WebSocketStream};

/// The first prediction on the live stream that has a burst point, within `within`.
async fn first_with_a_burst(
    ws: &mut WebSocketStream<MaybeTlsStream<TcpStream>>,
    within: Duration,
    what: &str,
) -> LivePrediction {
    tokio::time::timeout(within, async {
        loop {
            let text = ws.next().await.unwrap().unwrap().into_text().unwrap();
            if let LiveMessage::Prediction { prediction, .. } = serde_json::from_str(&text).unwrap()
            {
                if prediction.burst.is_some() {
                    return prediction;
                }
            }
        }
    })
    .await
    .unwrap_or_else(|_| panic!("{what}"))
}

#[tokio::test(flavor = "multi_thread")]
async fn a_rising_balloon_gets_a_burst_and_release_now_prediction_live() {
    let dir = tempfile::tempdir().unwrap();
    let mut tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();
    // 3 minutes of ascent at 5 m/s drifting east at ~10 m/s, one fix a second.
    for i in 0..180u32 {
        let lon = -104.0 + f64::from(i) * 10.0 / (111_320.0 * 39.6f64.to_radians().cos());
        tracker.write(
            epoch(
                &format!("10{:02}{:02}", i / 60, i % 60),
                39.6,
                lon,
                1600.0 + 5.0 * f64::from(i),
            )
            .as_bytes(),
        );
    }
    let prediction = first_with_a_burst(
        &mut ws,
        Duration::from_secs(20),
        "a prediction with a burst point",
    )
    .await;
    // The burst is where this ascent leads: at the configured burst altitude, reached at the
    // measured 5 m/s climb, carried east by the measured 10 m/s wind all the way up (with no
    // forecast, the top measured wind holds above the last fix).
    let burst = prediction.burst.unwrap();
    let burst_alt_m = burst.alt_m.unwrap();
    assert!(
        (burst_alt_m - LivePlanConfig::default().burst_alt_m).abs() < 1.0,
        "burst at the configured altitude, got {burst_alt_m} m"
    );
    let launch_ms = chrono::DateTime::parse_from_rfc3339("2024-06-01T10:00:00Z")
        .unwrap()
        .timestamp_millis();
    let climb_s = (burst.time_ms.unwrap() - launch_ms) as f64 / 1000.0;
    let expected_climb_s = (burst_alt_m - 1600.0) / 5.0;
    assert!(
        (climb_s - expected_climb_s).abs() < 0.02 * expected_climb_s,
        "burst after {climb_s:.0} s of climb, expected {expected_climb_s:.0} s at 5 m/s"
    );
    let east_m = (burst.lon_deg + 104.0) * 111_320.0 * 39.6f64.to_radians().cos();
    let expected_east_m = 10.0 * expected_climb_s;
    assert!(
        (east_m - expected_east_m).abs() < 0.05 * expected_east_m,
        "burst {east_m:.0} m east of the launch, expected {expected_east_m:.0} m at 10 m/s"
    );
    assert!(
        (burst.lat_deg - 39.6).abs() < 0.01,
        "no north drift: {}",
        burst.lat_deg
    );
    let now = prediction
        .landing_if_released_now
        .expect("landing if released now");
    assert!(now.lon_deg > -104.0);
    assert!(
        !prediction.measured_winds.is_empty(),
        "winds measured on this ascent"
    );
}

/// A flight whose uploaded target is far upwind: once the descent is seen, the server says
/// the target is out of reach, as an event naming the best landing left and in the
/// prediction.
#[tokio::test(flavor = "multi_thread")]
async fn a_target_out_of_reach_of_the_descent_raises_an_event_with_the_best_landing_left() {
    let dir = tempfile::tempdir().unwrap();
    let (server, mut tracker, _vehicle) = Server::start_with_vehicle(dir.path());
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();
    let id = tokio::time::timeout(Duration::from_secs(15), async {
        loop {
            let text = ws.next().await.unwrap().unwrap().into_text().unwrap();
            if let LiveMessage::Status { flight_id, .. } = serde_json::from_str(&text).unwrap() {
                return flight_id;
            }
        }
    })
    .await
    .expect("an autopilot status");
    // The target 60 km west of the launch, into the westerly: out of reach.
    let target = support::upload_target_out_of_reach(&server, id).await;
    // Up at 5 m/s for 3 minutes, then down at 5 m/s, drifting east at 10 m/s.
    support::write_up_and_down(&mut tracker, 0, 300);
    let (event, prediction) = tokio::time::timeout(Duration::from_secs(30), async {
        let (mut event, mut prediction) = (None, None);
        while event.is_none() || prediction.is_none() {
            let text = ws.next().await.unwrap().unwrap().into_text().unwrap();
            match serde_json::from_str(&text).unwrap() {
                LiveMessage::Event { event: e } if e.kind == "target_unreachable" => {
                    event = Some(e)
                }
                LiveMessage::Prediction { prediction: p, .. } if p.target_reachable.is_some() => {
                    prediction = Some(p)
                }
                _ => {}
            }
        }
        (event.unwrap(), prediction.unwrap())
    })
    .await
    .expect("a target_unreachable event and a prediction saying so");
    assert_eq!(event.flight_id, id);
    assert!(
        event.message.contains("best landing left"),
        "{}",
        event.message
    );
    assert_eq!(prediction.target_reachable, Some(false));
    let best = prediction.best_landing.unwrap();
    // The best landing left is west of where it would land, toward the target.
    let landing = prediction.landing.unwrap();
    assert!(best.lon_deg < landing.lon_deg && best.lon_deg > target.lon_deg);
}

/// Live planning follows an APRS payload named in lower case: callsigns are case-insensitive,
/// and the fixes come as the station calls itself (`W3EAX-11`, the real NS-95 packets).
#[tokio::test(flavor = "multi_thread")]
async fn a_payload_named_in_lower_case_is_the_primary_live_planning_follows() {
    let dir = tempfile::tempdir().unwrap();
    let (server, mut tnc) = Server::start_on_tnc(dir.path(), &["w3eax-11"]);
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();
    for p in support::ns95_packets("W3EAX-11", 20) {
        tnc.write(format!("{p}\r\n").as_bytes());
    }
    let prediction = first_with_a_burst(
        &mut ws,
        Duration::from_secs(30),
        "a prediction from W3EAX-11's ascent",
    )
    .await;
    // The payload rose from 770 m past 10 km over Pennsylvania: the burst is ahead of it.
    let burst = prediction.burst.unwrap();
    assert!((39.0..41.0).contains(&burst.lat_deg), "{burst:?}");
    assert!(burst.alt_m.unwrap() > 10_000.0, "{burst:?}");
}

/// A flight planned on the server is predicted on its own plan's assumptions: here its
/// balloon bursts at the plan's 26 km, not at the server's default 30 km.
#[tokio::test(flavor = "multi_thread")]
async fn a_planned_flight_is_predicted_on_its_own_plans_assumptions() {
    let dir = tempfile::tempdir().unwrap();
    let mut tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();
    let fix = |i: u32| {
        let lon = -104.0 + f64::from(i) * 10.0 / (111_320.0 * 39.6f64.to_radians().cos());
        epoch(
            &format!("10{:02}{:02}", i / 60, i % 60),
            39.6,
            lon,
            1600.0 + 5.0 * f64::from(i),
        )
    };
    tracker.write(fix(0).as_bytes());
    let flight_id = tokio::time::timeout(Duration::from_secs(20), async {
        loop {
            let text = ws.next().await.unwrap().unwrap().into_text().unwrap();
            if let LiveMessage::Fix { flight_id, .. } = serde_json::from_str(&text).unwrap() {
                return flight_id;
            }
        }
    })
    .await
    .expect("the flight's first fix");
    let scenario =
        std::fs::read_to_string(support::repo_root().join("planner/scenarios/example.toml"))
            .unwrap()
            .replace("burst_alt_m = 28000.0", "burst_alt_m = 26000.0");
    let resp = reqwest::Client::new()
        .post(server.url("/api/plan"))
        .bearer_auth(server.token())
        .json(&serde_json::json!({ "scenario_toml": scenario, "flight_id": flight_id }))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 200, "{}", resp.text().await.unwrap());
    for i in 1..180u32 {
        tracker.write(fix(i).as_bytes());
    }
    let burst = first_with_a_burst(
        &mut ws,
        Duration::from_secs(30),
        "a prediction with a burst point",
    )
    .await
    .burst
    .unwrap();
    let alt = burst.alt_m.unwrap();
    assert!(
        (alt - 26_000.0).abs() < 1.0,
        "burst at the plan's 26 km, got {alt} m"
    );
}
