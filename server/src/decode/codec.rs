//! A codec turns the bytes of one link into raw records and what they decode to. Links feed
//! it live, import feeds it files, replay feeds it stored records: one decoding for all three.

use std::collections::BTreeSet;

use super::range::Reasons;
use super::{Ingested, Observation};
use homeward_wire::{Fix, Source};

/// Names of the record streams (a raw record's `link`); each says how its bytes decode.
/// One link of each kind at a time.
pub mod link {
    /// NMEA 0183 from the tracker's GPS.
    pub const TRACKER: &str = "tracker";
    /// MAVLink 2 from the autopilot.
    pub const AUTOPILOT: &str = "autopilot";
    /// APRS as TNC2 text lines: a serial TNC in text mode, or an aprs.fi export.
    pub const APRS: &str = "aprs";
    /// APRS-IS: TNC2 lines from an APRS-IS server.
    pub const APRS_IS: &str = "aprs-is";
    /// APRS as KISS frames: a serial KISS TNC, or Direwolf's KISS TCP port.
    pub const APRS_KISS: &str = "aprs-kiss";
    /// UKHAS sentence lines from a LoRa/RTTY/FSK gateway (serial or UDP) or a log.
    pub const UKHAS: &str = "ukhas";
    /// chasemapper payload-summary JSON datagrams (auto_rx, horusdemodlib).
    pub const PAYLOAD_SUMMARY: &str = "payload-summary";
    /// radiosonde_auto_rx CSV telemetry logs (import).
    pub const AUTO_RX: &str = "auto-rx";
    /// The chase car's GPS as NMEA 0183.
    pub const CHASE: &str = "chase";
    /// The chase car's GPS through gpsd's JSON.
    pub const CHASE_GPSD: &str = "chase-gpsd";

    pub const ALL: [&str; 10] = [
        TRACKER,
        AUTOPILOT,
        APRS,
        APRS_IS,
        APRS_KISS,
        UKHAS,
        PAYLOAD_SUMMARY,
        AUTO_RX,
        CHASE,
        CHASE_GPSD,
    ];
}

/// What decoding needs beyond the bytes: whose positions count, and how UKHAS payloads
/// lay out their sentences.
#[derive(Debug, Clone, Default)]
pub struct DecodeConfig {
    pub payloads: Payloads,
    pub ukhas_layouts: std::collections::BTreeMap<String, super::ukhas::Layout>,
}

/// The codec for a link's records, by the link's name; None for a name no codec reads.
pub fn for_link(name: &str, cfg: &DecodeConfig) -> Option<Box<dyn Codec>> {
    use super::aprs_codec::{KissCodec, Tnc2Codec};
    use super::json_sources::{codec as json, Format};
    let p = || cfg.payloads.clone();
    Some(match name {
        link::TRACKER | link::CHASE => Box::new(super::nmea::NmeaCodec::new()),
        link::AUTOPILOT => Box::new(super::mavlink_codec::MavlinkCodec::default()),
        link::APRS | link::APRS_IS => Box::new(Tnc2Codec::new(p())),
        link::APRS_KISS => Box::new(KissCodec::new(p())),
        link::UKHAS => Box::new(super::ukhas::UkhasCodec::new(
            p(),
            cfg.ukhas_layouts.clone(),
        )),
        link::PAYLOAD_SUMMARY => json(Format::PayloadSummary, p()),
        link::AUTO_RX => json(Format::AutoRx, p()),
        link::CHASE_GPSD => json(Format::Gpsd, p()),
        _ => return None,
    })
}

/// Counters a codec keeps, shown as link health.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CodecCounters {
    /// Records decoded (sentences or frames), good or bad.
    pub records: u64,
    pub bad_checksum: u64,
    pub malformed: u64,
}

/// What a decoder of payload reports counts, each step giving what the record gives:
/// records read, fixes kept, records that are not ours, and why records gave no fix.
#[derive(Debug, Clone, Default)]
pub struct Tally {
    pub records: u64,
    pub fixes: u64,
    /// Records of another payload or station (for JSON sources also those with no position).
    pub others: u64,
    pub rejected: Reasons,
}

impl Tally {
    pub fn fix(&mut self, source: Source, fix: Fix) -> Vec<Observation> {
        self.fixes += 1;
        vec![Observation::PayloadFix { source, fix }]
    }

    pub fn other(&mut self) -> Vec<Observation> {
        self.others += 1;
        Vec::new()
    }

    pub fn reject(&mut self, reason: &'static str) -> Vec<Observation> {
        self.rejected.add(reason);
        Vec::new()
    }

    /// As link health, for sources without a checksum: every rejection is malformed.
    pub fn counters(&self) -> CodecCounters {
        CodecCounters {
            records: self.records,
            bad_checksum: 0,
            malformed: self.rejected.total(),
        }
    }
}

pub trait Codec: Send + 'static {
    /// Cuts `bytes` into raw records, decoding each; every input byte ends up in exactly one
    /// record's `data` (now, or on a later call once its record is complete).
    fn feed(&mut self, bytes: &[u8], received_at_ms: i64, out: &mut Vec<Ingested>);
    /// Emits whatever is buffered, e.g. when the device goes away.
    fn flush(&mut self, _received_at_ms: i64, _out: &mut Vec<Ingested>) {}
    fn counters(&self) -> CodecCounters;
    /// Records that gave no fix, by reason (malformed, out of range...), for link health.
    fn rejected(&self) -> Reasons {
        Reasons::default()
    }
}

