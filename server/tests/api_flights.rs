//! The flights API: create, rename, hide, tracks with filters and thinning; the token on
//! every mutating request; bad input answered with a 4xx naming what was wrong.

mod support;

use std::time::Duration;

use homeward_wire::{ApiError, Flight, Track};
use reqwest::StatusCode;
use support::{epoch, wait_for, FakeSerial, Server};

async fn error_of(resp: reqwest::Response) -> (StatusCode, String) {
    let status = resp.status();
    let body: ApiError = resp.json().await.expect("errors are JSON");
    assert_eq!(body.status, status.as_u16());
    (status, body.message)
}

#[tokio::test(flavor = "multi_thread")]
async fn flights_are_created_renamed_and_hidden_only_with_the_token() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let http = reqwest::Client::new();
    let new = serde_json::json!({ "name": "EOSS-341", "launch_lat_deg": 39.62, "launch_lon_deg": -104.04 });

    let (status, msg) = error_of(
        http.post(server.url("/api/flights"))
            .json(&new)
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::UNAUTHORIZED);
    assert!(msg.contains("Authorization"), "{msg}");
    let (status, _) = error_of(
        http.post(server.url("/api/flights"))
            .bearer_auth("not-the-token")
            .json(&new)
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::UNAUTHORIZED);

    let t = server.token();
    let resp = http
        .post(server.url("/api/flights"))
        .bearer_auth(&t)
        .json(&new)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), StatusCode::CREATED);
    let created: Flight = resp.json().await.unwrap();
    assert_eq!(created.name, "EOSS-341");

    let renamed: Flight = http
        .patch(server.url(&format!("/api/flights/{}", created.id)))
        .bearer_auth(&t)
        .json(&serde_json::json!({ "name": "EOSS-341 (scrubbed)" }))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(renamed.name, "EOSS-341 (scrubbed)");

    let resp = http
        .delete(server.url(&format!("/api/flights/{}", created.id)))
        .bearer_auth(&t)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), StatusCode::NO_CONTENT);
    let flights: Vec<Flight> = http
        .get(server.url("/api/flights"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert!(
        flights.iter().all(|f| f.id != created.id),
        "hidden from the list"
    );
    let (status, _) = error_of(
        http.get(server.url(&format!("/api/flights/{}", created.id)))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::NOT_FOUND);

    // A rotated token replaces the old one at once.
    let rotated: serde_json::Value = http
        .post(server.url("/api/token/rotate"))
        .bearer_auth(&t)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let new_token = rotated["token"].as_str().unwrap();
    assert_ne!(new_token, t);
    assert_eq!(server.token(), new_token, "stored in the data folder");
    let (status, _) = error_of(
        http.post(server.url("/api/flights"))
            .bearer_auth(&t)
            .json(&new)
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::UNAUTHORIZED);
}

#[tokio::test(flavor = "multi_thread")]
async fn bad_input_gets_a_4xx_that_names_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let http = reqwest::Client::new();
    let t = server.token();
    let post = |body: &str| {
        http.post(server.url("/api/flights"))
            .bearer_auth(&t)
            .header("content-type", "application/json")
            .body(body.to_string())
            .send()
    };
    let cases = [
        (r#"{"name": 7}"#, "name"),
        (r#"{"launch_lat_deg": 1}"#, "name"),
        (r#"{"name": "x", "launch_lat_deg": 95}"#, "launch_lat_deg"),
        (r#"{"name": "  "}"#, "name"),
        (r#"{"name": "x""#, "EOF"),
    ];
    for (body, field) in cases {
        let (status, msg) = error_of(post(body).await.unwrap()).await;
        assert!(status.is_client_error(), "{body}: {status}");
        assert!(msg.contains(field), "{body}: {msg:?} should name {field}");
    }
    let (status, msg) = error_of(
        http.get(server.url("/api/flights/abc/track"))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(msg.contains("abc") || msg.contains("parse"), "{msg}");
    let (status, msg) = error_of(
        http.get(server.url("/api/flights/1/track?source=radio"))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(msg.contains("source"), "{msg}");
    let (status, msg) = error_of(
        http.get(server.url("/api/flights/1/track?max_points=-3"))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(msg.contains("max_points"), "{msg}");
}

#[tokio::test(flavor = "multi_thread")]
async fn a_track_is_filtered_by_time_and_thinned_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let mut tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    for i in 0..50u32 {
        tracker.write(
            epoch(
                &format!("12{:02}{:02}", i / 60, i % 60),
                39.6,
                -104.0 + 1e-4 * f64::from(i),
                1600.0,
            )
            .as_bytes(),
        );
    }
    let http = reqwest::Client::new();
    let get = |q: String| {
        let http = http.clone();
        let url = server.url(&format!("/api/flights/1/track{q}"));
        // Before the first fix there is no flight 1 yet: an empty track.
        async move {
            http.get(url)
                .send()
                .await
                .unwrap()
                .json::<Track>()
                .await
                .map(|t| t.fixes)
                .unwrap_or_default()
        }
    };
    wait_for(Duration::from_secs(10), "50 fixes", || async {
        (get(String::new()).await.len() == 50).then_some(())
    })
    .await;
    let all = get(String::new()).await;
    let thin = get("?max_points=10".into()).await;
    assert_eq!(thin.len(), 10);
    assert_eq!(
        (thin[0].time_ms, thin[9].time_ms),
        (all[0].time_ms, all[49].time_ms)
    );
    let window = get(format!(
        "?from_ms={}&to_ms={}",
        all[10].time_ms, all[19].time_ms
    ))
    .await;
    assert_eq!(window, all[10..20].to_vec());
    assert!(get("?source=autopilot".into()).await.is_empty());
}
