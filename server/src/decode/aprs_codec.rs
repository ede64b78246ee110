//! APRS links' codecs: TNC2 text lines (a TNC in text mode, APRS-IS, aprs.fi exports) and
//! KISS frames (a TNC in KISS mode, Direwolf). Both keep every packet raw; only positions
//! of the payload callsigns become fixes, each under its callsign as the fix's source.

use std::collections::VecDeque;

use chrono::{NaiveDateTime, TimeZone, Utc};

use super::aprs::{self, AprsError, Packet};
pub use super::codec::Payloads;
use super::codec::{Codec, CodecCounters, Lines, RecordDecoder, Tally};
use super::range::{self, Reasons};
use super::{Ingested, Observation};

/// Digipeaters repeat a packet within seconds; APRS-IS drops copies seen within 30 s.
pub const DUPLICATE_WINDOW_MS: i64 = 30_000;
/// Longest TNC2 line kept whole (AX.25 info is at most 256 bytes, plus header and path).
pub const MAX_LINE_BYTES: usize = 1024;
/// Fixes remembered to recognise a delayed copy of a report already seen.
const RECENT_FIXES: usize = 256;
/// A source heard again within this time continues its clock: its next time of day is
/// placed nearest to its last one (plus the time since), not nearest to the arrival.
const CLOCK_CONTINUITY_MS: i64 = 30 * 60_000;

/// Packets → observations for one APRS link: filter, duplicates, positions, counts.
#[derive(Debug, Default)]
pub struct AprsDecoder {
    payloads: Payloads,
    /// (received, source, info) of recent packets, oldest first.
    recent: VecDeque<(i64, String, Vec<u8>)>,
    /// (source, time, lat, lon) of recent fixes that carried their own time.
    recent_fixes: VecDeque<(String, i64, f64, f64)>,
    /// (source, arrival, stated time) of each payload's last dated report.
    clocks: Vec<(String, i64, i64)>,
    /// Its `others` are packets of stations that are not payloads; its rejections, records
    /// malformed or out of range.
    pub tally: Tally,
    pub duplicates: u64,
    /// Packets that are not positions (status, messages, telemetry definitions...).
    pub other_kinds: u64,
}

impl AprsDecoder {
    pub fn new(payloads: Payloads) -> Self {
        Self {
            payloads,
            ..Self::default()
        }
    }

    /// What one packet (or the reason it is none) gives.
    pub fn packet(
        &mut self,
        packet: Result<Packet, AprsError>,
        received_at_ms: i64,
    ) -> Vec<Observation> {
        self.tally.records += 1;
        let p = match packet {
            Ok(p) => p,
            Err(e) => return self.tally.reject(e.reason()),
        };
        while self
            .recent
            .front()
            .is_some_and(|(t, ..)| received_at_ms - t > DUPLICATE_WINDOW_MS || *t > received_at_ms)
        {
            self.recent.pop_front();
        }
        if self
            .recent
            .iter()
            .any(|(_, s, i)| *s == p.source && *i == p.info)
        {
            self.duplicates += 1;
            return Vec::new();
        }
        self.recent
            .push_back((received_at_ms, p.source.clone(), p.info.clone()));
        if !self.payloads.contains(&p.source) {
            return self.tally.other();
        }
        // A report states only its time of day (or day and time): it is dated nearest to
        // where this source's clock should be now, so a recorded feed played through a
        // TNC, or a payload whose clock is off, keeps its own order across midnight.
        let clock = self
            .clocks
            .iter()
            .find(|(s, arrived, _)| {
                *s == p.source && (0..=CLOCK_CONTINUITY_MS).contains(&(received_at_ms - arrived))
            })
            .map_or(received_at_ms, |(_, arrived, t)| {
                t + (received_at_ms - arrived)
            });
        match aprs::position(&p, clock).and_then(|pos| {
            let source = range::payload_source(&p.source).map_err(AprsError::OutOfRange)?;
            Ok(pos.map(|pos| (source, pos)))
        }) {
            Ok(Some((source, pos))) => {
                if let Some(t) = pos.time_ms {
                    let key = (p.source.clone(), t, pos.lat_deg, pos.lon_deg);
                    if self.recent_fixes.contains(&key) {
                        // A delayed copy (a late digipeater, a slow igate) of a report kept.
                        self.duplicates += 1;
                        return Vec::new();
                    }
                    if self.recent_fixes.len() == RECENT_FIXES {
                        self.recent_fixes.pop_front();
                    }
                    self.recent_fixes.push_back(key);
                    self.clocks.retain(|(s, ..)| *s != p.source);
                    self.clocks.push((p.source.clone(), received_at_ms, t));
                }
                self.tally.fix(source, pos.fix(received_at_ms))
            }
            Ok(None) => {
                self.other_kinds += 1;
                Vec::new()
            }
            Err(e) => self.tally.reject(e.reason()),
        }
    }

