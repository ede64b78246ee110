//! EEPROM layout and records. Every record carries a magic, a version and a CRC-16, so a
//! blank, corrupted or older-layout EEPROM is detected and ignored rather than flown.
//!
//! Missions use two slots (double buffer). An upload is written into the slot that is *not*
//! active, item by item; its header (with a generation number one above the active one and the
//! CRC over header and items) is written last. A power loss at any point before that leaves
//! the previous mission the newest valid one. At boot the valid slot with the newer generation
//! wins.
//!
//! | bytes          | record |
//! |----------------|--------|
//! | 0x000..0x0C0   | parameters: magic, version, count, f32 × count, CRC (room for 46) |
//! | 0x0C0..0x0D1   | home point: magic, version, lat, lon, alt, CRC |
//! | 0x0E0..0x0E5   | flight phase: magic, version, phase, CRC (resumed after a reset) |
//! | 0x100..0x500   | mission slot A: header (8 B) + items (12 B each) |
//! | 0x500..0x900   | mission slot B |
//! | 0x900..0x925   | signing key: magic, version, key (32 B), CRC |
//! | 0x930..0x94D   | signing timestamp ceiling, two slots: magic, version, u64, CRC |

use crate::geo::GeoPoint;
use crate::guidance::Waypoint;
use crate::mavlink::crc::Crc16;
use crate::params::{Params, COUNT};
use crate::phase::Phase;

/// Byte access to a 4 KiB EEPROM (the AVR's, or a RAM image on the host).
pub trait Eeprom {
    fn read(&mut self, addr: u16) -> u8;
    fn write(&mut self, addr: u16, value: u8);
}

/// A RAM-backed EEPROM image for tests and the simulator; erased bytes read 0xFF.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RamEeprom(pub [u8; 4096]);

impl Default for RamEeprom {
    fn default() -> Self {
        RamEeprom([0xFF; 4096])
    }
}

impl Eeprom for RamEeprom {
    fn read(&mut self, addr: u16) -> u8 {
        self.0[addr as usize % 4096]
    }
    fn write(&mut self, addr: u16, value: u8) {
        self.0[addr as usize % 4096] = value;
    }
}

const PARAMS_ADDR: u16 = 0x000;
const HOME_ADDR: u16 = 0x0C0;
const PHASE_ADDR: u16 = 0x0E0;
/// Most parameters the record has room for.
const PARAMS_MAX: usize = (HOME_ADDR - PARAMS_ADDR - 6) as usize / 4;
const _: () = assert!(
    COUNT <= PARAMS_MAX,
    "parameter table outgrew its EEPROM record"
);
const SLOT_ADDR: [u16; 2] = [0x100, 0x500];
const KEY_ADDR: u16 = 0x900;
const SIGN_TS_ADDR: [u16; 2] = [0x930, 0x940];
const SLOT_HEADER: u16 = 8;
const ITEM_LEN: u16 = 12;

/// Waypoints one mission may hold (RAM: 12 B each in the active route).
pub const MAX_WAYPOINTS: usize = 48;

const PARAMS_MAGIC: u16 = 0x5048; // "HP"
const HOME_MAGIC: u16 = 0x4848; // "HH"
const PHASE_MAGIC: u16 = 0x4650; // "PF"
const MISSION_MAGIC: u16 = 0x4D48; // "HM"
const KEY_MAGIC: u16 = 0x4B48; // "HK"
const SIGN_TS_MAGIC: u16 = 0x5448; // "HT"
/// Bump when a record layout changes: older images are then ignored.
const LAYOUT_VERSION: u8 = 1;

fn read_bytes<E: Eeprom>(e: &mut E, addr: u16, out: &mut [u8]) {
    for (i, b) in out.iter_mut().enumerate() {
        *b = e.read(addr + i as u16);
    }
}

fn write_bytes<E: Eeprom>(e: &mut E, addr: u16, bytes: &[u8]) {
    for (i, &b) in bytes.iter().enumerate() {
        e.write(addr + i as u16, b);
    }
}

fn crc_range<E: Eeprom>(e: &mut E, addr: u16, len: u16) -> u16 {
    let mut c = Crc16::new();
    for i in 0..len {
        c.push(e.read(addr + i));
    }
    c.value()
}

fn read_u16<E: Eeprom>(e: &mut E, addr: u16) -> u16 {
    e.read(addr) as u16 | (e.read(addr + 1) as u16) << 8
}

fn write_u16<E: Eeprom>(e: &mut E, addr: u16, v: u16) {
    write_bytes(e, addr, &v.to_le_bytes());
}

