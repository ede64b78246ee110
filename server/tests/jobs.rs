//! Background jobs over the API: a Monte Carlo ensemble reports progress over the WebSocket
//! and ends with its CEP figures; a long one (Monte Carlo or 6-DOF) can be cancelled.

mod support;

use std::time::Duration;

use futures_util::StreamExt;
use homeward_wire::{ApiError, JobProgress, JobState, LiveMessage};
use support::{repo_root, wait_until, FakeSerial, Server};

/// Starts a job with the token and returns its first progress (202 Accepted).
async fn start(server: &Server, url: &str, body: &serde_json::Value) -> JobProgress {
    let resp = reqwest::Client::new()
        .post(url)
        .bearer_auth(server.token())
        .json(body)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 202, "job not accepted");
    resp.json().await.unwrap()
}

/// Polls `GET /api/jobs/{id}` until the job is no longer running.
async fn until_ended(server: &Server, job_id: i64, within: Duration) -> JobProgress {
    tokio::time::timeout(within, async {
        loop {
            let j: JobProgress = reqwest::get(server.url(&format!("/api/jobs/{job_id}")))
                .await
                .unwrap()
                .json()
                .await
                .unwrap();
            if j.state != JobState::Running {
                return j;
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    })
    .await
    .unwrap_or_else(|_| panic!("job {job_id} did not end within {within:?}"))
}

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
                    if j.state != JobState::Running {
                        return j;
                    }
                }
            }
        }
    })
    .await
    .expect("the job ends");
    assert_eq!(done.state, JobState::Done, "{}", done.message);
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
    assert_eq!(again.state, JobState::Done);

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
    let ended = until_ended(&server, long.job_id, Duration::from_secs(60)).await;
    assert_eq!(ended.state, JobState::Cancelled);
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
    let job = start(&server, &url, &body).await;
    let done = until_ended(&server, job.job_id, Duration::from_secs(60)).await;
    assert_eq!(done.state, JobState::Done, "{}", done.message);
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

/// Median of a list of numbers (the middle one, or the mean of the middle two).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    0.5 * (v[(n - 1) / 2] + v[n / 2])
}

#[tokio::test(flavor = "multi_thread")]
async fn a_monte_carlo_of_the_example_plan_lands_around_the_examples_target() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let http = reqwest::Client::new();
    let url = server.url("/api/jobs/montecarlo");
    let scenario_toml =
        std::fs::read_to_string(repo_root().join("planner/scenarios/example.toml")).unwrap();

    // A broken scenario is refused before any job starts, naming its line.
    let resp = http
        .post(&url)
        .bearer_auth(server.token())
        .json(&serde_json::json!({ "runs": 10, "plan": { "scenario_toml": "[launch]\nlat_deg = 'x'" } }))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 400);
    assert!(resp
        .json::<ApiError>()
        .await
        .unwrap()
        .message
        .contains("line"));

    let body =
        serde_json::json!({ "runs": 200, "seed": 3, "plan": { "scenario_toml": scenario_toml } });
    let job = start(&server, &url, &body).await;
    let done = until_ended(&server, job.job_id, Duration::from_secs(300)).await;
    assert_eq!(done.state, JobState::Done, "{}", done.message);
    let result = done.result.unwrap();
    let summary = &result["summary"];
    assert_eq!(summary["runs"], 200);
    assert_eq!(summary["landed"], 200);
    let target = &summary["scenario"]["target"];
    assert_eq!(
        (target["lat_deg"].as_f64(), target["lon_deg"].as_f64()),
        (Some(39.5450), Some(-103.1630))
    );
    assert_eq!(summary["scenario"]["ground_alt_m"], 1500.0);
    assert_eq!(summary["scenario"]["uncertainty"]["deploy_radius_m"], 300.0);
    let (c50, c95) = (
        summary["cep50_m"].as_f64().unwrap(),
        summary["cep95_m"].as_f64().unwrap(),
    );
    assert!(c50 > 0.0 && c50 <= c95);

    let landings: Vec<(f64, f64)> = result["geojson"]["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["properties"]["role"] == "landing")
        .map(|f| {
            let c = &f["geometry"]["coordinates"];
            (c[0].as_f64().unwrap(), c[1].as_f64().unwrap())
        })
        .collect();
    assert_eq!(landings.len(), 200);
    let lon = median(landings.iter().map(|p| p.0).collect());
    let lat = median(landings.iter().map(|p| p.1).collect());
    let north_m = (lat - 39.5450).to_radians() * 6_371_000.0;
    let east_m = (lon + 103.1630).to_radians() * 6_371_000.0 * 39.545f64.to_radians().cos();
    let off_m = north_m.hypot(east_m);
    // The errors are drawn symmetric about the plan (but the airspeed shortfall), so the
    // median landing sits near the error-free one. That lands downwind of the target by the
    // final spiral's drift, under the planner's ~500 m estimate of it plus twice the 15 m
    // capture radius (pinned in planner sim::from_plan); the 300 m deployment error the
    // guidance must absorb widens that to about 830 m, so within 1 km.
    assert!(
        off_m < 1000.0,
        "median landing {north_m:.0} m north, {east_m:.0} m east of the target"
    );
}

