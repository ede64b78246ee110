//! Link health as the console shows it: connected, age of the last byte, error counters.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use homeward_wire::{LinkHealth, LiveMessage};

use crate::live::Hub;

/// Health of every link, published to consoles when it changes.
#[derive(Clone, Default)]
pub struct Health(Arc<Mutex<BTreeMap<String, LinkHealth>>>);

impl Health {
    /// Changes one link's entry and publishes the result.
    pub fn update(&self, hub: &Hub, link: &str, f: impl FnOnce(&mut LinkHealth)) {
        let snapshot = {
            let Ok(mut map) = self.0.lock() else { return };
            let h = map.entry(link.to_string()).or_insert_with(|| LinkHealth {
                link: link.into(),
                ..LinkHealth::default()
            });
            f(h);
            h.clone()
        };
        hub.publish(&LiveMessage::Link { health: snapshot });
    }

    pub fn all(&self) -> Vec<LinkHealth> {
        self.0
            .lock()
            .map(|m| m.values().cloned().collect())
            .unwrap_or_default()
    }

    pub fn get(&self, link: &str) -> Option<LinkHealth> {
        self.0.lock().ok().and_then(|m| m.get(link).cloned())
    }
}
