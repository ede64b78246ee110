//! A link codec turns the bytes of one device into raw records and what they decode to.

use crate::store::Ingested;

/// Counters a codec keeps, shown as link health.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CodecCounters {
    /// Records decoded (sentences or frames), good or bad.
    pub records: u64,
    pub bad_checksum: u64,
    pub malformed: u64,
}

pub trait Codec: Send + 'static {
    /// Cuts `bytes` into raw records, decoding each; every input byte ends up in exactly one
    /// record's `data` (now, or on a later call once its record is complete).
    fn feed(&mut self, bytes: &[u8], received_at_ms: i64, out: &mut Vec<Ingested>);
    /// Emits whatever is buffered, e.g. when the device goes away.
    fn flush(&mut self, received_at_ms: i64, out: &mut Vec<Ingested>);
    fn counters(&self) -> CodecCounters;
}
