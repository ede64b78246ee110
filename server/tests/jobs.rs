//! Background jobs over the API: a Monte Carlo ensemble reports progress over the WebSocket
//! and ends with its CEP figures; a long one can be cancelled.

mod support;

use std::time::Duration;

use futures_util::StreamExt;
use homeward_wire::{ApiError, JobProgress, LiveMessage};
use support::{FakeSerial, Server};

#[tokio::test(flavor = "multi_thread")]
async fn a_monte_carlo_job_reports_progress_and_its_cep_and_a_long_one_can_be_cancelled() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let http = reqwest::Client::new();
    let url = server.url("/api/jobs/montecarlo");

    let resp = http
        .post(&url)
        .json(&serde_json::json!({ "runs": 100 }))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 401);
    let resp = http
        .post(&url)
        .bearer_auth(server.token())
        .json(&serde_json::json!({ "runs": 0 }))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 400);
    assert!(resp
        .json::<ApiError>()
        .await
        .unwrap()
        .message
        .contains("runs"));

    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();
    let resp = http
        .post(&url)
        .bearer_auth(server.token())
        .json(&serde_json::json!({ "runs": 100, "seed": 7 }))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 202);
    let job: JobProgress = resp.json().await.unwrap();
    let mut progress = Vec::new();
    let done = tokio::time::timeout(Duration::from_secs(120), async {
        loop {
            let text = ws.next().await.unwrap().unwrap().into_text().unwrap();
            if let LiveMessage::Job { job: j } = serde_json::from_str(&text).unwrap() {
                if j.job_id == job.job_id {
                    progress.push(j.progress);
                    if j.state != "running" {
                        return j;
                    }
                }
            }
        }
    })
    .await
    .expect("the job ends");
    assert_eq!(done.state, "done", "{}", done.message);
    assert!(
        progress.windows(2).all(|w| w[0] <= w[1]),
        "progress only grows: {progress:?}"
    );
    assert!(progress.len() >= 3, "reported along the way: {progress:?}");
    let summary = &done.result.as_ref().unwrap()["summary"];
    assert_eq!(summary["runs"], 100);
    let (c50, c95) = (
        summary["cep50_m"].as_f64().unwrap(),
        summary["cep95_m"].as_f64().unwrap(),
    );
    assert!(c50 > 0.0 && c50 <= c95 && c95 <= summary["max_miss_m"].as_f64().unwrap());
    let again: JobProgress = http
        .get(server.url(&format!("/api/jobs/{}", job.job_id)))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(again.state, "done");

    let resp = http
        .post(&url)
        .bearer_auth(server.token())
        .json(&serde_json::json!({ "runs": 20000 }))
        .send()
        .await
        .unwrap();
    let long: JobProgress = resp.json().await.unwrap();
    let resp = http
        .delete(server.url(&format!("/api/jobs/{}", long.job_id)))
        .bearer_auth(server.token())
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 202);
    let ended = tokio::time::timeout(Duration::from_secs(60), async {
        loop {
            let j: JobProgress = http
                .get(server.url(&format!("/api/jobs/{}", long.job_id)))
                .send()
                .await
                .unwrap()
                .json()
                .await
                .unwrap();
            if j.state != "running" {
                return j;
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    })
    .await
    .unwrap();
    assert_eq!(ended.state, "cancelled");
}

#[tokio::test(flavor = "multi_thread")]
async fn a_six_dof_run_of_the_thesis_parafoil_comes_back_as_a_csv_time_history() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let http = reqwest::Client::new();
    let url = server.url("/api/jobs/simulate");
    let bad = serde_json::json!({ "airframe": "thesis-parafoil", "inputs": ["da:0.1:1"] });
    let resp = http
        .post(&url)
        .bearer_auth(server.token())
        .json(&bad)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 400);
    assert!(resp
        .json::<ApiError>()
        .await
        .unwrap()
        .message
        .starts_with("inputs:"));

    let body = serde_json::json!({ "airframe": "thesis-parafoil", "duration_s": 20.0, "inputs": ["da:0.1:1:2"] });
    let resp = http
        .post(&url)
        .bearer_auth(server.token())
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 202);
    let job: JobProgress = resp.json().await.unwrap();
    let done = tokio::time::timeout(Duration::from_secs(60), async {
        loop {
            let j: JobProgress = http
                .get(server.url(&format!("/api/jobs/{}", job.job_id)))
                .send()
                .await
                .unwrap()
                .json()
                .await
                .unwrap();
            if j.state != "running" {
                return j;
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    })
    .await
    .unwrap();
    assert_eq!(done.state, "done", "{}", done.message);
    let csv = done.result.unwrap()["csv"].as_str().unwrap().to_string();
    let header = csv.lines().next().unwrap();
    for col in ["t", "alpha", "p", "r"] {
        assert!(
            header
                .split(',')
                .any(|c| c.trim() == col || c.trim().starts_with(&format!("{col}_"))),
            "{col} in {header}"
        );
    }
    // 20 s written every 0.1 s, plus the start.
    assert_eq!(csv.lines().count() - 1, 201);
}
