//! The tracker link: NMEA lines from a serial device → raw store → fixes → live stream.
//!
//! Every line is stored raw before it is decoded, in the same transaction as the fixes
//! decoded from it, and only published to consoles once it is on disk.

use std::time::Duration;

use homeward_wire::LiveMessage;
use tracing::{info, warn};

use super::serial::{self, LineReader, SerialSpec};
use crate::decode::nmea::NmeaDecoder;
use crate::live::Hub;
use crate::store::{now_ms, Ingested, Store};

pub const LINK: &str = "tracker";
const BACKOFF_MIN: Duration = Duration::from_millis(200);
const BACKOFF_MAX: Duration = Duration::from_secs(5);

/// Reads the tracker forever, reopening the device with backoff when it goes away.
pub async fn run(spec: SerialSpec, store: Store, hub: Hub) {
    let mut decoder = NmeaDecoder::new();
    let mut flight_id: Option<i64> = None;
    let mut backoff = BACKOFF_MIN;
    loop {
        match serial::open(&spec) {
            Ok(port) => {
                info!(device = %spec, "tracker link open");
                backoff = BACKOFF_MIN;
                let mut reader = LineReader::new(port);
                if let Err(e) =
                    read_until_closed(&mut reader, &mut decoder, &mut flight_id, &store, &hub).await
                {
                    warn!(device = %spec, error = %e, "tracker link lost");
                }
            }
            Err(e) => warn!(device = %spec, error = %e, "cannot open tracker device"),
        }
        tokio::time::sleep(backoff).await;
        backoff = (backoff * 2).min(BACKOFF_MAX);
    }
}

async fn read_until_closed<R: tokio::io::AsyncRead + Unpin>(
    reader: &mut LineReader<R>,
    decoder: &mut NmeaDecoder,
    flight_id: &mut Option<i64>,
    store: &Store,
    hub: &Hub,
) -> anyhow::Result<()> {
    while let Some(lines) = reader.next_lines().await? {
        let received_at_ms = now_ms();
        let batch: Vec<Ingested> = lines
            .into_iter()
            .map(|data| {
                let mut fixes = Vec::new();
                decoder.push_line(&String::from_utf8_lossy(&data), received_at_ms, &mut fixes);
                Ingested {
                    received_at_ms,
                    data,
                    fixes,
                }
            })
            .collect();
        let id = match *flight_id {
            Some(id) => id,
            None => *flight_id.insert(store.resume_or_create_flight(received_at_ms).await?),
        };
        store.ingest(id, LINK, &batch).await?;
        for fix in batch.into_iter().flat_map(|r| r.fixes) {
            hub.publish(&LiveMessage::Fix {
                flight_id: id,
                source: LINK.into(),
                fix,
            });
        }
    }
    Ok(())
}
