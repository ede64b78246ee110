//! MAVLink 2 framing: encode a payload into a frame, and a byte-at-a-time parser that checks the CRC.

use super::crc::Crc16;
use super::dialect::Message;
use super::sha256;

/// First byte of every MAVLink 2 frame.
pub const STX_V2: u8 = 0xFD;
/// Header (without STX) length: len, incompat, compat, seq, sysid, compid, msgid[3].
const HEADER_LEN: usize = 9;
/// Largest payload we ever send or accept (STATUSTEXT: 54 B). Longer frames are skipped whole.
pub const MAX_PAYLOAD: usize = 56;
/// Largest frame we ever build: STX + header + payload + CRC.
pub const MAX_FRAME: usize = 1 + HEADER_LEN + MAX_PAYLOAD + 2;
/// Incompatibility flag: the frame carries a 13-byte signature after the CRC.
pub const INCOMPAT_SIGNED: u8 = 0x01;
/// Signature block: link id (1), timestamp (6, 10 µs since 2015-01-01 UTC), signature (6).
pub const SIGNATURE_LEN: usize = 13;
/// Largest signed frame.
pub const MAX_SIGNED_FRAME: usize = MAX_FRAME + SIGNATURE_LEN;

/// Builds outgoing frames with our system/component id and a running sequence number.
#[derive(Debug)]
pub struct FrameWriter {
    pub sysid: u8,
    pub compid: u8,
    seq: u8,
}

impl FrameWriter {
    pub const fn new(sysid: u8, compid: u8) -> Self {
        FrameWriter {
            sysid,
            compid,
            seq: 0,
        }
    }

    /// Encodes `msg` into `out` and returns the frame length. Trailing zero payload bytes are
    /// dropped as MAVLink 2 requires (keeping at least one byte).
    pub fn write<M: Message>(&mut self, msg: &M, out: &mut [u8; MAX_FRAME]) -> usize {
        self.frame(msg, 0, out)
    }

    /// Encodes and signs `msg` (MAVLink 2 signing: the first 48 bits of SHA-256 over key,
    /// frame, link id and timestamp). `timestamp` is in 10 µs units since 2015-01-01 UTC and
    /// must grow with every frame of the link.
    pub fn write_signed<M: Message>(
        &mut self,
        msg: &M,
        key: &[u8; 32],
        link_id: u8,
        timestamp: u64,
        out: &mut [u8; MAX_SIGNED_FRAME],
    ) -> usize {
        let n = self.frame(msg, INCOMPAT_SIGNED, out);
        sign(key, link_id, timestamp, n, out)
    }

    /// The message's own part of a frame: its payload, encoded in place; `seal` does the rest
    /// (one copy of it, not one per message type: the AVR's flash).
    fn frame<M: Message>(&mut self, msg: &M, incompat: u8, out: &mut [u8]) -> usize {
        msg.encode(&mut out[10..10 + M::LEN]);
        self.seal(M::ID, M::CRC_EXTRA, M::LEN as u8, incompat, out)
    }

    /// Header, trimmed payload length and CRC around the `len` payload bytes at `out[10..]`.
    /// (At most 18 bytes of arguments: on the ATmega2560 the AVR back end reads arguments
    /// passed on the stack at the wrong offset, see firmware/README.md.)
    #[inline(never)]
    fn seal(&mut self, id: u32, crc_extra: u8, len: u8, incompat: u8, out: &mut [u8]) -> usize {
        let mut len = len as usize;
        while len > 1 && out[9 + len] == 0 {
            len -= 1;
        }
        out[0] = STX_V2;
        out[1] = len as u8;
        out[2] = incompat;
        out[3] = 0; // compat flags
        out[4] = self.seq;
        out[5] = self.sysid;
        out[6] = self.compid;
        out[7..10].copy_from_slice(&id.to_le_bytes()[..3]);
        let mut crc = Crc16::new();
        crc.push_all(&out[1..10 + len]);
        crc.push(crc_extra);
        out[10 + len..12 + len].copy_from_slice(&crc.value().to_le_bytes());
        self.seq = self.seq.wrapping_add(1);
        12 + len
    }
}