/// Posts a job with the token; the status and, for an error, its message.
async fn post_job(
    server: &Server,
    path: &str,
    body: serde_json::Value,
) -> (u16, serde_json::Value) {
    let resp = reqwest::Client::new()
        .post(server.url(path))
        .bearer_auth(server.token())
        .json(&body)
        .send()
        .await
        .unwrap();
    (resp.status().as_u16(), resp.json().await.unwrap())
}

#[tokio::test(flavor = "multi_thread")]
async fn simulate_inputs_that_could_not_end_or_mean_nothing_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    for (body, field) in [
        (
            serde_json::json!({ "airframe": "navion", "step_s": 1e-300, "duration_s": 1 }),
            "step_s",
        ),
        (
            serde_json::json!({ "airframe": "navion", "step_s": 0.001, "duration_s": 3600 }),
            "steps",
        ),
        (
            serde_json::json!({ "airframe": "navion", "inputs": ["da:NaN:0:1"] }),
            "inputs",
        ),
        (
            serde_json::json!({ "airframe": "navion", "inputs": ["da:0.1:2:1"] }),
            "inputs",
        ),
        (
            serde_json::json!({ "airframe": "navion", "alt_m": -5 }),
            "alt_m",
        ),
    ] {
        let (status, e) = post_job(&server, "/api/jobs/simulate", body.clone()).await;
        assert_eq!(status, 400, "{body}");
        let msg = e["message"].as_str().unwrap();
        assert!(msg.contains(field), "{body}: {msg}");
    }
}

/// CPU seconds the process has used (user + system), from /proc.
fn cpu_s(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    // Fields after the command name (which is in parentheses): utime and stime are 14 and 15.
    let rest = &stat[stat.rfind(')').unwrap() + 2..];
    let f: Vec<&str> = rest.split(' ').collect();
    let ticks: f64 = f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap();
    ticks
        / nix::unistd::sysconf(nix::unistd::SysconfVar::CLK_TCK)
            .unwrap()
            .unwrap() as f64
}

#[tokio::test(flavor = "multi_thread")]
async fn a_cancelled_simulate_job_stops_computing_at_once_and_a_running_one_reports_progress() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    // The longest run accepted: 2e6 steps, tens of seconds of a core.
    let body = serde_json::json!({ "airframe": "navion", "step_s": 0.001, "duration_s": 2000 });
    let job = start(&server, &server.url("/api/jobs/simulate"), &body).await;
    let running = wait_until(
        Duration::from_secs(30),
        "progress reported",
        || async {
            server
                .get_json::<JobProgress>(&format!("/api/jobs/{}", job.job_id))
                .await
        },
        |j| j.as_ref().is_some_and(|j| j.progress > 0.0),
    )
    .await
    .unwrap();
    assert_eq!(running.state, JobState::Running, "{}", running.message);
    let resp = reqwest::Client::new()
        .delete(server.url(&format!("/api/jobs/{}", job.job_id)))
        .bearer_auth(server.token())
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 202);
    let ended = until_ended(&server, job.job_id, Duration::from_secs(2)).await;
    assert_eq!(ended.state, JobState::Cancelled);
    // The core is free: the server idles. (Measured from half a second after the cancel:
    // the suite's other servers share the cores, and the cancelled run's unwinding and freeing
    // may be scheduled late; a run still computing takes a whole core.)
    let pid = server.child.id();
    tokio::time::sleep(Duration::from_millis(500)).await;
    let before = cpu_s(pid);
    tokio::time::sleep(Duration::from_secs(2)).await;
    let used = cpu_s(pid) - before;
    assert!(used < 0.3, "{used:.2} CPU s in 2 s after the cancel");
}

