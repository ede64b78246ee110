//! The autopilot link's codec: MAVLink 2 bytes → raw records, status, fixes, events; and the
//! uplink through which the mission protocol and commands reach the vehicle.

use std::sync::{Arc, Mutex};

use homeward_firmware::mavlink::RxFrame;
use tokio::sync::{broadcast, mpsc};

use super::codec::{Codec, CodecCounters};
use crate::decode::mavlink::MavlinkDecoder;
use crate::store::{Ingested, StatusSample};

pub const LINK: &str = "autopilot";

/// Each read from the device is one raw record: MAVLink has no line breaks, and the bytes
/// are kept exactly as they arrived so that the stream can be decoded again.
pub struct MavlinkCodec {
    decoder: MavlinkDecoder,
    frames: broadcast::Sender<RxFrame>,
}

impl MavlinkCodec {
    pub fn new(frames: broadcast::Sender<RxFrame>) -> Self {
        Self {
            decoder: MavlinkDecoder::new(),
            frames,
        }
    }
}

impl Codec for MavlinkCodec {
    fn feed(&mut self, bytes: &[u8], received_at_ms: i64, out: &mut Vec<Ingested>) {
        let (mut observations, mut frames) = (Vec::new(), Vec::new());
        self.decoder
            .push(bytes, received_at_ms, &mut observations, &mut frames);
        for f in frames {
            // Nobody listening (no upload in progress) is fine.
            let _ = self.frames.send(f);
        }
        out.push(Ingested {
            received_at_ms,
            data: bytes.to_vec(),
            observations,
        });
    }

    fn flush(&mut self, _received_at_ms: i64, _out: &mut Vec<Ingested>) {}

    fn counters(&self) -> CodecCounters {
        let s = self.decoder.stats();
        CodecCounters {
            records: s.frames + s.bad_crc + s.unknown,
            bad_checksum: s.bad_crc,
            malformed: s.unknown,
        }
    }
}

/// The ground side of the autopilot link: write frames up, watch frames come down.
#[derive(Clone)]
pub struct Uplink {
    pub tx: mpsc::Sender<Vec<u8>>,
    pub frames: broadcast::Sender<RxFrame>,
}

impl Uplink {
    /// A new uplink and the receiver the link runner drains into the device.
    pub fn new() -> (Self, mpsc::Receiver<Vec<u8>>) {
        let (tx, rx) = mpsc::channel(256);
        (
            Self {
                tx,
                frames: broadcast::channel(1024).0,
            },
            rx,
        )
    }
}

/// The autopilot's most recent status, for decisions such as "only upload in PRELAUNCH".
#[derive(Clone, Default)]
pub struct LatestStatus(Arc<Mutex<Option<StatusSample>>>);

impl LatestStatus {
    pub fn set(&self, s: StatusSample) {
        if let Ok(mut v) = self.0.lock() {
            *v = Some(s);
        }
    }

    pub fn get(&self) -> Option<StatusSample> {
        self.0.lock().ok().and_then(|v| v.clone())
    }
}