    pub fn counters(&self) -> CodecCounters {
        self.tally.counters()
    }
}

/// The arrival time an aprs.fi raw export writes before each packet
/// (`2020-11-07 09:38:16 EST: `), as Unix ms, and the rest of the line.
pub fn aprs_fi_prefix(line: &[u8]) -> Option<(i64, &[u8])> {
    let sep = line.windows(2).take(40).position(|w| w == b": ")?;
    let stamp = std::str::from_utf8(&line[..sep]).ok()?;
    let (datetime, zone) = stamp.rsplit_once(' ')?;
    let naive = NaiveDateTime::parse_from_str(datetime, "%Y-%m-%d %H:%M:%S").ok()?;
    let offset_s = zone_offset_s(zone)?;
    let ms = Utc.from_utc_datetime(&naive).timestamp_millis() - offset_s * 1000;
    Some((ms, &line[stamp.len() + 2..]))
}

/// UTC offset of a zone as aprs.fi writes it: an abbreviation or `±HHMM`. Abbreviations are
/// not IANA names (chrono-tz cannot read them), so the common ones are listed here.
pub fn zone_offset_s(zone: &str) -> Option<i64> {
    if let (Some(sign @ ('+' | '-')), Some(hhmm)) = (zone.chars().next(), zone.get(1..)) {
        if hhmm.len() != 4 || !hhmm.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let off = hhmm[..2].parse::<i64>().ok()? * 3600 + hhmm[2..].parse::<i64>().ok()? * 60;
        return Some(if sign == '-' { -off } else { off });
    }
    // Ambiguous abbreviations (IST) are left out rather than guessed.
    let minutes = match zone {
        "UTC" | "GMT" | "Z" | "WET" => 0,
        "BST" | "WEST" | "CET" | "MET" => 60,
        "CEST" | "MEST" | "EET" | "SAST" => 120,
        "EEST" | "MSK" => 180,
        "JST" | "KST" => 540,
        "ACST" => 570,
        "AEST" => 600,
        "ACDT" => 630,
        "AEDT" => 660,
        "NZST" => 720,
        "NZDT" => 780,
        "NDT" => -150,
        "NST" => -210,
        "ADT" => -180,
        "AST" | "EDT" => -240,
        "EST" | "CDT" => -300,
        "CST" | "MDT" => -360,
        "MST" | "PDT" => -420,
        "PST" | "AKDT" => -480,
        "AKST" => -540,
        "HST" => -600,
        _ => return None,
    };
    Some(minutes * 60)
}

/// TNC2 text lines: a serial TNC in text mode, an APRS-IS feed (whose `#` lines are server
/// comments) or an aprs.fi export (whose lines start with their arrival time).
pub type Tnc2Codec = Lines<Tnc2Lines>;

impl Tnc2Codec {
    pub fn new(payloads: Payloads) -> Self {
        Lines::with(Tnc2Lines {
            aprs: AprsDecoder::new(payloads),
            comments: 0,
        })
    }
}

/// The decoder of one TNC2 line.
#[derive(Debug, Default)]
pub struct Tnc2Lines {
    pub aprs: AprsDecoder,
    /// Server comments and blank lines.
    pub comments: u64,
}

impl RecordDecoder for Tnc2Lines {
    const MAX_BYTES: usize = MAX_LINE_BYTES;

    fn record(&mut self, data: &[u8], received_at_ms: i64) -> Vec<Observation> {
        let trimmed = data.trim_ascii();
        if trimmed.is_empty() || trimmed.starts_with(b"#") {
            self.comments += 1;
            return Vec::new();
        }
        let (at, packet) = aprs_fi_prefix(trimmed).unwrap_or((received_at_ms, trimmed));
        self.aprs.packet(aprs::parse_tnc2(packet), at)
    }

    fn counters(&self) -> CodecCounters {
        self.aprs.counters()
    }

