//! Message layouts of the dialect subset (field order = MAVLink wire order: by size, then extensions).

use super::frame::Message;
use super::wire::*;

/// CRC_EXTRA of every message we accept, for the parser's CRC check.
pub fn crc_extra(msgid: u32) -> Option<u8> {
    Some(match msgid {
        Heartbeat::ID => Heartbeat::CRC_EXTRA,
        ParamRequestRead::ID => ParamRequestRead::CRC_EXTRA,
        ParamRequestList::ID => ParamRequestList::CRC_EXTRA,
        ParamSet::ID => ParamSet::CRC_EXTRA,
        MissionRequest::ID => MissionRequest::CRC_EXTRA,
        MissionRequestList::ID => MissionRequestList::CRC_EXTRA,
        MissionCount::ID => MissionCount::CRC_EXTRA,
        MissionClearAll::ID => MissionClearAll::CRC_EXTRA,
        MissionAck::ID => MissionAck::CRC_EXTRA,
        MissionRequestInt::ID => MissionRequestInt::CRC_EXTRA,
        MissionItemInt::ID => MissionItemInt::CRC_EXTRA,
        CommandLong::ID => CommandLong::CRC_EXTRA,
        _ => return None,
    })
}

/// HEARTBEAT (#0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Heartbeat {
    pub custom_mode: u32,
    pub mav_type: u8,
    pub autopilot: u8,
    pub base_mode: u8,
    pub system_status: u8,
    pub mavlink_version: u8,
}
impl Message for Heartbeat {
    const ID: u32 = 0;
    const CRC_EXTRA: u8 = 50;
    const LEN: usize = 9;
    fn encode(&self, b: &mut [u8]) {
        put_u32(b, 0, self.custom_mode);
        put_u8(b, 4, self.mav_type);
        put_u8(b, 5, self.autopilot);
        put_u8(b, 6, self.base_mode);
        put_u8(b, 7, self.system_status);
        put_u8(b, 8, self.mavlink_version);
    }
    fn decode(b: &[u8]) -> Self {
        Heartbeat {
            custom_mode: get_u32(b, 0),
            mav_type: b[4],
            autopilot: b[5],
            base_mode: b[6],
            system_status: b[7],
            mavlink_version: b[8],
        }
    }
}

/// SYS_STATUS (#1): we use it for the error counters (errors_comm = bad MAVLink frames,
/// errors_count1 = bad NMEA checksums, errors_count2 = rejected fixes, errors_count3 = GPS timeouts).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct SysStatus {
    pub sensors_present: u32,
    pub sensors_enabled: u32,
    pub sensors_health: u32,
    pub load: u16,
    pub voltage_battery_mv: u16,
    pub current_battery_ca: i16,
    pub drop_rate_comm: u16,
    pub errors_comm: u16,
    pub errors_count: [u16; 4],
    pub battery_remaining: i8,
}
impl Message for SysStatus {
    const ID: u32 = 1;
    const CRC_EXTRA: u8 = 124;
    const LEN: usize = 31;
    fn encode(&self, b: &mut [u8]) {
        put_u32(b, 0, self.sensors_present);
        put_u32(b, 4, self.sensors_enabled);
        put_u32(b, 8, self.sensors_health);
        put_u16(b, 12, self.load);
        put_u16(b, 14, self.voltage_battery_mv);
        put_i16(b, 16, self.current_battery_ca);
        put_u16(b, 18, self.drop_rate_comm);
        put_u16(b, 20, self.errors_comm);
        for (i, e) in self.errors_count.iter().enumerate() {
            put_u16(b, 22 + 2 * i, *e);
        }
        put_u8(b, 30, self.battery_remaining as u8);
    }
    fn decode(b: &[u8]) -> Self {
        SysStatus {
            sensors_present: get_u32(b, 0),
            sensors_enabled: get_u32(b, 4),
            sensors_health: get_u32(b, 8),
            load: get_u16(b, 12),
            voltage_battery_mv: get_u16(b, 14),
            current_battery_ca: get_i16(b, 16),
            drop_rate_comm: get_u16(b, 18),
            errors_comm: get_u16(b, 20),
            errors_count: [
                get_u16(b, 22),
                get_u16(b, 24),
                get_u16(b, 26),
                get_u16(b, 28),
            ],
            battery_remaining: b[30] as i8,
        }
    }
}

