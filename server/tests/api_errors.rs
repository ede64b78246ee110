//! Every error the server answers has one shape — JSON `{status, message}` naming what was
//! wrong — whether a handler, an extractor, the router or a limit produced it (issue 16
//! item 7): tiles, methods not served, over-long URLs (ours and hyper's), requests hyper
//! cannot parse, reversed time windows, unknown fields, over-long names.

mod support;

use homeward_wire::{ApiError, Flight};
use reqwest::StatusCode;
use support::{FakeSerial, Server};

/// The status and message of an error answer, checking that it is our JSON shape.
async fn error_of(resp: reqwest::Response) -> (StatusCode, String) {
    let status = resp.status();
    let content_type = resp.headers()[reqwest::header::CONTENT_TYPE]
        .to_str()
        .unwrap()
        .to_string();
    assert!(
        content_type.starts_with("application/json"),
        "{status}: content type {content_type}"
    );
    let body: ApiError = resp.json().await.expect("errors are JSON");
    assert_eq!(body.status, status.as_u16());
    assert!(!body.message.is_empty(), "{status} without a message");
    (status, body.message)
}

/// Sends `request` as raw bytes and reads the answer until the server closes.
fn raw_request(server: &Server, request: &str) -> String {
    use std::io::{Read, Write};
    let mut raw = std::net::TcpStream::connect(server.base.trim_start_matches("http://")).unwrap();
    raw.write_all(request.as_bytes()).unwrap();
    let mut answer = String::new();
    raw.read_to_string(&mut answer).unwrap();
    answer
}

async fn new_flight(server: &Server, http: &reqwest::Client) -> Flight {
    http.post(server.url("/api/flights"))
        .bearer_auth(server.token())
        .json(&serde_json::json!({ "name": "errors" }))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap()
}

#[tokio::test(flavor = "multi_thread")]
async fn router_and_limit_errors_are_json_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    // A tracker that stays silent: no demo flight.
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let http = reqwest::Client::new();

    // A tile from a server with no MBTiles file.
    let (status, msg) = error_of(
        http.get(server.url("/tiles/3/1/2.png"))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert!(msg.contains("--mbtiles"), "{msg}");

    // A method the path does not serve, OPTIONS included: 405 with Allow kept.
    let resp = http
        .request(reqwest::Method::OPTIONS, server.url("/api/flights"))
        .send()
        .await
        .unwrap();
    let allow = resp.headers()["allow"].to_str().unwrap().to_string();
    assert!(allow.contains("GET") && allow.contains("POST"), "{allow}");
    let (status, msg) = error_of(resp).await;
    assert_eq!(status, StatusCode::METHOD_NOT_ALLOWED);
    assert!(msg.contains("OPTIONS"), "{msg}");

    // An over-long URL.
    let long = format!("/api/flights?pad={}", "x".repeat(20_000));
    let (status, msg) = error_of(http.get(server.url(&long)).send().await.unwrap()).await;
    assert_eq!(status, StatusCode::URI_TOO_LONG);
    assert!(msg.contains("at most"), "{msg}");
    // Longer than hyper reads (64 KiB): hyper answers before the router, in the same shape
    // (sent raw: HTTP clients refuse such URLs themselves).
    let longer = format!("/api/flights?pad={}", "x".repeat(70_000));
    let answer = raw_request(
        &server,
        &format!("GET {longer} HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"),
    );
    assert!(
        answer.starts_with("HTTP/1.1 414 "),
        "{}",
        &answer[..answer.len().min(200)]
    );
    assert!(
        answer.contains("content-type: application/json"),
        "{answer}"
    );
    assert!(
        answer.contains(r#""status":414"#) && answer.contains("at most"),
        "{answer}"
    );
    // A request hyper cannot parse at all.
    let answer = raw_request(
        &server,
        "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nBad Header\r\n\r\n",
    );
    assert!(answer.starts_with("HTTP/1.1 400 "), "{answer}");
    assert!(
        answer.contains("content-type: application/json"),
        "{answer}"
    );
    assert!(answer.contains(r#""status":400"#), "{answer}");
}

#[tokio::test(flavor = "multi_thread")]
async fn flight_input_is_checked_field_by_field() {
    let dir = tempfile::tempdir().unwrap();
    // A tracker that stays silent: no demo flight.
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let http = reqwest::Client::new();
    let flight = new_flight(&server, &http).await;

    // A reversed time window is a mistake, not an empty track.
    let url = server.url(&format!(
        "/api/flights/{}/track?from_ms=2000&to_ms=1000",
        flight.id
    ));
    let (status, msg) = error_of(http.get(url).send().await.unwrap()).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(msg.contains("from_ms") && msg.contains("to_ms"), "{msg}");

    // Unknown fields are refused on flights as everywhere else.
    for (method, url) in [
        (reqwest::Method::POST, server.url("/api/flights")),
        (
            reqwest::Method::PATCH,
            server.url(&format!("/api/flights/{}", flight.id)),
        ),
    ] {
        let (status, msg) = error_of(
            http.request(method.clone(), url)
                .bearer_auth(server.token())
                .json(&serde_json::json!({ "name": "x", "colour": "red" }))
                .send()
                .await
                .unwrap(),
        )
        .await;
        assert!(status.is_client_error(), "{method}: {status}");
        assert!(msg.contains("colour"), "{method}: {msg}");
    }

    // A 1 MB name is not a name.
    let huge = "n".repeat(1 << 20);
    let (status, msg) = error_of(
        http.post(server.url("/api/flights"))
            .bearer_auth(server.token())
            .json(&serde_json::json!({ "name": huge }))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(msg.contains("at most"), "{msg}");
    let (status, _) = error_of(
        http.patch(server.url(&format!("/api/flights/{}", flight.id)))
            .bearer_auth(server.token())
            .json(&serde_json::json!({ "name": huge }))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    let list: Vec<Flight> = http
        .get(server.url("/api/flights"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(list.len(), 1, "nothing stored from the refused requests");
    assert_eq!(list[0].name, "errors");
}
