//! The 1 Hz telemetry set: HEARTBEAT, SYS_STATUS (error counters), GPS_RAW_INT,
//! GLOBAL_POSITION_INT, WIND_COV (once the wind is estimated), SERVO_OUTPUT_RAW and
//! MISSION_CURRENT.

use super::{Link, Sink};
use crate::autopilot::Autopilot;
use crate::mathf::sin_cos;
use crate::mavlink::msg::*;
use crate::mavlink::{MAV_AUTOPILOT_GENERIC, MAV_TYPE_PARAFOIL};
use crate::phase::Phase;
use crate::terminal::Stage;

/// SERVO_OUTPUT_RAW value of an energised / idle relay channel.
const RELAY_ON_US: u16 = 2000;
const RELAY_OFF_US: u16 = 1000;

pub(super) fn send_all<S: Sink>(link: &mut Link, now_ms: u32, ap: &Autopilot, out: &mut S) {
    let phase = ap.phase();
    let in_flight = !matches!(phase, Phase::Prelaunch | Phase::Landed);
    let status = if !in_flight {
        MAV_STATE_STANDBY
    } else if ap.gps_ok() {
        MAV_STATE_ACTIVE
    } else {
        MAV_STATE_CRITICAL
    };
    let hb = Heartbeat {
        // Bits 0–7 the flight phase, 8–15 the terminal guidance stage (`Stage::code`).
        custom_mode: phase as u32 | u32::from(Stage::code(ap.stage())) << 8,
        mav_type: MAV_TYPE_PARAFOIL,
        autopilot: MAV_AUTOPILOT_GENERIC,
        base_mode: MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
            | if phase >= Phase::Control && phase < Phase::Landed {
                MAV_MODE_FLAG_AUTO_ENABLED
            } else {
                0
            },
        system_status: status,
        mavlink_version: 3,
    };
    link.send(&hb, out);

    let g = ap.gps.counters;
    let sys = SysStatus {
        sensors_present: MAV_SYS_STATUS_SENSOR_GPS,
        sensors_enabled: MAV_SYS_STATUS_SENSOR_GPS,
        sensors_health: if ap.gps_ok() {
            MAV_SYS_STATUS_SENSOR_GPS
        } else {
            0
        },
        load: 0,
        voltage_battery_mv: u16::MAX,
        current_battery_ca: -1,
        drop_rate_comm: 0,
        errors_comm: link.counters.errors(),
        errors_count: [g.bad_checksum, g.rejected, g.no_fix, ap.stale_events],
        battery_remaining: -1,
    };
    link.send(&sys, out);

    if let Some(raw) = ap.gps.last_raw {
        let fix = ap.gps.last_fix();
        let gps = GpsRawInt {
            time_usec: now_ms as u64 * 1000, // boot time (no UTC date without RMC)
            lat_e7: raw.lat_deg_e7,
            lon_e7: raw.lon_deg_e7,
            alt_mm: (raw.alt_m * 1000.0) as i32,
            eph: u16::MAX,
            epv: u16::MAX,
            vel_cmps: fix
                .map(|f| (f.ground_speed_mps * 100.0) as u16)
                .unwrap_or(u16::MAX),
            cog_cdeg: fix
                .map(|f| (f.course_deg * 100.0) as u16)
                .unwrap_or(u16::MAX),
            fix_type: if raw.quality == 0 {
                GPS_FIX_TYPE_NO_FIX
            } else {
                GPS_FIX_TYPE_3D_FIX
            },
            satellites_visible: raw.satellites,
        };
        link.send(&gps, out);
    }

    if let Some(f) = ap.gps.last_fix() {
        let (s, c) = sin_cos(f.course_deg.to_radians());
        let home_alt_m = ap.home().map(|h| h.alt_m).unwrap_or(0.0);
        let pos = GlobalPositionInt {
            time_boot_ms: f.time_ms,
            lat_e7: f.pos.lat_deg_e7,
            lon_e7: f.pos.lon_deg_e7,
            alt_mm: (f.alt_m * 1000.0) as i32,
            relative_alt_mm: ((f.alt_m - home_alt_m) * 1000.0) as i32,
            vx_cmps: (f.ground_speed_mps * c * 100.0) as i16,
            vy_cmps: (f.ground_speed_mps * s * 100.0) as i16,
            vz_cmps: (-f.climb_mps * 100.0) as i16,
            hdg_cdeg: (f.course_deg * 100.0) as u16,
        };
        link.send(&pos, out);
    }

    let air = ap.air();
    if air.fits > 0 {
        let wind = WindCov {
            time_usec: now_ms as u64 * 1000,
            wind_x: air.wind_n_mps,
            wind_y: air.wind_e_mps,
            wind_z: 0.0,
            var_horiz: 0.0,
            var_vert: 0.0,
            wind_alt: ap.gps.last_fix().map_or(0.0, |f| f.alt_m),
            horiz_accuracy: 0.0,
            vert_accuracy: 0.0,
        };
        link.send(&wind, out);
    }

    let o = ap.outputs(now_ms);
    let relay = |on: bool| if on { RELAY_ON_US } else { RELAY_OFF_US };
    let servo = ServoOutputRaw {
        time_usec: now_ms.wrapping_mul(1000),
        servo_us: [
            o.servo_us,
            relay(o.cutdown_relay),
            relay(o.deploy_relay),
            0,
            0,
            0,
            0,
            0,
        ],
        port: 0,
    };
    link.send(&servo, out);

    let cur = MissionCurrent {
        seq: ap.last_nav().map(|n| n.waypoint_index).unwrap_or(0),
        total: ap.mission().len() as u16,
    };
    link.send(&cur, out);
}