/// Loads the parameters, or None if the record is missing or corrupt. A record written by a
/// firmware with fewer parameters (new ones are only ever appended to the table) keeps its
/// values and the newer parameters start at their defaults; surplus stored values are ignored.
pub fn load_params<E: Eeprom>(e: &mut E) -> Option<Params> {
    let stored = e.read(PARAMS_ADDR + 3) as usize;
    if read_u16(e, PARAMS_ADDR) != PARAMS_MAGIC
        || e.read(PARAMS_ADDR + 2) != LAYOUT_VERSION
        || stored > PARAMS_MAX
    {
        return None;
    }
    let body = 4 + 4 * stored as u16;
    if crc_range(e, PARAMS_ADDR, body) != read_u16(e, PARAMS_ADDR + body) {
        return None;
    }
    let mut values = *Params::defaults().values();
    for (i, v) in values.iter_mut().enumerate().take(stored) {
        let mut b = [0u8; 4];
        read_bytes(e, PARAMS_ADDR + 4 + 4 * i as u16, &mut b);
        *v = f32::from_le_bytes(b);
    }
    Some(Params::from_values(&values))
}

/// Stores all parameters (unchanged bytes are not rewritten by the AVR driver).
pub fn save_params<E: Eeprom>(e: &mut E, p: &Params) {
    write_u16(e, PARAMS_ADDR, PARAMS_MAGIC);
    e.write(PARAMS_ADDR + 2, LAYOUT_VERSION);
    e.write(PARAMS_ADDR + 3, COUNT as u8);
    for (i, v) in p.values().iter().enumerate() {
        write_bytes(e, PARAMS_ADDR + 4 + 4 * i as u16, &v.to_le_bytes());
    }
    let body = 4 + 4 * COUNT as u16;
    let crc = crc_range(e, PARAMS_ADDR, body);
    write_u16(e, PARAMS_ADDR + body, crc);
}

/// The stored home (landing ground / fallback target), if valid.
pub fn load_home<E: Eeprom>(e: &mut E) -> Option<Waypoint> {
    if read_u16(e, HOME_ADDR) != HOME_MAGIC
        || e.read(HOME_ADDR + 2) != LAYOUT_VERSION
        || crc_range(e, HOME_ADDR, 3 + ITEM_LEN) != read_u16(e, HOME_ADDR + 3 + ITEM_LEN)
    {
        return None;
    }
    Some(read_item(e, HOME_ADDR + 3))
}

pub fn save_home<E: Eeprom>(e: &mut E, home: &Waypoint) {
    e.write(HOME_ADDR, 0); // invalid while being rewritten
    write_item(e, HOME_ADDR + 3, home);
    e.write(HOME_ADDR + 2, LAYOUT_VERSION);
    write_u16(e, HOME_ADDR, HOME_MAGIC);
    let crc = crc_range(e, HOME_ADDR, 3 + ITEM_LEN);
    write_u16(e, HOME_ADDR + 3 + ITEM_LEN, crc);
}

/// The flight phase stored at the last transition, if the record is valid.
pub fn load_phase<E: Eeprom>(e: &mut E) -> Option<Phase> {
    if read_u16(e, PHASE_ADDR) != PHASE_MAGIC
        || e.read(PHASE_ADDR + 2) != LAYOUT_VERSION
        || crc_range(e, PHASE_ADDR, 4) != read_u16(e, PHASE_ADDR + 4)
    {
        return None;
    }
    Phase::from_u8(e.read(PHASE_ADDR + 3))
}

/// Stores the flight phase (one changed byte and the CRC: about 10 ms on the AVR).
pub fn save_phase<E: Eeprom>(e: &mut E, phase: Phase) {
    write_u16(e, PHASE_ADDR, PHASE_MAGIC);
    e.write(PHASE_ADDR + 2, LAYOUT_VERSION);
    e.write(PHASE_ADDR + 3, phase as u8);
    let crc = crc_range(e, PHASE_ADDR, 4);
    write_u16(e, PHASE_ADDR + 4, crc);
}

/// Reads a record of `body.len()` bytes framed by magic, version and CRC; false if invalid.
fn load_record<E: Eeprom>(e: &mut E, addr: u16, magic: u16, body: &mut [u8]) -> bool {
    let n = body.len() as u16;
    if read_u16(e, addr) != magic
        || e.read(addr + 2) != LAYOUT_VERSION
        || crc_range(e, addr, 3 + n) != read_u16(e, addr + 3 + n)
    {
        return false;
    }
    read_bytes(e, addr + 3, body);
    true
}

