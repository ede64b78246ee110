//! `GET /api/openapi.json` from the real server: an OpenAPI 3 document whose every operation
//! reaches a handler (never the "no such API endpoint" fallback, never 405).

mod support;

use homeward_wire::ApiError;
use support::Server;

#[tokio::test(flavor = "multi_thread")]
async fn every_documented_operation_reaches_a_handler() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(dir.path(), &[]);
    let doc: serde_json::Value = reqwest::get(server.url("/api/openapi.json"))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert!(doc["openapi"].as_str().unwrap().starts_with("3."));
    let client = reqwest::Client::new();
    let mut checked = 0;
    for (path, item) in doc["paths"].as_object().unwrap() {
        for method in item.as_object().unwrap().keys() {
            if method == "parameters" {
                continue;
            }
            // A flight that does not exist: handlers answer 404 with their own message.
            let url = server.url(&path.replace("{id}", "424242"));
            // Re-read: a rotation earlier in the loop replaced the token.
            let token = std::fs::read_to_string(dir.path().join("token")).unwrap();
            let r = client
                .request(method.to_uppercase().parse().unwrap(), &url)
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
            checked += 1;
        }
    }
    assert!(checked >= 16, "only {checked} operations documented");
}
