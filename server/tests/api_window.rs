//! `POST /api/jobs/window` on the server's forecast (the real GFS 0.5° sample as `--wind`):
//! a job with progress whose result holds one entry per launch time.

mod support;

use std::time::Duration;

use homeward_wire::{JobProgress, JobState};
use serde_json::{json, Value};
use support::{FakeSerial, Server};

fn request(from: &str, to: &str) -> Value {
    json!({
        "scenario_toml": format!(
            "{}[wind]\nsource = \"constant\"\nspeed_mps = 0.0\ndirection_deg = 0.0\n",
            support::florida_scenario_without_wind()
        ),
        "from": from,
        "to": to,
        "step_s": 3600,
    })
}

async fn post(server: &Server, body: &Value) -> reqwest::Response {
    reqwest::Client::new()
        .post(server.url("/api/jobs/window"))
        .bearer_auth(server.token())
        .json(body)
        .send()
        .await
        .unwrap()
}

#[tokio::test(flavor = "multi_thread")]
async fn the_window_job_plans_every_launch_hour_on_the_forecast() {
    let dir = tempfile::tempdir().unwrap();
    let (server, _tracker) = Server::start_with_florida_forecast(dir.path());

    let r = post(
        &server,
        &request("2017-04-25T18:00:00Z", "2017-04-26T03:00:00Z"),
    )
    .await;
    assert_eq!(r.status(), 202);
    let started: JobProgress = r.json().await.unwrap();
    let done = support::wait_for(Duration::from_secs(60), "the window job", || async {
        let p: JobProgress = server
            .get_json(&format!("/api/jobs/{}", started.job_id))
            .await?;
        p.state.is_finished().then_some(p)
    })
    .await;
    assert_eq!(done.state, JobState::Done, "{}", done.message);
    let result = done.result.expect("the entries");
    assert_eq!(result["forecast"]["run"], "2017-04-24T06:00:00Z");
    let entries = result["entries"].as_array().unwrap();
    assert_eq!(entries.len(), 10);
    let go = entries.iter().filter(|e| e["reachable"] == true).count();
    assert!(
        done.message
            .starts_with(&format!("{go} of 10 launch times")),
        "{}",
        done.message
    );
    for e in entries {
        assert!(
            e["launch_time"].is_string() && e.get("margin_m").is_some(),
            "{e}"
        );
    }

    // Outside the forecast: 400 naming its hours; a bad scenario: 400 naming it.
    let r = post(
        &server,
        &request("2017-04-26T00:00:00Z", "2017-04-26T06:00:00Z"),
    )
    .await;
    assert_eq!(r.status(), 400);
    let msg: Value = r.json().await.unwrap();
    assert!(
        msg["message"]
            .as_str()
            .unwrap()
            .contains("+36, +39, +42, +45"),
        "{msg}"
    );
    let mut bad = request("2017-04-25T18:00:00Z", "2017-04-25T19:00:00Z");
    bad["scenario_toml"] = json!("[launch]\nlat_deg = 95.0\n");
    assert_eq!(post(&server, &bad).await.status(), 400);
}

#[tokio::test(flavor = "multi_thread")]
async fn without_a_forecast_the_window_says_how_to_get_one() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let r = post(
        &server,
        &request("2017-04-25T18:00:00Z", "2017-04-26T03:00:00Z"),
    )
    .await;
    assert_eq!(r.status(), 409);
    let msg: Value = r.json().await.unwrap();
    assert!(
        msg["message"]
            .as_str()
            .unwrap()
            .contains("homeward wind fetch"),
        "{msg}"
    );
}
