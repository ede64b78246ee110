//! The dialect: every message Homeward speaks, declared once in MAVLink wire order (fields by
//! element size, then the extensions after `<extensions/>`), with the XML names where Rust's
//! differ. Structs, encode/decode, CRC_EXTRA and the id → CRC_EXTRA table are generated from
//! this declaration (see `dialect.rs`); firmware and server both use it.

crate::__mav_dialect! {
    /// HEARTBEAT (#0).
    Heartbeat = 0, "HEARTBEAT" {
        custom_mode: u32,
        mav_type: u8 as "type",
        autopilot: u8,
        base_mode: u8,
        system_status: u8,
        mavlink_version: u8,
    }

    /// SYS_STATUS (#1): we use it for the error counters (errors_comm = bad MAVLink frames,
    /// errors_count1 = bad NMEA checksums, errors_count2 = rejected fixes, errors_count3 = GPS
    /// timeouts, errors_count4 = GPS stale events).
    SysStatus = 1, "SYS_STATUS" {
        sensors_present: u32 as "onboard_control_sensors_present",
        sensors_enabled: u32 as "onboard_control_sensors_enabled",
        sensors_health: u32 as "onboard_control_sensors_health",
        load: u16,
        voltage_battery_mv: u16 as "voltage_battery",
        current_battery_ca: i16 as "current_battery",
        drop_rate_comm: u16,
        errors_comm: u16,
        errors_count: [u16; 4] as ["errors_count1", "errors_count2", "errors_count3", "errors_count4"],
        battery_remaining: i8,
    }

    /// PARAM_REQUEST_READ (#20).
    ParamRequestRead = 20, "PARAM_REQUEST_READ" {
        param_index: i16,
        target_system: u8,
        target_component: u8,
        param_id: [char; 16],
    }

    /// PARAM_REQUEST_LIST (#21).
    ParamRequestList = 21, "PARAM_REQUEST_LIST" {
        target_system: u8,
        target_component: u8,
    }

    /// PARAM_VALUE (#22).
    ParamValue = 22, "PARAM_VALUE" {
        param_value: f32,
        param_count: u16,
        param_index: u16,
        param_id: [char; 16],
        param_type: u8,
    }

    /// PARAM_SET (#23).
    ParamSet = 23, "PARAM_SET" {
        param_value: f32,
        target_system: u8,
        target_component: u8,
        param_id: [char; 16],
        param_type: u8,
    }

    /// GPS_RAW_INT (#24): the last fix as the GPS reported it.
    GpsRawInt = 24, "GPS_RAW_INT" {
        time_usec: u64,
        lat_e7: i32 as "lat",
        lon_e7: i32 as "lon",
        alt_mm: i32 as "alt",
        eph: u16,
        epv: u16,
        vel_cmps: u16 as "vel",
        cog_cdeg: u16 as "cog",
        fix_type: u8,
        satellites_visible: u8,
    }

    /// GLOBAL_POSITION_INT (#33): the position guidance acts on (only accepted fixes).
    GlobalPositionInt = 33, "GLOBAL_POSITION_INT" {
        time_boot_ms: u32,
        lat_e7: i32 as "lat",
        lon_e7: i32 as "lon",
        alt_mm: i32 as "alt",
        relative_alt_mm: i32 as "relative_alt",
        vx_cmps: i16 as "vx",
        vy_cmps: i16 as "vy",
        vz_cmps: i16 as "vz",
        hdg_cdeg: u16 as "hdg",
    }

    /// SERVO_OUTPUT_RAW (#36).
    ServoOutputRaw = 36, "SERVO_OUTPUT_RAW" {
        time_usec: u32,
        servo_us: [u16; 8] as [
            "servo1_raw", "servo2_raw", "servo3_raw", "servo4_raw",
            "servo5_raw", "servo6_raw", "servo7_raw", "servo8_raw",
        ],
        port: u8,
    }

    /// MISSION_REQUEST (#40, deprecated): answered like MISSION_REQUEST_INT.
    MissionRequest = 40, "MISSION_REQUEST" {
        seq: u16,
        target_system: u8,
        target_component: u8,
        <extensions/>
        mission_type: u8,
    }

    /// MISSION_CURRENT (#42).
    MissionCurrent = 42, "MISSION_CURRENT" {
        seq: u16,
        <extensions/>
        total: u16,
    }

    /// MISSION_REQUEST_LIST (#43): starts a mission download.
    MissionRequestList = 43, "MISSION_REQUEST_LIST" {
        target_system: u8,
        target_component: u8,
        <extensions/>
        mission_type: u8,
    }

    /// MISSION_COUNT (#44).
    MissionCount = 44, "MISSION_COUNT" {
        count: u16,
        target_system: u8,
        target_component: u8,
        <extensions/>
        mission_type: u8,
    }

    /// MISSION_CLEAR_ALL (#45).
    MissionClearAll = 45, "MISSION_CLEAR_ALL" {
        target_system: u8,
        target_component: u8,
        <extensions/>
        mission_type: u8,
    }

    /// MISSION_ITEM_REACHED (#46).
    MissionItemReached = 46, "MISSION_ITEM_REACHED" {
        seq: u16,
    }

    /// MISSION_ACK (#47).
    MissionAck = 47, "MISSION_ACK" {
        target_system: u8,
        target_component: u8,
        result: u8 as "type",
        <extensions/>
        mission_type: u8,
    }

    /// MISSION_REQUEST_INT (#51).
    MissionRequestInt = 51, "MISSION_REQUEST_INT" {
        seq: u16,
        target_system: u8,
        target_component: u8,
        <extensions/>
        mission_type: u8,
    }

    /// MISSION_ITEM_INT (#73): x/y are lat/lon in degE7, z the altitude in metres.
    MissionItemInt = 73, "MISSION_ITEM_INT" {
        param: [f32; 4] as ["param1", "param2", "param3", "param4"],
        x: i32,
        y: i32,
        z: f32,
        seq: u16,
        command: u16,
        target_system: u8,
        target_component: u8,
        frame: u8,
        current: u8,
        autocontinue: u8,
        <extensions/>
        mission_type: u8,
    }

    /// COMMAND_LONG (#76).
    CommandLong = 76, "COMMAND_LONG" {
        param: [f32; 7] as ["param1", "param2", "param3", "param4", "param5", "param6", "param7"],
        command: u16,
        target_system: u8,
        target_component: u8,
        confirmation: u8,
    }

    /// COMMAND_ACK (#77).
    CommandAck = 77, "COMMAND_ACK" {
        command: u16,
        result: u8,
        <extensions/>
        progress: u8,
        result_param2: i32,
        target_system: u8,
        target_component: u8,
    }

    /// WIND_COV (#231): the on-board wind estimate (`air`), wind_x / wind_y toward north /
    /// east, at wind_alt (m MSL); variances and accuracies are not estimated (0: JSON
    /// ground tools choke on NaN).
    WindCov = 231, "WIND_COV" {
        time_usec: u64,
        wind_x: f32,
        wind_y: f32,
        wind_z: f32,
        var_horiz: f32,
        var_vert: f32,
        wind_alt: f32,
        horiz_accuracy: f32,
        vert_accuracy: f32,
    }

    /// STATUSTEXT (#253): text is NUL-padded, not NUL-terminated when 50 chars long.
    StatusText = 253, "STATUSTEXT" {
        severity: u8,
        text: [char; 50],
    }

    /// SETUP_SIGNING (#256): hands the vehicle its signing key (see `link::signing`).
    SetupSigning = 256, "SETUP_SIGNING" {
        initial_timestamp: u64,
        target_system: u8,
        target_component: u8,
        secret_key: [u8; 32],
    }
}