/// GPS_RAW_INT (#24): the last fix as the GPS reported it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct GpsRawInt {
    pub time_usec: u64,
    pub lat_e7: i32,
    pub lon_e7: i32,
    pub alt_mm: i32,
    pub eph: u16,
    pub epv: u16,
    pub vel_cmps: u16,
    pub cog_cdeg: u16,
    pub fix_type: u8,
    pub satellites_visible: u8,
}
impl Message for GpsRawInt {
    const ID: u32 = 24;
    const CRC_EXTRA: u8 = 24;
    const LEN: usize = 30;
    fn encode(&self, b: &mut [u8]) {
        put_u64(b, 0, self.time_usec);
        put_i32(b, 8, self.lat_e7);
        put_i32(b, 12, self.lon_e7);
        put_i32(b, 16, self.alt_mm);
        put_u16(b, 20, self.eph);
        put_u16(b, 22, self.epv);
        put_u16(b, 24, self.vel_cmps);
        put_u16(b, 26, self.cog_cdeg);
        put_u8(b, 28, self.fix_type);
        put_u8(b, 29, self.satellites_visible);
    }
    fn decode(b: &[u8]) -> Self {
        GpsRawInt {
            time_usec: get_u64(b, 0),
            lat_e7: get_i32(b, 8),
            lon_e7: get_i32(b, 12),
            alt_mm: get_i32(b, 16),
            eph: get_u16(b, 20),
            epv: get_u16(b, 22),
            vel_cmps: get_u16(b, 24),
            cog_cdeg: get_u16(b, 26),
            fix_type: b[28],
            satellites_visible: b[29],
        }
    }
}

/// GLOBAL_POSITION_INT (#33): the position guidance acts on (only accepted fixes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct GlobalPositionInt {
    pub time_boot_ms: u32,
    pub lat_e7: i32,
    pub lon_e7: i32,
    pub alt_mm: i32,
    pub relative_alt_mm: i32,
    pub vx_cmps: i16,
    pub vy_cmps: i16,
    pub vz_cmps: i16,
    pub hdg_cdeg: u16,
}
impl Message for GlobalPositionInt {
    const ID: u32 = 33;
    const CRC_EXTRA: u8 = 104;
    const LEN: usize = 28;
    fn encode(&self, b: &mut [u8]) {
        put_u32(b, 0, self.time_boot_ms);
        put_i32(b, 4, self.lat_e7);
        put_i32(b, 8, self.lon_e7);
        put_i32(b, 12, self.alt_mm);
        put_i32(b, 16, self.relative_alt_mm);
        put_i16(b, 20, self.vx_cmps);
        put_i16(b, 22, self.vy_cmps);
        put_i16(b, 24, self.vz_cmps);
        put_u16(b, 26, self.hdg_cdeg);
    }
    fn decode(b: &[u8]) -> Self {
        GlobalPositionInt {
            time_boot_ms: get_u32(b, 0),
            lat_e7: get_i32(b, 4),
            lon_e7: get_i32(b, 8),
            alt_mm: get_i32(b, 12),
            relative_alt_mm: get_i32(b, 16),
            vx_cmps: get_i16(b, 20),
            vy_cmps: get_i16(b, 22),
            vz_cmps: get_i16(b, 24),
            hdg_cdeg: get_u16(b, 26),
        }
    }
}

/// SERVO_OUTPUT_RAW (#36): servo1 = steering, servo2/3 = cut-down/deploy relays (0 or 2000).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct ServoOutputRaw {
    pub time_usec: u32,
    pub servo_us: [u16; 8],
    pub port: u8,
}
impl Message for ServoOutputRaw {
    const ID: u32 = 36;
    const CRC_EXTRA: u8 = 222;
    const LEN: usize = 21;
    fn encode(&self, b: &mut [u8]) {
        put_u32(b, 0, self.time_usec);
        for (i, s) in self.servo_us.iter().enumerate() {
            put_u16(b, 4 + 2 * i, *s);
        }
        put_u8(b, 20, self.port);
    }
    fn decode(b: &[u8]) -> Self {
        let mut servo_us = [0u16; 8];
        for (i, s) in servo_us.iter_mut().enumerate() {
            *s = get_u16(b, 4 + 2 * i);
        }
        ServoOutputRaw {
            time_usec: get_u32(b, 0),
            servo_us,
            port: b[20],
        }
    }
}

