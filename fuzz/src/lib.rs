//! What the fuzz targets share: feeding a codec the way a link does (in pieces) with the
//! checks every link relies on, and MAVLink 2 frames with valid checksums built from the
//! fuzzer's bytes, so the message decoders behind the CRC check are reached too.

use homeward_firmware::mavlink::crc::Crc16;
use homeward_firmware::mavlink::dialect::{Message, Visit};
use homeward_server::decode::range::{MAX_ALT_M, MIN_ALT_M};
use homeward_server::decode::{Codec, Observation};

/// A fixed "now" (2020-11-07), as the import and link tests use.
pub const NOW_MS: i64 = 1_604_760_000_000;

/// Splits off the first byte to choose one of `choices`, the rest being the input: one
/// target covers every format of a parser. None for empty data.
pub fn pick<'a, T: Copy>(data: &'a [u8], choices: &[T]) -> Option<(T, &'a [u8])> {
    let (&first, rest) = data.split_first()?;
    Some((choices[usize::from(first) % choices.len()], rest))
}

/// Feeds `data` to `codec` in pieces whose sizes come from `data`'s first byte, then
/// flushes; checks that every byte is in exactly one raw record and every fix is a
/// position the world has.
pub fn check_codec(codec: &mut dyn Codec, data: &[u8]) {
    let Some((&first, stream)) = data.split_first() else {
        return;
    };
    let piece = 1 + usize::from(first);
    let mut out = Vec::new();
    for chunk in stream.chunks(piece) {
        codec.feed(chunk, NOW_MS, &mut out);
    }
    codec.flush(NOW_MS, &mut out);
    let kept: Vec<u8> = out.iter().flat_map(|r| r.data.iter().copied()).collect();
    assert_eq!(kept, stream, "every byte in exactly one raw record");
    for o in out.iter().flat_map(|r| &r.observations) {
        check_observation(o);
    }
}

/// A fix inside the ranges a position may have.
pub fn check_observation(o: &Observation) {
    if let Some(f) = o.fix() {
        assert!(
            (-90.0..=90.0).contains(&f.lat_deg) && (-180.0..=180.0).contains(&f.lon_deg),
            "{f:?}"
        );
        assert!(
            f.alt_m.is_none_or(|a| (MIN_ALT_M..=MAX_ALT_M).contains(&a)),
            "{f:?}"
        );
        assert!(f.speed_mps.is_none_or(f64::is_finite), "{f:?}");
        assert!(f.course_deg.is_none_or(f64::is_finite), "{f:?}");
    }
}

/// Id, CRC_EXTRA and payload length of every message of the firmware's dialect.
pub fn dialect() -> Vec<(u32, u8, usize)> {
    struct Ids(Vec<(u32, u8, usize)>);
    impl Visit for Ids {
        fn visit<M: Message + Default + core::fmt::Debug + PartialEq>(&mut self) {
            self.0.push((M::ID, M::CRC_EXTRA, M::LEN));
        }
    }
    let mut ids = Ids(Vec::new());
    homeward_firmware::mavlink::msg::visit_all(&mut ids);
    ids.0
}

/// One MAVLink 2 frame (unsigned unless `signed`: then 13 signature bytes follow, taken
/// from the payload bytes' end) with a checksum that passes.
pub fn frame(msgid: u32, crc_extra: u8, payload: &[u8], seq: u8, signed: bool) -> Vec<u8> {
    let len = payload.len().min(255) as u8;
    let mut f = vec![
        0xFD,
        len,
        u8::from(signed),
        0,
        seq,
        255,
        190,
        msgid as u8,
        (msgid >> 8) as u8,
        (msgid >> 16) as u8,
    ];
    f.extend_from_slice(&payload[..usize::from(len)]);
    let mut crc = Crc16::new();
    crc.push_all(&f[1..]);
    crc.push(crc_extra);
    f.extend_from_slice(&crc.value().to_le_bytes());
    if signed {
        f.extend((0..13).map(|i| payload.get(i).copied().unwrap_or(0)));
    }
    f
}

/// A byte stream from the fuzzer's bytes: runs of raw bytes, and frames of the dialect's
/// messages with valid checksums, payloads of any length up to and past the declared one.
pub fn mavlink_stream(data: &[u8]) -> Vec<u8> {
    let ids = dialect();
    let mut out = Vec::new();
    let mut rest = data;
    let mut seq = 0u8;
    while let Some((&tag, tail)) = rest.split_first() {
        let n = usize::from(tag >> 2).min(tail.len());
        let (body, next) = tail.split_at(n);
        if tag & 1 == 0 {
            out.extend_from_slice(body);
        } else if let Some((&pick, payload)) = body.split_first() {
            let (id, extra, _len) = ids[usize::from(pick) % ids.len()];
            out.extend(frame(id, extra, payload, seq, tag & 2 != 0));
            seq = seq.wrapping_add(1);
        }
        rest = next;
    }
    out
}