    fn rejected(&self) -> Reasons {
        self.aprs.tally.rejected.clone()
    }
}

/// KISS framing (TNC-to-host protocol): FEND-delimited frames with byte stuffing.
pub mod kiss {
    pub const FEND: u8 = 0xc0;
    pub const FESC: u8 = 0xdb;
    pub const TFEND: u8 = 0xdc;
    pub const TFESC: u8 = 0xdd;

    /// A data frame for TNC port 0 carrying `payload`.
    pub fn encode(payload: &[u8]) -> Vec<u8> {
        let mut out = vec![FEND, 0x00];
        for &b in payload {
            match b {
                FEND => out.extend_from_slice(&[FESC, TFEND]),
                FESC => out.extend_from_slice(&[FESC, TFESC]),
                b => out.push(b),
            }
        }
        out.push(FEND);
        out
    }

    /// The unstuffed content between two FENDs; None for a bad escape.
    pub fn unstuff(frame: &[u8]) -> Option<Vec<u8>> {
        let mut out = Vec::with_capacity(frame.len());
        let mut it = frame.iter();
        while let Some(&b) = it.next() {
            match b {
                FEND => {}
                FESC => match it.next() {
                    Some(&TFEND) => out.push(FEND),
                    Some(&TFESC) => out.push(FESC),
                    _ => return None,
                },
                b => out.push(b),
            }
        }
        Some(out)
    }
}

/// Longest KISS frame kept whole; AX.25 frames are at most ~330 bytes even fully stuffed
/// twice over, so a longer run without FEND is noise.
pub const MAX_FRAME_BYTES: usize = 2048;

/// KISS frames from a TNC (serial) or Direwolf (TCP port 8001): one raw record per frame.
pub struct KissCodec {
    partial: Vec<u8>,
    pub decoder: AprsDecoder,
    /// Frames for other TNC ports or KISS commands, not data.
    pub not_data: u64,
}

impl KissCodec {
    pub fn new(payloads: Payloads) -> Self {
        Self {
            partial: Vec::new(),
            decoder: AprsDecoder::new(payloads),
            not_data: 0,
        }
    }

    fn record(&mut self, data: Vec<u8>, received_at_ms: i64, out: &mut Vec<Ingested>) {
        let observations = match kiss::unstuff(&data) {
            // Empty: back-to-back FENDs, which TNCs send as padding.
            Some(body) if body.is_empty() => Vec::new(),
            Some(body) if body[0] & 0x0f == 0 => self
                .decoder
                .packet(aprs::parse_ax25(&body[1..]), received_at_ms),
            Some(_) => {
                self.not_data += 1;
                Vec::new()
            }
            None => self
                .decoder
                .packet(Err(AprsError::BadFrame), received_at_ms),
        };
        out.push(Ingested {
            received_at_ms,
            data,
            observations,
        });
    }
}

impl Codec for KissCodec {
    fn feed(&mut self, bytes: &[u8], received_at_ms: i64, out: &mut Vec<Ingested>) {
        for &b in bytes {
            self.partial.push(b);
            // A frame ends at a FEND that follows content; a leading FEND opens it.
            let closes = b == kiss::FEND && self.partial.len() > 1;
            if closes || self.partial.len() >= MAX_FRAME_BYTES {
                let data = std::mem::take(&mut self.partial);
                self.record(data, received_at_ms, out);
            }
        }
    }

    fn flush(&mut self, received_at_ms: i64, out: &mut Vec<Ingested>) {
        if !self.partial.is_empty() {
            let data = std::mem::take(&mut self.partial);
            self.decoder.tally.records += 1;
            self.decoder.tally.rejected.add("cut_short");
            out.push(Ingested {
                received_at_ms,
                data,
                observations: Vec::new(),
            });
        }
    }

    fn counters(&self) -> CodecCounters {
        self.decoder.counters()
    }