/// Writes a record (a write torn by a power loss fails the CRC and reads as absent).
fn save_record<E: Eeprom>(e: &mut E, addr: u16, magic: u16, body: &[u8]) {
    let n = body.len() as u16;
    write_bytes(e, addr + 3, body);
    e.write(addr + 2, LAYOUT_VERSION);
    write_u16(e, addr, magic);
    let crc = crc_range(e, addr, 3 + n);
    write_u16(e, addr + 3 + n, crc);
}

/// The MAVLink signing key set at the bench, if one is stored and intact.
pub fn load_signing_key<E: Eeprom>(e: &mut E) -> Option<[u8; 32]> {
    let mut key = [0u8; 32];
    load_record(e, KEY_ADDR, KEY_MAGIC, &mut key).then_some(key)
}

pub fn save_signing_key<E: Eeprom>(e: &mut E, key: &[u8; 32]) {
    save_record(e, KEY_ADDR, KEY_MAGIC, key);
}

fn load_timestamp_slot<E: Eeprom>(e: &mut E, slot: usize) -> Option<u64> {
    let mut b = [0u8; 8];
    load_record(e, SIGN_TS_ADDR[slot], SIGN_TS_MAGIC, &mut b).then(|| u64::from_le_bytes(b))
}

/// The signing timestamp no frame accepted after a reset may reach back to (0 when none is
/// stored): the newer of two slots, so a write torn by a power loss keeps the older value.
pub fn load_signing_timestamp<E: Eeprom>(e: &mut E) -> u64 {
    let a = load_timestamp_slot(e, 0).unwrap_or(0);
    a.max(load_timestamp_slot(e, 1).unwrap_or(0))
}

/// Stores the signing timestamp into the slot holding the older value.
pub fn save_signing_timestamp<E: Eeprom>(e: &mut E, ts: u64) {
    let a = load_timestamp_slot(e, 0);
    let b = load_timestamp_slot(e, 1);
    let slot = match (a, b) {
        (Some(a), Some(b)) => usize::from(a > b),
        (Some(_), None) => 1,
        _ => 0,
    };
    save_record(e, SIGN_TS_ADDR[slot], SIGN_TS_MAGIC, &ts.to_le_bytes());
}

fn read_item<E: Eeprom>(e: &mut E, addr: u16) -> Waypoint {
    let mut b = [0u8; 12];
    read_bytes(e, addr, &mut b);
    Waypoint {
        pos: GeoPoint::new(
            i32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            i32::from_le_bytes([b[4], b[5], b[6], b[7]]),
        ),
        alt_m: f32::from_le_bytes([b[8], b[9], b[10], b[11]]),
    }
}

fn write_item<E: Eeprom>(e: &mut E, addr: u16, w: &Waypoint) {
    let mut b = [0u8; 12];
    b[0..4].copy_from_slice(&w.pos.lat_deg_e7.to_le_bytes());
    b[4..8].copy_from_slice(&w.pos.lon_deg_e7.to_le_bytes());
    b[8..12].copy_from_slice(&w.alt_m.to_le_bytes());
    write_bytes(e, addr, &b);
}

/// A mission in RAM: the route guidance flies.
#[derive(Clone, Debug, PartialEq)]
pub struct Mission {
    items: [Waypoint; MAX_WAYPOINTS],
    len: usize,
    /// Generation of the slot it came from (newer uploads have higher numbers).
    pub generation: u16,
    /// Slot it was loaded from, if any.
    pub slot: Option<u8>,
}

impl Default for Mission {
    fn default() -> Self {
        Self::empty()
    }
}

impl Mission {
    pub const fn empty() -> Self {
        Mission {
            items: [Waypoint {
                pos: GeoPoint::new(0, 0),
                alt_m: 0.0,
            }; MAX_WAYPOINTS],
            len: 0,
            generation: 0,
            slot: None,
        }
    }

