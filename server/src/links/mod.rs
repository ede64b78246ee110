//! Links: the devices and feeds the ground station reads — trackers (NMEA 0183, APRS over
//! KISS/TNC2/APRS-IS, UKHAS, payload summaries), the chase car's GPS and the autopilot
//! (MAVLink 2). One runner owns each, reopens it with backoff when it goes
//! away, stores every byte raw before decoding, and publishes what was stored.

pub mod autopilot;
pub mod health;
pub mod runner;
pub mod serial;
pub mod sources;
pub mod spool;
pub mod transport;

use std::sync::Arc;

use tokio::sync::Mutex;

use crate::store::Store;

/// The flight that incoming data belongs to, shared by all links: created on first data
/// (or resumed after a restart), or chosen explicitly.
#[derive(Clone, Default)]
pub struct CurrentFlight(Arc<Mutex<Option<i64>>>);

impl CurrentFlight {
    pub async fn get_or_start(&self, store: &Store, now_ms: i64) -> anyhow::Result<i64> {
        let mut cur = self.0.lock().await;
        match *cur {
            Some(id) => Ok(id),
            None => Ok(*cur.insert(store.resume_or_create_flight(now_ms).await?)),
        }
    }

    pub async fn get(&self) -> Option<i64> {
        *self.0.lock().await
    }

    pub async fn set(&self, id: Option<i64>) {
        *self.0.lock().await = id;
    }
}