impl Codec for Box<dyn Codec> {
    fn feed(&mut self, bytes: &[u8], received_at_ms: i64, out: &mut Vec<Ingested>) {
        (**self).feed(bytes, received_at_ms, out)
    }

    fn flush(&mut self, received_at_ms: i64, out: &mut Vec<Ingested>) {
        (**self).flush(received_at_ms, out)
    }

    fn counters(&self) -> CodecCounters {
        (**self).counters()
    }

    fn rejected(&self) -> Reasons {
        (**self).rejected()
    }
}

/// Decodes one record at a time (a line, or a datagram): what the line and datagram codecs
/// are built from.
pub trait RecordDecoder: Send + 'static {
    /// Longest record kept whole; longer runs without a line break are cut at this size.
    const MAX_BYTES: usize;
    fn record(&mut self, data: &[u8], received_at_ms: i64) -> Vec<Observation>;
    /// What is left at the end of the stream (an epoch still being assembled).
    fn finish(&mut self, _received_at_ms: i64) -> Vec<Observation> {
        Vec::new()
    }
    fn counters(&self) -> CodecCounters;
    fn rejected(&self) -> Reasons {
        Reasons::default()
    }
}

/// A codec of line-delimited records (NMEA, TNC2, UKHAS, gpsd JSON, auto_rx CSV): one raw
/// record per line, each keeping its line break. A run longer than the decoder's
/// `MAX_BYTES` without one is cut into pieces of that size, so garbage reaches the raw log
/// whole.
#[derive(Debug, Default)]
pub struct Lines<D> {
    partial: Vec<u8>,
    pub decoder: D,
}

impl<D: RecordDecoder> Lines<D> {
    pub fn with(decoder: D) -> Self {
        Self {
            partial: Vec::new(),
            decoder,
        }
    }

    fn record(&mut self, data: Vec<u8>, received_at_ms: i64, out: &mut Vec<Ingested>) {
        let observations = self.decoder.record(&data, received_at_ms);
        out.push(Ingested {
            received_at_ms,
            data,
            observations,
        });
    }
}

impl<D: RecordDecoder> Codec for Lines<D> {
    fn feed(&mut self, bytes: &[u8], received_at_ms: i64, out: &mut Vec<Ingested>) {
        self.partial.extend_from_slice(bytes);
        let buf = std::mem::take(&mut self.partial);
        let mut start = 0;
        while let Some(pos) = buf[start..].iter().position(|&b| b == b'\n') {
            let end = start + pos + 1;
            self.record(buf[start..end].to_vec(), received_at_ms, out);
            start = end;
        }
        while buf.len() - start > D::MAX_BYTES {
            self.record(
                buf[start..start + D::MAX_BYTES].to_vec(),
                received_at_ms,
                out,
            );
            start += D::MAX_BYTES;
        }
        self.partial = buf[start..].to_vec();
    }

    fn flush(&mut self, received_at_ms: i64, out: &mut Vec<Ingested>) {
        if !self.partial.is_empty() {
            let data = std::mem::take(&mut self.partial);
            self.record(data, received_at_ms, out);
        }
        // What the decoder still held becomes observations of an empty marker record, so
        // that it is stored with provenance.
        let observations = self.decoder.finish(received_at_ms);
        if !observations.is_empty() {
            out.push(Ingested {
                received_at_ms,
                data: Vec::new(),
                observations,
            });
        }
    }

    fn counters(&self) -> CodecCounters {
        self.decoder.counters()
    }

    fn rejected(&self) -> Reasons {
        self.decoder.rejected()
    }
}

/// A codec of whole deliveries (UDP datagrams): each feed is one raw record.
#[derive(Debug, Default)]
pub struct Datagrams<D>(pub D);

impl<D: RecordDecoder> Codec for Datagrams<D> {
    fn feed(&mut self, bytes: &[u8], received_at_ms: i64, out: &mut Vec<Ingested>) {
        out.push(Ingested {
            received_at_ms,
            data: bytes.to_vec(),
            observations: self.0.record(bytes, received_at_ms),
        });
    }

    fn counters(&self) -> CodecCounters {
        self.0.counters()
    }

    fn rejected(&self) -> Reasons {
        self.0.rejected()
    }
}

/// The payloads whose positions become fixes on a shared link (APRS, UKHAS, radiosondes):
/// given callsigns, or every one heard.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Payloads(Option<BTreeSet<String>>);

impl Payloads {
    /// Every station: for an import of a file the user chose.
    pub fn all() -> Self {
        Self(None)
    }

    /// Only these callsigns (case-insensitive, SSID included).
    pub fn only<I: IntoIterator<Item = S>, S: AsRef<str>>(calls: I) -> Self {
        Self(Some(
            calls
                .into_iter()
                .map(|c| c.as_ref().to_ascii_uppercase())
                .collect(),
        ))
    }

    pub fn contains(&self, call: &str) -> bool {
        self.0
            .as_ref()
            .is_none_or(|set| set.contains(&call.to_ascii_uppercase()))
    }

    /// The callsigns, when limited.
    pub fn calls(&self) -> Option<&BTreeSet<String>> {
        self.0.as_ref()
    }
}