    pub fn items(&self) -> &[Waypoint] {
        &self.items[..self.len]
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// Slot header: magic u16, version u8, count u8, generation u16, CRC u16 (over the first six
/// header bytes and all items).
fn slot_valid<E: Eeprom>(e: &mut E, slot: usize) -> Option<(u16, usize)> {
    let a = SLOT_ADDR[slot];
    if read_u16(e, a) != MISSION_MAGIC || e.read(a + 2) != LAYOUT_VERSION {
        return None;
    }
    let count = e.read(a + 3) as usize;
    if count > MAX_WAYPOINTS {
        return None;
    }
    let mut c = Crc16::new();
    for i in 0..6 {
        c.push(e.read(a + i));
    }
    for i in 0..count as u16 * ITEM_LEN {
        c.push(e.read(a + SLOT_HEADER + i));
    }
    (c.value() == read_u16(e, a + 6)).then(|| (read_u16(e, a + 4), count))
}

/// True when generation `a` is newer than `b` (serial-number arithmetic, so it wraps).
fn newer(a: u16, b: u16) -> bool {
    a != b && a.wrapping_sub(b) < 0x8000
}

/// Loads the newest valid mission; an empty mission if neither slot is valid.
pub fn load_mission<E: Eeprom>(e: &mut E) -> Mission {
    let mut best: Option<(usize, u16, usize)> = None;
    for slot in 0..2 {
        if let Some((g, n)) = slot_valid(e, slot) {
            if best.is_none_or(|(_, bg, _)| newer(g, bg)) {
                best = Some((slot, g, n));
            }
        }
    }
    let mut m = Mission::empty();
    if let Some((slot, g, n)) = best {
        for i in 0..n {
            m.items[i] = read_item(e, SLOT_ADDR[slot] + SLOT_HEADER + i as u16 * ITEM_LEN);
        }
        m.len = n;
        m.generation = g;
        m.slot = Some(slot as u8);
    }
    m
}

/// An upload in progress into the inactive slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MissionWriter {
    slot: usize,
    count: usize,
    generation: u16,
}

impl MissionWriter {
    /// Starts writing `count` items beside `active`; invalidates the target slot first so a
    /// half-written upload can never look like an older complete mission.
    pub fn begin<E: Eeprom>(e: &mut E, active: &Mission, count: usize) -> Option<Self> {
        if count > MAX_WAYPOINTS {
            return None;
        }
        let slot = match active.slot {
            Some(s) => 1 - s as usize,
            None => 0,
        };
        write_u16(e, SLOT_ADDR[slot], 0);
        Some(MissionWriter {
            slot,
            count,
            generation: active.generation.wrapping_add(1),
        })
    }

    pub fn count(&self) -> usize {
        self.count
    }

    pub fn write_item<E: Eeprom>(&self, e: &mut E, seq: usize, w: &Waypoint) {
        if seq < self.count {
            write_item(
                e,
                SLOT_ADDR[self.slot] + SLOT_HEADER + seq as u16 * ITEM_LEN,
                w,
            );
        }
    }

