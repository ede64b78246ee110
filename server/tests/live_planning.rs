//! Live planning end to end: fixes of a rising balloon on the tracker PTY come back over
//! the WebSocket as predictions of its burst and of its landing if released now.

mod support;

use std::time::Duration;

use futures_util::StreamExt;
use homeward_wire::LiveMessage;
use support::{epoch, FakeSerial, Server};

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
    let prediction = tokio::time::timeout(Duration::from_secs(20), async {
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
    .expect("a prediction with a burst point");
    let burst = prediction.burst.unwrap();
    assert!(
        (burst.alt_m.unwrap() - 30_000.0).abs() < 1.0,
        "burst at the default 30 km"
    );
    assert!(burst.lon_deg > -104.0, "downwind (east) of the launch");
    let now = prediction
        .landing_if_released_now
        .expect("landing if released now");
    assert!(now.lon_deg > -104.0);
    assert!(
        !prediction.measured_winds.is_empty(),
        "winds measured on this ascent"
    );
}
