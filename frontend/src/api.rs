//! Reads from the server's HTTP API.

use homeward_wire::{Flight, Track};

pub async fn flights() -> Result<Vec<Flight>, gloo_net::Error> {
    gloo_net::http::Request::get("/api/flights")
        .send()
        .await?
        .json()
        .await
}

pub async fn track(flight_id: i64) -> Result<Track, gloo_net::Error> {
    gloo_net::http::Request::get(&format!("/api/flights/{flight_id}/track"))
        .send()
        .await?
        .json()
        .await
}