    /// Writes the header last: from here on the new mission is the valid, newest one.
    pub fn commit<E: Eeprom>(self, e: &mut E) -> Mission {
        let a = SLOT_ADDR[self.slot];
        e.write(a + 2, LAYOUT_VERSION);
        e.write(a + 3, self.count as u8);
        write_u16(e, a + 4, self.generation);
        write_u16(e, a, MISSION_MAGIC);
        let mut c = Crc16::new();
        for i in 0..6 {
            c.push(e.read(a + i));
        }
        for i in 0..self.count as u16 * ITEM_LEN {
            c.push(e.read(a + SLOT_HEADER + i));
        }
        write_u16(e, a + 6, c.value());
        load_mission(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Param;

    fn wp(i: i32) -> Waypoint {
        Waypoint {
            pos: GeoPoint::new(361_000_000 + i, -970_000_000 - i),
            alt_m: 3000.0 - 100.0 * i as f32,
        }
    }

    fn upload<E: Eeprom>(e: &mut E, active: &Mission, n: i32) -> Mission {
        let w = MissionWriter::begin(e, active, n as usize).unwrap();
        for i in 0..n {
            w.write_item(e, i as usize, &wp(i));
        }
        w.commit(e)
    }

    /// Counts writes and stops applying them after a budget: a power cut mid-write.
    struct CutAfter {
        inner: RamEeprom,
        budget: usize,
    }
    impl Eeprom for CutAfter {
        fn read(&mut self, a: u16) -> u8 {
            self.inner.read(a)
        }
        fn write(&mut self, a: u16, v: u8) {
            if self.budget > 0 {
                self.budget -= 1;
                self.inner.write(a, v);
            }
        }
    }

    #[test]
    fn a_blank_eeprom_has_no_mission_no_home_and_no_params() {
        let mut e = RamEeprom::default();
        assert!(load_mission(&mut e).is_empty());
        assert_eq!(load_home(&mut e), None);
        assert_eq!(load_params(&mut e), None);
    }

    #[test]
    fn params_and_home_survive_a_reboot() {
        let mut e = RamEeprom::default();
        let mut p = Params::defaults();
        p.set(Param::SteerKp, 0.3).unwrap();
        save_params(&mut e, &p);
        save_home(&mut e, &wp(7));
        assert_eq!(load_params(&mut e), Some(p));
        assert_eq!(load_home(&mut e), Some(wp(7)));
    }

    #[test]
    fn params_saved_by_a_firmware_with_fewer_parameters_keep_their_values() {
        let mut e = RamEeprom::default();
        let mut p = Params::defaults();
        p.set(Param::SteerKp, 0.3).unwrap();
        p.set(Param::TurnDps, 20.0).unwrap(); // the last parameter
        save_params(&mut e, &p);
        // Rewrite the record as a firmware without the last parameter would have left it.
        let older = COUNT as u16 - 1;
        e.0[3] = older as u8;
        let crc = crc_range(&mut e, PARAMS_ADDR, 4 + 4 * older);
        write_u16(&mut e, PARAMS_ADDR + 4 + 4 * older, crc);
        let loaded = load_params(&mut e).expect("valid older record");
        assert_eq!(loaded.get(Param::SteerKp), 0.3, "stored value kept");
        assert_eq!(
            loaded.get(Param::TurnDps),
            9.0,
            "unknown to the old record: default"
        );
    }

    #[test]
    fn the_flight_phase_survives_a_reboot_and_a_corrupt_record_is_ignored() {
        let mut e = RamEeprom::default();
        assert_eq!(load_phase(&mut e), None);
        save_phase(&mut e, Phase::FreeFall);
        assert_eq!(load_phase(&mut e), Some(Phase::FreeFall));
        e.0[PHASE_ADDR as usize + 3] = Phase::Deploy as u8;
        assert_eq!(load_phase(&mut e), None, "CRC no longer matches");
    }

    #[test]
    fn a_corrupted_params_record_falls_back_to_defaults() {
        let mut e = RamEeprom::default();
        save_params(&mut e, &Params::defaults());
        e.0[10] ^= 0x01;
        assert_eq!(load_params(&mut e), None);
    }

    #[test]
    fn the_newest_complete_upload_wins_and_alternates_slots() {
        let mut e = RamEeprom::default();
        let m1 = upload(&mut e, &Mission::empty(), 3);
        assert_eq!((m1.len(), m1.slot), (3, Some(0)));
        let m2 = upload(&mut e, &m1, 5);
        assert_eq!(
            (m2.len(), m2.slot, m2.generation),
            (5, Some(1), m1.generation + 1)
        );
        assert_eq!(load_mission(&mut e), m2);
        assert_eq!(m2.items()[4], wp(4));
    }

    #[test]
    fn power_loss_at_any_byte_of_an_upload_keeps_the_previous_mission() {
        let mut base = RamEeprom::default();
        let m1 = upload(&mut base, &Mission::empty(), 4);
        // Bytes an upload of 6 items writes: invalidate (2) + items (72) + header (8).
        for budget in 0..82 {
            let mut e = CutAfter {
                inner: base.clone(),
                budget,
            };
            let _ = upload(&mut e, &m1, 6);
            let after = load_mission(&mut e.inner);
            assert_eq!(after, m1, "power cut after {budget} bytes");
        }
        let mut e = CutAfter {
            inner: base.clone(),
            budget: 82,
        };
        assert_eq!(upload(&mut e, &m1, 6).len(), 6);
    }

    #[test]
    fn a_corrupted_active_slot_falls_back_to_the_other_valid_one() {
        let mut e = RamEeprom::default();
        let m1 = upload(&mut e, &Mission::empty(), 2);
        let m2 = upload(&mut e, &m1, 3);
        e.0[SLOT_ADDR[1] as usize + SLOT_HEADER as usize + 5] ^= 0x40;
        let got = load_mission(&mut e);
        assert_eq!(got, m1);
        let _ = m2;
    }

    #[test]
    fn both_slots_corrupt_means_no_mission() {
        let mut e = RamEeprom::default();
        let m1 = upload(&mut e, &Mission::empty(), 2);
        upload(&mut e, &m1, 3);
        e.0[SLOT_ADDR[0] as usize + 9] ^= 1;
        e.0[SLOT_ADDR[1] as usize + 9] ^= 1;
        assert!(load_mission(&mut e).is_empty());
    }

    #[test]
    fn generations_compare_across_the_wrap() {
        assert!(newer(0, 0xFFFF));
        assert!(newer(5, 3));
        assert!(!newer(3, 5));
    }

    #[test]
    fn refuses_a_mission_larger_than_the_slot() {
        let mut e = RamEeprom::default();
        assert!(MissionWriter::begin(&mut e, &Mission::empty(), MAX_WAYPOINTS + 1).is_none());
    }
}