/// Appends the signature to the `n`-byte frame in `out` (link id, timestamp, the first 48 bits
/// of SHA-256 over key, frame, link id and timestamp) and returns the signed length; one copy,
/// not one per message type.
#[inline(never)]
fn sign(
    key: &[u8; 32],
    link_id: u8,
    timestamp: u64,
    n: usize,
    out: &mut [u8; MAX_SIGNED_FRAME],
) -> usize {
    out[n] = link_id;
    out[n + 1..n + 7].copy_from_slice(&timestamp.to_le_bytes()[..6]);
    let mut h = sha256::Sha256::new();
    let signed = |i: usize| if i < 32 { key[i] } else { out[i - 32] };
    while !h.run(32 + n + 7, signed, 64) {}
    let sig: [u8; 6] = h.digest();
    out[n + 7..n + SIGNATURE_LEN].copy_from_slice(&sig);
    n + SIGNATURE_LEN
}

/// A received frame whose CRC checked out; `payload` is zero-extended past `len`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RxFrame {
    pub msgid: u32,
    pub sysid: u8,
    pub compid: u8,
    pub seq: u8,
    pub len: u8,
    pub incompat: u8,
    pub compat: u8,
    pub payload: [u8; MAX_PAYLOAD],
    /// The frame's CRC as received (part of what a signature covers).
    pub crc: u16,
    /// The signature block when `signed()`, else zeros.
    pub signature: [u8; SIGNATURE_LEN],
}

impl RxFrame {
    /// An all-zero frame (a placeholder for statics).
    pub const EMPTY: RxFrame = RxFrame {
        msgid: 0,
        sysid: 0,
        compid: 0,
        seq: 0,
        len: 0,
        incompat: 0,
        compat: 0,
        payload: [0; MAX_PAYLOAD],
        crc: 0,
        signature: [0; SIGNATURE_LEN],
    };

    pub fn signed(&self) -> bool {
        self.incompat & INCOMPAT_SIGNED != 0
    }

    /// Length of what a signature covers after the key: STX, header, payload, CRC, link id
    /// and timestamp.
    pub fn signed_len(&self) -> usize {
        19 + self.len as usize
    }

    /// Byte `i` of what a signature covers after the key, as it was on the wire.
    pub fn signed_byte(&self, i: usize) -> u8 {
        let len = self.len as usize;
        match i {
            0 => STX_V2,
            1 => self.len,
            2 => self.incompat,
            3 => self.compat,
            4 => self.seq,
            5 => self.sysid,
            6 => self.compid,
            7..=9 => (self.msgid >> (8 * (i - 7))) as u8,
            _ if i < 10 + len => self.payload[i - 10],
            _ if i < 12 + len => (self.crc >> (8 * (i - 10 - len))) as u8,
            _ => self.signature[i - 12 - len],
        }
    }

    /// Decodes the payload as `M` when the id matches.
    pub fn decode<M: Message>(&self) -> Option<M> {
        if self.msgid == M::ID {
            Some(M::decode(&self.payload[..M::LEN]))
        } else {
            None
        }
    }
}

/// Why a frame was thrown away (each is counted by the link's error counters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drop {
    /// CRC mismatch: corrupted on the wire.
    BadCrc,
    /// A message id outside our dialect subset (its CRC cannot be checked without CRC_EXTRA).
    Unknown,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    Idle,
    Header,
    Payload,
    Crc1,
    Crc2,
    Signature,
}

/// Byte-wise MAVLink 2 parser. MAVLink 1 frames (0xFE) are ignored like line noise.
#[derive(Debug)]
pub struct FrameParser {
    state: State,
    header: [u8; HEADER_LEN],
    idx: usize,
    payload: [u8; MAX_PAYLOAD],
    crc: Crc16,
    crc_lo: u8,
    crc_rx: u16,
    signature: [u8; SIGNATURE_LEN],
    pending: Option<Result<(), Drop>>,
}

impl Default for FrameParser {
    fn default() -> Self {
        Self::new()
    }
}

impl FrameParser {
    pub const fn new() -> Self {
        FrameParser {
            state: State::Idle,
            header: [0; HEADER_LEN],
            idx: 0,
            payload: [0; MAX_PAYLOAD],
            crc: Crc16::new(),
            crc_lo: 0,
            crc_rx: 0,
            signature: [0; SIGNATURE_LEN],
            pending: None,
        }
    }