/// PARAM_REQUEST_READ (#20).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct ParamRequestRead {
    pub param_index: i16,
    pub target_system: u8,
    pub target_component: u8,
    pub param_id: [u8; 16],
}
impl Message for ParamRequestRead {
    const ID: u32 = 20;
    const CRC_EXTRA: u8 = 214;
    const LEN: usize = 20;
    fn encode(&self, b: &mut [u8]) {
        put_i16(b, 0, self.param_index);
        put_u8(b, 2, self.target_system);
        put_u8(b, 3, self.target_component);
        b[4..20].copy_from_slice(&self.param_id);
    }
    fn decode(b: &[u8]) -> Self {
        let mut param_id = [0u8; 16];
        param_id.copy_from_slice(&b[4..20]);
        ParamRequestRead {
            param_index: get_i16(b, 0),
            target_system: b[2],
            target_component: b[3],
            param_id,
        }
    }
}

/// PARAM_REQUEST_LIST (#21).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct ParamRequestList {
    pub target_system: u8,
    pub target_component: u8,
}
impl Message for ParamRequestList {
    const ID: u32 = 21;
    const CRC_EXTRA: u8 = 159;
    const LEN: usize = 2;
    fn encode(&self, b: &mut [u8]) {
        put_u8(b, 0, self.target_system);
        put_u8(b, 1, self.target_component);
    }
    fn decode(b: &[u8]) -> Self {
        ParamRequestList {
            target_system: b[0],
            target_component: b[1],
        }
    }
}

/// MAV_PARAM_TYPE_REAL32: every Homeward parameter is a float.
pub const MAV_PARAM_TYPE_REAL32: u8 = 9;

/// PARAM_VALUE (#22).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ParamValue {
    pub param_value: f32,
    pub param_count: u16,
    pub param_index: u16,
    pub param_id: [u8; 16],
    pub param_type: u8,
}
impl Message for ParamValue {
    const ID: u32 = 22;
    const CRC_EXTRA: u8 = 220;
    const LEN: usize = 25;
    fn encode(&self, b: &mut [u8]) {
        put_f32(b, 0, self.param_value);
        put_u16(b, 4, self.param_count);
        put_u16(b, 6, self.param_index);
        b[8..24].copy_from_slice(&self.param_id);
        put_u8(b, 24, self.param_type);
    }
    fn decode(b: &[u8]) -> Self {
        let mut param_id = [0u8; 16];
        param_id.copy_from_slice(&b[8..24]);
        ParamValue {
            param_value: get_f32(b, 0),
            param_count: get_u16(b, 4),
            param_index: get_u16(b, 6),
            param_id,
            param_type: b[24],
        }
    }
}

/// PARAM_SET (#23).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ParamSet {
    pub param_value: f32,
    pub target_system: u8,
    pub target_component: u8,
    pub param_id: [u8; 16],
    pub param_type: u8,
}
impl Message for ParamSet {
    const ID: u32 = 23;
    const CRC_EXTRA: u8 = 168;
    const LEN: usize = 23;
    fn encode(&self, b: &mut [u8]) {
        put_f32(b, 0, self.param_value);
        put_u8(b, 4, self.target_system);
        put_u8(b, 5, self.target_component);
        b[6..22].copy_from_slice(&self.param_id);
        put_u8(b, 22, self.param_type);
    }
    fn decode(b: &[u8]) -> Self {
        let mut param_id = [0u8; 16];
        param_id.copy_from_slice(&b[6..22]);
        ParamSet {
            param_value: get_f32(b, 0),
            target_system: b[4],
            target_component: b[5],
            param_id,
            param_type: b[22],
        }
    }
}

/// MAV_MISSION_TYPE_MISSION: the only mission type we store.
pub const MAV_MISSION_TYPE_MISSION: u8 = 0;

