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

/// `POST /api/plan` of a `gfs` scenario flies the forecast from the scenario's own launch
/// time (it used to take the run's reference time, outside any file whose first hour is
/// later), so each hour of the window can be planned in full.
#[tokio::test(flavor = "multi_thread")]
async fn a_plan_on_the_servers_forecast_flies_from_its_launch_time() {
    let dir = tempfile::tempdir().unwrap();
    let (server, _tracker) = Server::start_with_florida_forecast(dir.path());
    let plan = |launch: &str| {
        let scenario = format!(
            "{}[wind]\nsource = \"file\"\nformat = \"gfs\"\npath = \"server\"\nlaunch_time = \"{launch}\"\n",
            support::florida_scenario_without_wind()
        );
        let (url, token) = (server.url("/api/plan"), server.token());
        async move {
            reqwest::Client::new()
                .post(url)
                .bearer_auth(token)
                .json(&json!({ "scenario_toml": scenario }))
                .send()
                .await
                .unwrap()
        }
    };
    let deployment = |doc: &Value| -> (f64, f64) {
        let f = doc["features"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["properties"]["kind"] == "deployment")
            .expect("a deployment point");
        let c = &f["geometry"]["coordinates"];
        (c[0].as_f64().unwrap(), c[1].as_f64().unwrap())
    };
    // Two hours the window calls GO (an unreachable hour is a 400, as the window says).
    let evening = plan("2017-04-26T00:00:00Z").await;
    assert_eq!(evening.status(), 200);
    let night = plan("2017-04-26T03:00:00Z").await;
    assert_eq!(night.status(), 200);
    let (a, b) = (
        deployment(&evening.json().await.unwrap()),
        deployment(&night.json().await.unwrap()),
    );
    // The two hours' winds differ: so do their deployment points (0.09° apart in the CLI's table).
    assert!((a.0 - b.0).abs() > 0.05, "{a:?} {b:?}");
    let outside = plan("2017-04-27T12:00:00Z").await;
    assert_eq!(outside.status(), 400);
    let msg: Value = outside.json().await.unwrap();
    assert!(
        msg["message"]
            .as_str()
            .unwrap()
            .contains("+36, +39, +42, +45"),
        "{msg}"
    );
}