    fn len(&self) -> usize {
        self.header[0] as usize
    }

    fn msgid(&self) -> u32 {
        self.header[6] as u32 | (self.header[7] as u32) << 8 | (self.header[8] as u32) << 16
    }

    /// Feeds one byte. `crc_extra` maps a message id to its CRC_EXTRA (None: not in our subset).
    /// Returns a checked frame, or the reason one was dropped, when a frame ends on this byte.
    pub fn push(
        &mut self,
        byte: u8,
        crc_extra: impl Fn(u32) -> Option<u8>,
    ) -> Option<Result<RxFrame, Drop>> {
        match self.state {
            State::Idle => {
                if byte == STX_V2 {
                    self.state = State::Header;
                    self.idx = 0;
                    self.crc = Crc16::new();
                }
            }
            State::Header => {
                self.header[self.idx] = byte;
                self.crc.push(byte);
                self.idx += 1;
                if self.idx == HEADER_LEN {
                    self.idx = 0;
                    self.payload = [0; MAX_PAYLOAD];
                    self.state = if self.len() == 0 {
                        State::Crc1
                    } else {
                        State::Payload
                    };
                }
            }
            State::Payload => {
                if self.idx < MAX_PAYLOAD {
                    self.payload[self.idx] = byte;
                }
                self.crc.push(byte);
                self.idx += 1;
                if self.idx == self.len() {
                    self.state = State::Crc1;
                }
            }
            State::Crc1 => {
                self.crc_lo = byte;
                self.state = State::Crc2;
            }
            State::Crc2 => {
                let got = self.crc_lo as u16 | (byte as u16) << 8;
                self.crc_rx = got;
                self.signature = [0; SIGNATURE_LEN];
                let verdict = match crc_extra(self.msgid()) {
                    Some(_) if self.len() > MAX_PAYLOAD => Err(Drop::Unknown),
                    Some(extra) => {
                        let mut c = self.crc;
                        c.push(extra);
                        if c.value() == got {
                            Ok(())
                        } else {
                            Err(Drop::BadCrc)
                        }
                    }
                    None => Err(Drop::Unknown),
                };
                if self.header[1] & INCOMPAT_SIGNED != 0 {
                    // Deliver after the signature so its bytes are not mistaken for a new frame.
                    self.pending = Some(verdict);
                    self.idx = 0;
                    self.state = State::Signature;
                    return None;
                }
                self.state = State::Idle;
                return Some(self.finish(verdict));
            }
            State::Signature => {
                self.signature[self.idx] = byte;
                self.idx += 1;
                if self.idx == SIGNATURE_LEN {
                    self.state = State::Idle;
                    let verdict = self.pending.take().unwrap_or(Err(Drop::Unknown));
                    return Some(self.finish(verdict));
                }
            }
        }
        None
    }