macro_rules! seq_message {
    ($(#[$doc:meta])* $name:ident, $id:expr, $extra:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
        pub struct $name {
            pub seq: u16,
            pub target_system: u8,
            pub target_component: u8,
            pub mission_type: u8,
        }
        impl Message for $name {
            const ID: u32 = $id;
            const CRC_EXTRA: u8 = $extra;
            const LEN: usize = 5;
            fn encode(&self, b: &mut [u8]) {
                put_u16(b, 0, self.seq);
                put_u8(b, 2, self.target_system);
                put_u8(b, 3, self.target_component);
                put_u8(b, 4, self.mission_type);
            }
            fn decode(b: &[u8]) -> Self {
                $name {
                    seq: get_u16(b, 0),
                    target_system: b[2],
                    target_component: b[3],
                    mission_type: b[4],
                }
            }
        }
    };
}

seq_message!(
    /// MISSION_REQUEST (#40, deprecated): answered like MISSION_REQUEST_INT.
    MissionRequest, 40, 230
);
seq_message!(
    /// MISSION_REQUEST_INT (#51).
    MissionRequestInt, 51, 196
);
seq_message!(
    /// MISSION_COUNT (#44); `seq` holds the item count.
    MissionCount, 44, 221
);

macro_rules! target_message {
    ($(#[$doc:meta])* $name:ident, $id:expr, $extra:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
        pub struct $name {
            pub target_system: u8,
            pub target_component: u8,
            pub mission_type: u8,
        }
        impl Message for $name {
            const ID: u32 = $id;
            const CRC_EXTRA: u8 = $extra;
            const LEN: usize = 3;
            fn encode(&self, b: &mut [u8]) {
                put_u8(b, 0, self.target_system);
                put_u8(b, 1, self.target_component);
                put_u8(b, 2, self.mission_type);
            }
            fn decode(b: &[u8]) -> Self {
                $name {
                    target_system: b[0],
                    target_component: b[1],
                    mission_type: b[2],
                }
            }
        }
    };
}

target_message!(
    /// MISSION_REQUEST_LIST (#43): starts a mission download.
    MissionRequestList, 43, 132
);
target_message!(
    /// MISSION_CLEAR_ALL (#45).
    MissionClearAll, 45, 232
);

/// MISSION_CURRENT (#42).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct MissionCurrent {
    pub seq: u16,
    pub total: u16,
}
impl Message for MissionCurrent {
    const ID: u32 = 42;
    const CRC_EXTRA: u8 = 28;
    const LEN: usize = 4;
    fn encode(&self, b: &mut [u8]) {
        put_u16(b, 0, self.seq);
        put_u16(b, 2, self.total);
    }
    fn decode(b: &[u8]) -> Self {
        MissionCurrent {
            seq: get_u16(b, 0),
            total: get_u16(b, 2),
        }
    }
}

/// MISSION_ITEM_REACHED (#46).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct MissionItemReached {
    pub seq: u16,
}
impl Message for MissionItemReached {
    const ID: u32 = 46;
    const CRC_EXTRA: u8 = 11;
    const LEN: usize = 2;
    fn encode(&self, b: &mut [u8]) {
        put_u16(b, 0, self.seq);
    }
    fn decode(b: &[u8]) -> Self {
        MissionItemReached { seq: get_u16(b, 0) }
    }
}

/// MAV_MISSION_RESULT values we use.
pub const MAV_MISSION_ACCEPTED: u8 = 0;
pub const MAV_MISSION_ERROR: u8 = 1;
pub const MAV_MISSION_UNSUPPORTED_FRAME: u8 = 2;
pub const MAV_MISSION_UNSUPPORTED: u8 = 3;
pub const MAV_MISSION_NO_SPACE: u8 = 4;
pub const MAV_MISSION_INVALID_SEQUENCE: u8 = 13;
pub const MAV_MISSION_OPERATION_CANCELLED: u8 = 15;

/// MISSION_ACK (#47).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct MissionAck {
    pub target_system: u8,
    pub target_component: u8,
    pub result: u8,
    pub mission_type: u8,
}
impl Message for MissionAck {
    const ID: u32 = 47;
    const CRC_EXTRA: u8 = 153;
    const LEN: usize = 4;
    fn encode(&self, b: &mut [u8]) {
        put_u8(b, 0, self.target_system);
        put_u8(b, 1, self.target_component);
        put_u8(b, 2, self.result);
        put_u8(b, 3, self.mission_type);
    }
    fn decode(b: &[u8]) -> Self {
        MissionAck {
            target_system: b[0],
            target_component: b[1],
            result: b[2],
            mission_type: b[3],
        }
    }
}

