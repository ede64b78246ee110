//! `GET /api/openapi.json` from the real server, checked against the router that serves it:
//! every documented operation reaches a handler (never the "no such API endpoint" fallback,
//! never 405), every method the router serves on a documented path is documented, the
//! operations that need the token say so and the router enforces exactly those, and every
//! schema reference resolves.

mod support;

use std::collections::BTreeSet;

use homeward_wire::ApiError;
use serde_json::Value;
use support::{FakeSerial, Server};

const METHODS: [&str; 5] = ["get", "post", "put", "patch", "delete"];

async fn document(server: &Server) -> Value {
    reqwest::get(server.url("/api/openapi.json"))
        .await
        .unwrap()
        .json()
        .await
        .unwrap()
}

/// (path with `{id}` filled in, method, operation) of every documented operation.
fn operations(doc: &Value) -> Vec<(String, String, Value)> {
    let mut ops = Vec::new();
    for (path, item) in doc["paths"].as_object().unwrap() {
        for (method, op) in item.as_object().unwrap() {
            if METHODS.contains(&method.as_str()) {
                ops.push((path.clone(), method.clone(), op.clone()));
            }
        }
    }
    ops
}

fn url_of(server: &Server, path: &str) -> String {
    // A flight or job that does not exist: handlers answer 404 with their own message.
    server.url(&path.replace("{id}", "424242"))
}

#[tokio::test(flavor = "multi_thread")]
async fn every_documented_operation_reaches_a_handler() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let doc = document(&server).await;
    assert!(doc["openapi"].as_str().unwrap().starts_with("3."));
    let client = reqwest::Client::new();
    let ops = operations(&doc);
    assert!(ops.len() >= 25, "only {} operations documented", ops.len());
    for (path, method, _) in &ops {
        // Re-read: a rotation earlier in the loop replaced the token.
        let token = std::fs::read_to_string(dir.path().join("token")).unwrap();
        let r = client
            .request(
                method.to_uppercase().parse().unwrap(),
                url_of(&server, path),
            )
            .bearer_auth(token.trim())
            .header("content-type", "application/json")
            .body("{}")
            .send()
            .await
            .unwrap();
        let status = r.status();
        assert_ne!(status, 405, "{method} {path}");
        if status == 404 {
            let e: ApiError = r.json().await.unwrap();
            assert_ne!(e.message, "no such API endpoint", "{method} {path}");
        }
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn every_method_the_router_serves_on_a_documented_path_is_documented() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let doc = document(&server).await;
    let client = reqwest::Client::new();
    for (path, item) in doc["paths"].as_object().unwrap() {
        let documented: BTreeSet<String> = item
            .as_object()
            .unwrap()
            .keys()
            .filter(|m| METHODS.contains(&m.as_str()))
            .map(|m| m.to_uppercase())
            .collect();
        // A method no route serves: the router answers 405 and lists what it does serve.
        let r = client
            .request(reqwest::Method::TRACE, url_of(&server, path))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 405, "TRACE {path}");
        let served: BTreeSet<String> = r.headers()["allow"]
            .to_str()
            .unwrap()
            .split(',')
            .map(|m| m.trim().to_string())
            .filter(|m| m != "HEAD")
            .collect();
        assert_eq!(served, documented, "{path}: served vs documented");
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn every_read_of_the_flight_store_documents_the_read_gates_503() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let doc = document(&server).await;
    let mut gated = 0;
    for (path, method, op) in operations(&doc) {
        if method == "get" && path.starts_with("/api/flights") {
            let busy = op["responses"]["503"]["description"].as_str().unwrap_or("");
            assert!(busy.contains("Retry-After"), "{method} {path}: {busy:?}");
            gated += 1;
        }
    }
    // The flight list, a flight, its track, events and sources, and its exports.
    assert!(gated >= 8, "only {gated} reads of the flight store");
}

#[tokio::test(flavor = "multi_thread")]
async fn the_operations_documented_as_needing_the_token_are_the_ones_refused_without_it() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let doc = document(&server).await;
    let client = reqwest::Client::new();
    let mut secured = 0;
    for (path, method, op) in operations(&doc) {
        let needs_token = op["security"] == serde_json::json!([{ "token": [] }]);
        if method != "get" {
            // Everything that changes data is secured; a prediction changes nothing.
            assert!(needs_token || path == "/api/predict", "{method} {path}");
        }
        assert_eq!(
            op["responses"].get("401").is_some(),
            needs_token,
            "{method} {path}: a secured operation documents its 401, an open one does not"
        );
        let r = client
            .request(
                method.to_uppercase().parse().unwrap(),
                url_of(&server, &path),
            )
            .header("content-type", "application/json")
            .body("{}")
            .send()
            .await
            .unwrap();
        assert_eq!(
            r.status() == 401,
            needs_token,
            "{method} {path}: {}",
            r.status()
        );
        secured += usize::from(needs_token);
    }
    assert!(secured >= 10, "only {secured} secured operations");
}

#[tokio::test(flavor = "multi_thread")]
async fn every_schema_reference_resolves() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let doc = document(&server).await;
    let text = doc.to_string();
    let mut refs = 0;
    for (at, _) in text.match_indices("#/components/schemas/") {
        let name: String = text[at + 21..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        assert!(
            doc["components"]["schemas"][&name].is_object(),
            "{name} is referenced but not defined"
        );
        refs += 1;
    }
    assert!(refs >= 10, "only {refs} schema references");
}