    fn finish(&self, verdict: Result<(), Drop>) -> Result<RxFrame, Drop> {
        verdict.map(|()| RxFrame {
            msgid: self.msgid(),
            sysid: self.header[4],
            compid: self.header[5],
            seq: self.header[3],
            len: self.header[0],
            incompat: self.header[1],
            compat: self.header[2],
            payload: self.payload,
            crc: self.crc_rx,
            signature: self.signature,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::dialect::Field;
    use super::super::msg::{crc_extra, CommandLong, Heartbeat, MissionCount};
    use super::*;

    fn parse_all(bytes: &[u8]) -> (usize, usize, usize) {
        let mut p = FrameParser::new();
        let (mut ok, mut bad, mut unknown) = (0, 0, 0);
        for &b in bytes {
            match p.push(b, crc_extra) {
                Some(Ok(_)) => ok += 1,
                Some(Err(Drop::BadCrc)) => bad += 1,
                Some(Err(Drop::Unknown)) => unknown += 1,
                None => {}
            }
        }
        (ok, bad, unknown)
    }

    #[test]
    fn heartbeat_frame_has_the_mavlink2_layout_with_trailing_zeros_trimmed() {
        let hb = Heartbeat {
            mav_type: 28,
            system_status: 3,
            mavlink_version: 3,
            ..Default::default()
        };
        let mut w = FrameWriter::new(1, 1);
        let mut out = [0u8; MAX_FRAME];
        let n = w.write(&hb, &mut out);
        assert_eq!(n, 12 + 9);
        assert_eq!(&out[..10], &[0xFD, 9, 0, 0, 0, 1, 1, 0, 0, 0]);
        assert_eq!(out[10 + 4], 28);
        // A payload ending in zeros is shortened: COMMAND_LONG with only param1 set.
        let cmd = CommandLong {
            param: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ..Default::default()
        };
        let n = w.write(&cmd, &mut out);
        assert_eq!(out[1], 4);
        assert_eq!(out[4], 1, "sequence number increments");
        assert_eq!(n, 12 + 4);
    }

    #[test]
    fn parser_returns_what_the_writer_wrote_including_truncated_payloads() {
        let mut w = FrameWriter::new(255, 190);
        let mut out = [0u8; MAX_FRAME];
        let n = w.write(
            &MissionCount {
                count: 3,
                target_system: 1,
                target_component: 1,
                mission_type: 0,
            },
            &mut out,
        );
        let mut p = FrameParser::new();
        let mut got = None;
        for &b in &out[..n] {
            if let Some(r) = p.push(b, crc_extra) {
                got = Some(r);
            }
        }
        let frame = got.expect("one frame").expect("valid CRC");
        assert_eq!((frame.sysid, frame.compid), (255, 190));
        let mc: MissionCount = frame.decode().expect("MISSION_COUNT");
        assert_eq!((mc.count, mc.target_system, mc.mission_type), (3, 1, 0));
    }

    #[test]
    fn a_flipped_bit_is_dropped_as_a_bad_crc_and_the_next_frame_still_parses() {
        let mut w = FrameWriter::new(255, 190);
        let mut a = [0u8; MAX_FRAME];
        let mut b = [0u8; MAX_FRAME];
        let na = w.write(&Heartbeat::default(), &mut a);
        let nb = w.write(&Heartbeat::default(), &mut b);
        a[11] ^= 0x10;
        let mut stream = [0u8; 2 * MAX_FRAME];
        stream[..na].copy_from_slice(&a[..na]);
        stream[na..na + nb].copy_from_slice(&b[..nb]);
        assert_eq!(parse_all(&stream[..na + nb]), (1, 1, 0));
    }

    #[test]
    fn a_signed_frame_is_checked_and_its_signature_skipped() {
        let mut w = FrameWriter::new(255, 190);
        let mut a = [0u8; MAX_FRAME];
        let na = w.write(&Heartbeat::default(), &mut a);
        // Set the signed flag and recompute the CRC over the changed header.
        a[2] = INCOMPAT_SIGNED;
        let mut c = Crc16::new();
        c.push_all(&a[1..na - 2]);
        c.push(Heartbeat::CRC_EXTRA);
        a[na - 2] = c.value() as u8;
        a[na - 1] = (c.value() >> 8) as u8;
        let mut stream = [0u8; MAX_FRAME + 13];
        stream[..na].copy_from_slice(&a[..na]);
        stream[na..na + 13].fill(0xFD); // signature bytes that look like STX must not start frames
        assert_eq!(parse_all(&stream[..na + 13]), (1, 0, 0));
    }

    /// ATTITUDE (#30): a common.xml message outside our dialect.
    #[derive(Default)]
    struct Attitude;
    impl Message for Attitude {
        const ID: u32 = 30;
        const NAME: &'static str = "ATTITUDE";
        const FIELDS: &'static [&'static [Field]] = &[];
        const EXTENSIONS: &'static [&'static [Field]] = &[];
        const CRC_EXTRA: u8 = 39;
        const LEN: usize = 1;
        fn encode(&self, b: &mut [u8]) {
            b[0] = 7;
        }
        fn decode(_: &[u8]) -> Self {
            Attitude
        }
    }

    #[test]
    fn messages_outside_the_dialect_are_counted_as_unknown() {
        let mut w = FrameWriter::new(1, 1);
        let mut a = [0u8; MAX_FRAME];
        let n = w.write(&Attitude, &mut a);
        assert_eq!(parse_all(&a[..n]), (0, 0, 1));
    }
}
