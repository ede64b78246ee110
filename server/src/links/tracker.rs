//! The tracker link's codec: NMEA 0183 lines → raw records and fixes.

use super::codec::{Codec, CodecCounters};
use crate::decode::nmea::NmeaDecoder;
use crate::store::{Ingested, Observation};

pub const LINK: &str = "tracker";
/// Longest line kept whole; anything longer is garbage (NMEA allows 82 characters) and is
/// cut into pieces of this size so that the raw log still holds every byte.
pub const MAX_LINE_BYTES: usize = 512;

#[derive(Default)]
pub struct NmeaCodec {
    partial: Vec<u8>,
    decoder: NmeaDecoder,
}

impl NmeaCodec {
    pub fn new() -> Self {
        Self::default()
    }

    fn record(&mut self, data: Vec<u8>, received_at_ms: i64, out: &mut Vec<Ingested>) {
        let mut fixes = Vec::new();
        self.decoder
            .push_line(&String::from_utf8_lossy(&data), received_at_ms, &mut fixes);
        out.push(Ingested {
            received_at_ms,
            data,
            observations: fixes.into_iter().map(Observation::Fix).collect(),
        });
    }
}

impl Codec for NmeaCodec {
    fn feed(&mut self, bytes: &[u8], received_at_ms: i64, out: &mut Vec<Ingested>) {
        self.partial.extend_from_slice(bytes);
        let mut start = 0;
        let buf = std::mem::take(&mut self.partial);
        while let Some(pos) = buf[start..].iter().position(|&b| b == b'\n') {
            let end = start + pos + 1;
            self.record(buf[start..end].to_vec(), received_at_ms, out);
            start = end;
        }
        while buf.len() - start > MAX_LINE_BYTES {
            self.record(
                buf[start..start + MAX_LINE_BYTES].to_vec(),
                received_at_ms,
                out,
            );
            start += MAX_LINE_BYTES;
        }
        self.partial = buf[start..].to_vec();
    }

    fn flush(&mut self, received_at_ms: i64, out: &mut Vec<Ingested>) {
        if !self.partial.is_empty() {
            let data = std::mem::take(&mut self.partial);
            self.record(data, received_at_ms, out);
        }
        // A last epoch still waiting for its RMC becomes a fix of its own record-less kind:
        // attach it to an empty marker record so that it is stored with provenance.
        let mut fixes = Vec::new();
        self.decoder.flush(received_at_ms, &mut fixes);
        if !fixes.is_empty() {
            out.push(Ingested {
                received_at_ms,
                data: Vec::new(),
                observations: fixes.into_iter().map(Observation::Fix).collect(),
            });
        }
    }

    fn counters(&self) -> CodecCounters {
        let s = self.decoder.stats();
        CodecCounters {
            records: s.lines,
            bad_checksum: s.bad_checksum,
            malformed: s.malformed,
        }
    }
}

/// Decodes a whole NMEA log (an import or a stored raw stream) as the live link would.
pub fn decode_log(bytes: &[u8], received_at_ms: i64) -> Vec<Ingested> {
    let mut codec = NmeaCodec::new();
    let mut out = Vec::new();
    codec.feed(bytes, received_at_ms, &mut out);
    codec.flush(received_at_ms, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_split_and_no_byte_is_lost() {
        let mut input: Vec<u8> = b"$A*00\r\n$B*00\r\npartial".to_vec();
        input.extend(std::iter::repeat_n(b'x', 1200));
        let mut codec = NmeaCodec::new();
        let mut out = Vec::new();
        // Fed in awkward pieces, as a serial port delivers them.
        for chunk in input.chunks(7) {
            codec.feed(chunk, 0, &mut out);
        }
        codec.flush(0, &mut out);
        assert!(out.iter().all(|r| r.data.len() <= MAX_LINE_BYTES));
        assert_eq!(out[0].data, b"$A*00\r\n");
        assert_eq!(out[1].data, b"$B*00\r\n");
        let all: Vec<u8> = out.iter().flat_map(|r| r.data.clone()).collect();
        assert_eq!(all, input);
        assert_eq!(codec.counters().malformed, codec.counters().records);
    }
}
