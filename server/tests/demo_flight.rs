//! The embedded default: with no device given, `homeward` flies its demo — the firmware's
//! autopilot in the planner's physics — and the console sees the whole flight through the
//! normal serial links; untouched, the server plans it, uploads the plan, and the flight
//! knows how far from the target it landed.

mod support;

use std::time::Duration;

use futures_util::StreamExt;
use homeward_wire::{Flight, FlightEvent, LiveMessage, Track};
use support::Server;

#[tokio::test(flavor = "multi_thread")]
async fn with_no_device_the_demo_flight_goes_from_prelaunch_to_landed() {
    let dir = tempfile::tempdir().unwrap();
    // 300× real time (50× on the pad): the ~65 min flight in about 25 s.
    let server = Server::start(dir.path(), &["--demo-speed", "300"]);
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();
    let mut phases: Vec<String> = Vec::new();
    let mut flight = None;
    tokio::time::timeout(Duration::from_secs(90), async {
        while phases.last().map(String::as_str) != Some("LANDED") {
            let text = ws.next().await.unwrap().unwrap().into_text().unwrap();
            if let LiveMessage::Status { flight_id, status } = serde_json::from_str(&text).unwrap()
            {
                flight = Some(flight_id);
                let phase = status.phase.to_string();
                if phases.last() != Some(&phase) {
                    phases.push(phase);
                }
            }
        }
    })
    .await
    .unwrap_or_else(|_| panic!("the demo did not land in time; phases so far {phases:?}"));
    for p in ["PRELAUNCH", "ASCENT", "FREE_FALL", "CONTROL", "LANDED"] {
        assert!(phases.iter().any(|x| x == p), "{p} missing from {phases:?}");
    }
    let id = flight.unwrap();
    for source in ["tracker", "autopilot"] {
        let t: Track =
            reqwest::get(server.url(&format!("/api/flights/{id}/track?source={source}")))
                .await
                .unwrap()
                .json()
                .await
                .unwrap();
        let top = t.fixes.iter().filter_map(|f| f.alt_m).fold(0.0, f64::max);
        assert!(top > 11_000.0, "{source} saw the flight reach {top} m");
    }
    let events: Vec<FlightEvent> = reqwest::get(server.url(&format!("/api/flights/{id}/events")))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let uploaded = events
        .iter()
        .find(|e| e.kind == "mission_result")
        .expect("the server uploaded the demo's plan");
    assert!(
        uploaded.message.contains("read back identical"),
        "{}",
        uploaded.message
    );
    let f: Flight = reqwest::get(server.url(&format!("/api/flights/{id}")))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let miss = f.miss_m.expect("a landing and a target");
    // The tracker's last fix is where the payload lies (the demo writes every fix to it).
    let t: Track = reqwest::get(server.url(&format!("/api/flights/{id}/track?source=tracker")))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let last = t.fixes.last().unwrap();
    let target = f.target.unwrap();
    let tracker_miss = homeward_planner::geo::ground_distance_m(
        last.lat_deg,
        last.lon_deg,
        target.lat_deg,
        target.lon_deg,
    );
    println!(
        "demo: landed {miss:.1} m from the target (tracker's last fix {tracker_miss:.1} m) {:?} at {:?}",
        f.target, f.landing
    );
    // Flown in a wind 1 m/s off the forecast; the plan hands over terminal guidance, which
    // homes on the target below the last stage (issue 12's goal: within 50 m). Without the
    // plan the vehicle flies home to the launch, ~30 km away.
    assert!(
        miss < 50.0,
        "landed {miss:.0} m from the target; events {:#?}",
        events.iter().map(|e| &e.message).collect::<Vec<_>>()
    );
}