    fn rejected(&self) -> Reasons {
        self.decoder.tally.rejected.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINE: &str = "W3EAX-11>APLIGA,N3KTX-6*,WIDE2,qAR,W3AD-1:/143304h3942.14N/07719.54WO095/012/A=003680 046TxC  36.70C  906.61hPa  8.18V 07S LiteAPRS_test";

    fn fixes(out: &[Ingested]) -> usize {
        fix_times(out).len()
    }

    #[test]
    fn a_digipeated_copy_within_the_window_is_stored_but_not_a_second_fix() {
        let copy = LINE.replace("N3KTX-6*,WIDE2", "K3DO-11*,WIDE2*");
        let mut codec = Tnc2Codec::new(Payloads::only(["W3EAX-11"]));
        let mut out = Vec::new();
        let t = 1_604_759_600_000;
        codec.feed(format!("{LINE}\r\n").as_bytes(), t, &mut out);
        codec.feed(format!("{copy}\r\n").as_bytes(), t + 5_000, &mut out);
        assert_eq!(out.len(), 2, "both packets are kept raw");
        assert_eq!(fixes(&out), 1);
        assert_eq!(codec.decoder.aprs.duplicates, 1);
    }

    fn fix_times(out: &[Ingested]) -> Vec<i64> {
        out.iter()
            .flat_map(|r| &r.observations)
            .filter_map(|o| match o {
                Observation::PayloadFix { fix, .. } => Some(fix.time_ms),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn a_time_of_day_follows_the_sources_clock_across_midnight() {
        // Recorded 14:33:04 and 14:53:04 reports fed 2 s apart at 02:50 UTC: each alone is
        // nearest to a different day; the second follows the first.
        let later = LINE
            .replace("/143304h", "/145304h")
            .replace("/012/", "/013/");
        let mut codec = Tnc2Codec::new(Payloads::only(["W3EAX-11"]));
        let mut out = Vec::new();
        let at = 1_604_803_800_000; // 2020-11-08 02:50:00 UTC
        codec.feed(format!("{LINE}\r\n").as_bytes(), at, &mut out);
        codec.feed(format!("{later}\r\n").as_bytes(), at + 2_000, &mut out);
        let times = fix_times(&out);
        assert_eq!(times, [1_604_845_984_000, 1_604_847_184_000]);
        // An hour later the clock is forgotten: the time is placed nearest to arrival again.
        let next = LINE.replace("/143304h", "/035004h");
        codec.feed(format!("{next}\r\n").as_bytes(), at + 3_600_000, &mut out);
        assert_eq!(fix_times(&out).last(), Some(&(at + 3_604_000)));
    }

    #[test]
    fn stations_that_are_not_payloads_give_no_fix() {
        let mut codec = Tnc2Codec::new(Payloads::only(["W3EAX-10"]));
        let mut out = Vec::new();
        codec.feed(
            format!("# logresp N0CALL unverified\r\n{LINE}\r\n").as_bytes(),
            0,
            &mut out,
        );
        assert_eq!(out.len(), 2);
        assert_eq!(fixes(&out), 0);
        assert_eq!(codec.decoder.aprs.tally.others, 1);
        assert_eq!(codec.decoder.comments, 1);
    }

    #[test]
    fn an_aprs_fi_line_is_dated_by_its_own_zoned_time() {
        let line = format!("2020-11-07 09:33:11 EST: {LINE}\n");
        let mut codec = Tnc2Codec::new(Payloads::all());
        let mut out = Vec::new();
        codec.feed(line.as_bytes(), 0, &mut out);
        let Observation::PayloadFix { source, fix } = &out[0].observations[0] else {
            panic!("{:?}", out[0].observations);
        };
        assert_eq!(source.as_str(), "W3EAX-11");
        // 14:33:04 UTC, the packet's own time, on the day the EST arrival time gives.
        assert_eq!(fix.time_ms, 1_604_759_584_000);
        assert_eq!(
            aprs_fi_prefix(line.as_bytes()).unwrap().0,
            1_604_759_591_000
        );
    }

    #[test]
    fn kiss_frames_split_across_reads_decode_and_keep_every_byte() {
        let p = aprs::parse_tnc2(LINE.as_bytes()).unwrap();
        let mut stream = kiss::encode(&aprs::encode_ax25(&p));
        stream.extend(kiss::encode(b"\xc0\xdbgarbage"));
        let mut codec = KissCodec::new(Payloads::only(["w3eax-11"]));
        let mut out = Vec::new();
        for chunk in stream.chunks(5) {
            codec.feed(chunk, 1_604_759_600_000, &mut out);
        }
        codec.flush(0, &mut out);
        assert_eq!(fixes(&out), 1);
        assert_eq!(codec.decoder.tally.rejected.get("bad_ax25"), 1);
        let all: Vec<u8> = out.iter().flat_map(|r| r.data.clone()).collect();
        assert_eq!(all, stream);
    }
}
