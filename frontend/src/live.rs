//! The live WebSocket: every message the server pushes, delivered to a callback, with
//! reconnection after the link drops.

use futures_util::StreamExt;
use gloo_net::websocket::{futures::WebSocket, Message};
use homeward_wire::LiveMessage;

const RECONNECT_MS: u32 = 1000;

/// `ws://host/api/live` for the page's own host.
fn live_url() -> String {
    let loc = web_sys::window().map(|w| w.location());
    let host = loc.as_ref().and_then(|l| l.host().ok()).unwrap_or_default();
    let secure = loc
        .and_then(|l| l.protocol().ok())
        .is_some_and(|p| p == "https:");
    format!("{}://{host}/api/live", if secure { "wss" } else { "ws" })
}

/// Runs forever: connects, calls `on_open` (to refill what was missed), then `on_message`
/// per message; calls `on_close` and reconnects after a second when the socket closes.
pub async fn run(on_open: impl Fn(), on_close: impl Fn(), on_message: impl Fn(LiveMessage)) {
    loop {
        if let Ok(ws) = WebSocket::open(&live_url()) {
            on_open();
            let (_tx, mut rx) = ws.split();
            while let Some(Ok(msg)) = rx.next().await {
                if let Message::Text(text) = msg {
                    match serde_json::from_str::<LiveMessage>(&text) {
                        Ok(m) => on_message(m),
                        Err(e) => {
                            web_sys::console::warn_1(&format!("bad live message: {e}").into())
                        }
                    }
                }
            }
            on_close();
        }
        gloo_timers_sleep(RECONNECT_MS).await;
    }
}

/// Waits `ms` milliseconds (a browser timeout as a future).
pub async fn gloo_timers_sleep(ms: u32) {
    let promise = js_sys::Promise::new(&mut |resolve, _| {
        if let Some(w) = web_sys::window() {
            let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, ms as i32);
        }
    });
    let _ = wasm_bindgen_futures::JsFuture::from(promise).await;
}
