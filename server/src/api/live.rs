//! `GET /api/live`: a WebSocket on which the server pushes every new [`LiveMessage`] as JSON.
//!
//! [`LiveMessage`]: homeward_wire::LiveMessage

use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::State;
use axum::http::HeaderMap;
use axum::response::Response;
use tokio::sync::broadcast::error::RecvError;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::access::{check_origin, AllowedHosts};
use super::AppState;
use crate::links::health::Health;
use crate::live::Hub;
use homeward_wire::{LinkHealth, LiveMessage};

pub fn reads() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(upgrade))
}

/// WebSocket of live messages (JSON text frames, `LiveMessage` tagged by `type`)
#[utoipa::path(get, path = "/live", tag = "live",
    responses((status = 101, description = "Switching to the WebSocket; then one LiveMessage per text frame", body = homeward_wire::LiveMessage),
              (status = 403, description = "A page from another origin", body = homeward_wire::ApiError)))]
async fn upgrade(
    ws: WebSocketUpgrade,
    headers: HeaderMap,
    State(hub): State<Hub>,
    State(health): State<Health>,
    State(allowed): State<AllowedHosts>,
) -> Response {
    if let Err(refused) = check_origin(&headers, &allowed) {
        return refused;
    }
    // Subscribed before the snapshot is taken, so no change falls between the two.
    let rx = hub.subscribe();
    let links = health.all();
    ws.on_upgrade(move |socket| forward(socket, links, rx))
}

/// Sends each link's health as it is now (a console that connects or reconnects knows at once
/// whether data flows, not at the link's next change), then every live message.
async fn forward(
    mut socket: WebSocket,
    links: Vec<LinkHealth>,
    mut rx: tokio::sync::broadcast::Receiver<std::sync::Arc<str>>,
) {
    for health in links {
        let Some(json) = crate::live::encode(&LiveMessage::Link { health }) else {
            continue;
        };
        if socket
            .send(Message::Text(json.as_ref().into()))
            .await
            .is_err()
        {
            return;
        }
    }
    loop {
        tokio::select! {
            msg = rx.recv() => match msg {
                Ok(json) => {
                    if socket.send(Message::Text(json.as_ref().into())).await.is_err() {
                        return;
                    }
                }
                // A console too slow to keep up skips ahead; it refetches the track on reconnect.
                Err(RecvError::Lagged(_)) => continue,
                Err(RecvError::Closed) => return,
            },
            incoming = socket.recv() => match incoming {
                Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return,
                Some(Ok(_)) => {}
            },
        }
    }
}