#[tokio::test(flavor = "multi_thread")]
async fn at_most_two_jobs_compute_at_once_and_a_cancelled_one_frees_its_place() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let long = serde_json::json!({ "runs": 20000 });
    let mut ids = Vec::new();
    for _ in 0..2 {
        let (status, j) = post_job(&server, "/api/jobs/montecarlo", long.clone()).await;
        assert_eq!(status, 202);
        ids.push(j["job_id"].as_i64().unwrap());
    }
    let (status, e) = post_job(&server, "/api/jobs/montecarlo", long.clone()).await;
    assert_eq!(status, 503, "{e}");
    assert!(e["message"].as_str().unwrap().contains("running"), "{e}");
    let http = reqwest::Client::new();
    for id in &ids {
        let resp = http
            .delete(server.url(&format!("/api/jobs/{id}")))
            .bearer_auth(server.token())
            .send()
            .await
            .unwrap();
        assert_eq!(resp.status(), 202);
        let ended = until_ended(&server, *id, Duration::from_secs(60)).await;
        assert_eq!(ended.state, JobState::Cancelled);
    }
    let (status, j) = post_job(
        &server,
        "/api/jobs/montecarlo",
        serde_json::json!({ "runs": 10 }),
    )
    .await;
    assert_eq!(status, 202, "{j}");
}

#[tokio::test(flavor = "multi_thread")]
async fn a_large_result_is_read_with_get_not_pushed_to_every_console_and_old_jobs_expire() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();
    // A quarter of an hour, a row every 0.1 s: a megabyte of CSV.
    let body = serde_json::json!({ "airframe": "thesis-parafoil", "duration_s": 900.0, "step_s": 0.05, "alt_m": 10000.0 });
    let job = start(&server, &server.url("/api/jobs/simulate"), &body).await;
    let pushed = tokio::time::timeout(Duration::from_secs(120), async {
        loop {
            let text = ws.next().await.unwrap().unwrap().into_text().unwrap();
            if let LiveMessage::Job { job: j } = serde_json::from_str(&text).unwrap() {
                if j.job_id == job.job_id && j.state != JobState::Running {
                    return (j, text.len());
                }
            }
        }
    })
    .await
    .expect("the job ends");
    let (live, live_bytes) = pushed;
    assert_eq!(live.state, JobState::Done, "{}", live.message);
    assert!(live.result.is_none(), "the CSV is not pushed");
    assert!(live.message.contains("GET /api/jobs/"), "{}", live.message);
    assert!(live_bytes < 4096, "{live_bytes} bytes pushed");
    let read = until_ended(&server, job.job_id, Duration::from_secs(5)).await;
    let csv = read.result.unwrap()["csv"].as_str().unwrap().len();
    assert!(csv > 500_000, "the result is there to read: {csv} bytes");

    // Only the newest finished jobs are kept.
    let tiny = serde_json::json!({ "airframe": "thesis-parafoil", "duration_s": 0.1 });
    for _ in 0..40 {
        let j = start(&server, &server.url("/api/jobs/simulate"), &tiny).await;
        until_ended(&server, j.job_id, Duration::from_secs(30)).await;
    }
    let gone = reqwest::get(server.url(&format!("/api/jobs/{}", job.job_id)))
        .await
        .unwrap();
    assert_eq!(gone.status(), 404, "the oldest finished job was forgotten");
}
