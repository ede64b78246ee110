//! Live fan-out: every stored observation goes to every connected console.
//!
//! Messages are serialised once and shared, so a hundred consoles cost one encode.

use std::sync::Arc;

use homeward_wire::LiveMessage;
use tokio::sync::broadcast;

/// How many messages a slow console may fall behind before it skips ahead.
const BACKLOG: usize = 4096;

#[derive(Clone)]
pub struct Hub {
    tx: broadcast::Sender<Arc<str>>,
    /// The same messages, typed, for consumers inside the server (live planning).
    typed: broadcast::Sender<LiveMessage>,
}

impl Default for Hub {
    fn default() -> Self {
        Self::new()
    }
}

impl Hub {
    pub fn new() -> Self {
        Self {
            tx: broadcast::channel(BACKLOG).0,
            typed: broadcast::channel(BACKLOG).0,
        }
    }

    pub fn publish(&self, msg: &LiveMessage) {
        if self.typed.receiver_count() > 0 {
            let _ = self.typed.send(msg.clone());
        }
        if let Some(json) = encode(msg) {
            // No subscriber is not an error: nobody is watching yet.
            drop(self.tx.send(json));
        }
    }

    pub fn subscribe(&self) -> broadcast::Receiver<Arc<str>> {
        self.tx.subscribe()
    }

    pub fn subscribe_typed(&self) -> broadcast::Receiver<LiveMessage> {
        self.typed.subscribe()
    }
}

/// A live message as the WebSocket carries it (one JSON text frame); the hub encodes each
/// message once for every console, and a console's on-connect snapshot goes the same way.
pub fn encode(msg: &LiveMessage) -> Option<Arc<str>> {
    serde_json::to_string(msg)
        .inspect_err(|e| tracing::error!(error = %e, "cannot encode live message"))
        .ok()
        .map(Into::into)
}
