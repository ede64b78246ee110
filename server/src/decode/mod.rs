//! Decoders: raw link records in, typed observations out. Pure, no I/O. The types here are
//! what every link, import and replay produce and what the store takes.

pub mod aprs;
pub mod aprs_codec;
pub mod codec;
pub mod json_sources;
pub mod mavlink;
pub mod mavlink_codec;
pub mod nmea;
pub mod range;
pub mod ukhas;

use homeward_wire::{Fix, Phase, Source};

pub use codec::{Codec, CodecCounters};

/// The part of an autopilot status message that is kept per sample.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StatusSample {
    pub time_ms: i64,
    pub phase: Phase,
    pub servo_us: Option<u16>,
    pub mission_current: Option<u16>,
    /// The vehicle's own wind estimate (WIND_COV), m/s toward east and north.
    pub wind_east_mps: Option<f64>,
    pub wind_north_mps: Option<f64>,
}

/// Something decoded from a raw record.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Observation {
    /// A fix of the link's own source, the one the link is named after (the tracker, the
    /// autopilot, the chase car's NMEA receiver).
    Fix(Fix),
    /// A fix of a source the record names: one of the payloads a shared link hears (an APRS
    /// callsign, a UKHAS payload, a radiosonde serial), each its own track, or the chase car
    /// through gpsd.
    PayloadFix {
        source: Source,
        fix: Fix,
    },
    Status(StatusSample),
    /// A phase change or a message from the vehicle, kept as a flight event.
    Event {
        kind: String,
        message: String,
    },
}

impl Observation {
    /// The fix, for either kind of fix.
    pub fn fix(&self) -> Option<&Fix> {
        match self {
            Observation::Fix(fix) | Observation::PayloadFix { fix, .. } => Some(fix),
            _ => None,
        }
    }
}

/// One raw record as it came off a link, with what was decoded from it (serialisable: the
/// link's spool keeps records the store refused in a side file).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Ingested {
    pub received_at_ms: i64,
    pub data: Vec<u8>,
    pub observations: Vec<Observation>,
}