/// MISSION_ITEM_INT (#73): x/y are lat/lon in degE7, z the altitude in metres.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MissionItemInt {
    pub param: [f32; 4],
    pub x: i32,
    pub y: i32,
    pub z: f32,
    pub seq: u16,
    pub command: u16,
    pub target_system: u8,
    pub target_component: u8,
    pub frame: u8,
    pub current: u8,
    pub autocontinue: u8,
    pub mission_type: u8,
}
impl Message for MissionItemInt {
    const ID: u32 = 73;
    const CRC_EXTRA: u8 = 38;
    const LEN: usize = 38;
    fn encode(&self, b: &mut [u8]) {
        for (i, p) in self.param.iter().enumerate() {
            put_f32(b, 4 * i, *p);
        }
        put_i32(b, 16, self.x);
        put_i32(b, 20, self.y);
        put_f32(b, 24, self.z);
        put_u16(b, 28, self.seq);
        put_u16(b, 30, self.command);
        put_u8(b, 32, self.target_system);
        put_u8(b, 33, self.target_component);
        put_u8(b, 34, self.frame);
        put_u8(b, 35, self.current);
        put_u8(b, 36, self.autocontinue);
        put_u8(b, 37, self.mission_type);
    }
    fn decode(b: &[u8]) -> Self {
        MissionItemInt {
            param: [get_f32(b, 0), get_f32(b, 4), get_f32(b, 8), get_f32(b, 12)],
            x: get_i32(b, 16),
            y: get_i32(b, 20),
            z: get_f32(b, 24),
            seq: get_u16(b, 28),
            command: get_u16(b, 30),
            target_system: b[32],
            target_component: b[33],
            frame: b[34],
            current: b[35],
            autocontinue: b[36],
            mission_type: b[37],
        }
    }
}

/// COMMAND_LONG (#76).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct CommandLong {
    pub param: [f32; 7],
    pub command: u16,
    pub target_system: u8,
    pub target_component: u8,
    pub confirmation: u8,
}
impl Message for CommandLong {
    const ID: u32 = 76;
    const CRC_EXTRA: u8 = 152;
    const LEN: usize = 33;
    fn encode(&self, b: &mut [u8]) {
        for (i, p) in self.param.iter().enumerate() {
            put_f32(b, 4 * i, *p);
        }
        put_u16(b, 28, self.command);
        put_u8(b, 30, self.target_system);
        put_u8(b, 31, self.target_component);
        put_u8(b, 32, self.confirmation);
    }
    fn decode(b: &[u8]) -> Self {
        let mut param = [0f32; 7];
        for (i, p) in param.iter_mut().enumerate() {
            *p = get_f32(b, 4 * i);
        }
        CommandLong {
            param,
            command: get_u16(b, 28),
            target_system: b[30],
            target_component: b[31],
            confirmation: b[32],
        }
    }
}

/// MAV_RESULT values we use.
pub const MAV_RESULT_ACCEPTED: u8 = 0;
pub const MAV_RESULT_DENIED: u8 = 2;
pub const MAV_RESULT_UNSUPPORTED: u8 = 3;

/// COMMAND_ACK (#77).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct CommandAck {
    pub command: u16,
    pub result: u8,
    pub target_system: u8,
    pub target_component: u8,
}
impl Message for CommandAck {
    const ID: u32 = 77;
    const CRC_EXTRA: u8 = 143;
    const LEN: usize = 10;
    fn encode(&self, b: &mut [u8]) {
        put_u16(b, 0, self.command);
        put_u8(b, 2, self.result);
        // progress (3) and result_param2 (4..8) stay 0.
        put_u8(b, 8, self.target_system);
        put_u8(b, 9, self.target_component);
    }
    fn decode(b: &[u8]) -> Self {
        CommandAck {
            command: get_u16(b, 0),
            result: b[2],
            target_system: b[8],
            target_component: b[9],
        }
    }
}

/// MAV_SEVERITY values we use.
pub const MAV_SEVERITY_WARNING: u8 = 4;
pub const MAV_SEVERITY_NOTICE: u8 = 5;
pub const MAV_SEVERITY_INFO: u8 = 6;

/// STATUSTEXT (#253): text is NUL-padded, not NUL-terminated when 50 chars long.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StatusText {
    pub severity: u8,
    pub text: [u8; 50],
}
impl StatusText {
    /// Builds a STATUSTEXT from ASCII pieces, truncated at 50 bytes.
    pub fn from_parts(severity: u8, parts: &[&[u8]]) -> Self {
        let mut text = [0u8; 50];
        let mut n = 0;
        for part in parts {
            for &c in part.iter() {
                if n < text.len() {
                    text[n] = c;
                    n += 1;
                }
            }
        }
        StatusText { severity, text }
    }
}
impl Message for StatusText {
    const ID: u32 = 253;
    const CRC_EXTRA: u8 = 83;
    const LEN: usize = 51;
    fn encode(&self, b: &mut [u8]) {
        put_u8(b, 0, self.severity);
        b[1..51].copy_from_slice(&self.text);
    }
    fn decode(b: &[u8]) -> Self {
        let mut text = [0u8; 50];
        text.copy_from_slice(&b[1..51]);
        StatusText {
            severity: b[0],
            text,
        }
    }
}