/// Values of the `common.xml` enums we use, one line per enum.
macro_rules! values {
    ($t:ty: $($name:ident = $v:expr),* $(,)?) => { $(pub const $name: $t = $v;)* };
}

values!(u16: MAV_CMD_NAV_WAYPOINT = 16, MAV_CMD_NAV_LAND = 21, MAV_CMD_DO_SET_MODE = 176);
values!(u16: MAV_CMD_DO_SET_HOME = 179, MAV_CMD_DO_SET_RELAY = 181, MAV_CMD_DO_FLIGHTTERMINATION = 185);
values!(u16: MAV_CMD_DO_PARACHUTE = 208);
values!(u8: MAV_FRAME_GLOBAL = 0, MAV_FRAME_GLOBAL_RELATIVE_ALT = 3, MAV_FRAME_GLOBAL_INT = 5);
values!(u8: MAV_FRAME_GLOBAL_RELATIVE_ALT_INT = 6);
// MAV_PARAM_TYPE_REAL32: every Homeward parameter is a float.
values!(u8: MAV_PARAM_TYPE_REAL32 = 9);
// MAV_MISSION_TYPE_MISSION: the only mission type we store.
values!(u8: MAV_MISSION_TYPE_MISSION = 0);
values!(u8: MAV_MISSION_ACCEPTED = 0, MAV_MISSION_ERROR = 1, MAV_MISSION_UNSUPPORTED_FRAME = 2);
values!(u8: MAV_MISSION_UNSUPPORTED = 3, MAV_MISSION_NO_SPACE = 4, MAV_MISSION_INVALID_SEQUENCE = 13);
values!(u8: MAV_MISSION_OPERATION_CANCELLED = 15);
values!(u8: MAV_RESULT_ACCEPTED = 0, MAV_RESULT_DENIED = 2, MAV_RESULT_UNSUPPORTED = 3);
values!(u8: MAV_SEVERITY_WARNING = 4, MAV_SEVERITY_NOTICE = 5, MAV_SEVERITY_INFO = 6);
values!(u8: MAV_MODE_FLAG_CUSTOM_MODE_ENABLED = 1, MAV_MODE_FLAG_AUTO_ENABLED = 4);
values!(u8: MAV_STATE_STANDBY = 3, MAV_STATE_ACTIVE = 4, MAV_STATE_CRITICAL = 5);
values!(u32: MAV_SYS_STATUS_SENSOR_GPS = 0x20);
values!(u8: GPS_FIX_TYPE_NO_FIX = 1, GPS_FIX_TYPE_3D_FIX = 3);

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
