//! The AVR build flying NMEA descents in simavr (generated ones, and a recorded burst): relays,
//! steering direction, waypoint sequencing, GPS faults, the home fallback when the EEPROM
//! mission is corrupt, and a reset mid-fall. Pins are sampled by the harness; the link is
//! decoded by pymavlink.

mod support;

use homeward_firmware::geo::GeoPoint;
use homeward_firmware::guidance::Waypoint;
use homeward_firmware::storage::RamEeprom;
use support::nmea::{gps_file, offset, Sample, Track};
use support::*;

const LAT0: f64 = 36.132332;
const LON0: f64 = -97.081171;

struct Run {
    stdout: String,
    msgs: Vec<Decoded>,
}

fn fly(chip: &str, name: &str, track: &Track, eeprom: Option<&[u8]>, seconds: f64) -> Run {
    let dir = scratch(&format!("{name}-{chip}"));
    let gps = write_file(&dir, "gps.txt", gps_file(&track.samples).as_bytes());
    let log = dir.join("link.log");
    let mut args = vec![
        "--gps".to_string(),
        gps,
        "--link-log".into(),
        log.to_string_lossy().into_owned(),
    ];
    if let Some(img) = eeprom {
        args.push("--eeprom-in".into());
        args.push(write_file(&dir, "eeprom.bin", img));
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let stdout = run_harness(chip, seconds, &args);
    let (msgs, errors) = decode_link_log(&log);
    assert_eq!(
        errors, 0,
        "{chip}: pymavlink could not decode some link bytes"
    );
    Run { stdout, msgs }
}

/// Time (s) of the first sample at or above `alt_m`.
fn first_at_or_above(track: &Track, alt_m: f64) -> f64 {
    track
        .samples
        .iter()
        .find(|s| s.alt_m >= alt_m)
        .map(|s| s.t_s)
        .expect("track reaches it")
}

#[test]
fn altitude_triggered_cut_down_drives_the_relay_pin_with_default_parameters() {
    // Launch site at 30 300 m (first fix = home), climb at 40 m/s through CUT_ALT_M = 30 480 m;
    // the relay holds for RELAY_S = 8 s.
    let track = Track::start(LAT0, LON0, 30_300.0)
        .fly(3, 0.0, 0.0, 0.0)
        .until_alt(30_560.0, 40.0, 90.0, 10.0)
        .fly(8, -60.0, 90.0, 10.0);
    let t_cut = first_at_or_above(&track, 30_480.0);
    for chip in CHIPS {
        let run = fly(chip, "cutdown", &track, None, track.now().t_s + 1.0);
        let edges = pin_edges(&run.stdout, "cutdown");
        let rises: Vec<f64> = edges.iter().filter(|e| e.1 == 1).map(|e| e.0).collect();
        assert_eq!(rises.len(), 1, "{chip}: cut-down relay edges {edges:?}");
        let t_on = rises[0];
        assert!(
            (t_cut..t_cut + 1.0).contains(&t_on),
            "{chip}: relay on at {t_on:.2} s, the fix at {t_cut} s crossed the cut-down altitude"
        );
        // RELAY_S = 8 s energised, then off.
        let t_off = edges
            .iter()
            .find(|e| e.1 == 0 && e.0 > t_on)
            .map(|e| e.0)
            .expect("relay released");
        assert!(
            (t_off - t_on - 8.0).abs() < 0.1,
            "{chip}: relay on for {:.2} s",
            t_off - t_on
        );
        assert!(
            pin_edges(&run.stdout, "deploy").iter().all(|e| e.1 == 0),
            "{chip}: deploy relay fired"
        );
        let texts = status_texts(&run.msgs);
        let release = texts.iter().find(|(_, t)| t.starts_with("PHASE RELEASE"));
        assert_eq!(
            release.map(|(_, t)| t.as_str()),
            Some("PHASE RELEASE: cut-down altitude"),
            "{chip}: {texts:?}"
        );
        assert!(
            texts.iter().any(|(_, t)| t == "PHASE ASCENT: climbing"),
            "{chip}: {texts:?}"
        );
    }
}

/// A quick flight (with `quick_flight_params`): CONTROL after about 20 s, then gliding north
/// at 8 m/s, sinking 5 m/s.
fn quick_descent(secs_in_control: u32) -> Track {
    Track::start(LAT0, LON0, 100.0)
        .fly(2, 0.0, 0.0, 0.0)
        .until_alt(700.0, 100.0, 0.0, 0.0)
        .until_alt(480.0, -30.0, 0.0, 2.0)
        .fly(3 + secs_in_control, -5.0, 0.0, 8.0)
}

/// Index of the first sample under canopy (below 480 m after the peak).
fn canopy_start(track: &Track) -> usize {
    let peak = (0..track.samples.len())
        .max_by(|&a, &b| track.samples[a].alt_m.total_cmp(&track.samples[b].alt_m))
        .expect("samples");
    (peak..track.samples.len())
        .find(|&i| track.samples[i].alt_m < 480.0)
        .expect("under canopy")
}

/// Home `bearing_deg` off the nose, 3 km from where the control phase starts.
fn home_at_bearing(track: &Track, bearing_deg: f64) -> Waypoint {
    let start = &track.samples[canopy_start(track)];
    let b = bearing_deg.to_radians();
    let (lat, lon) = offset(
        start.lat_deg,
        start.lon_deg,
        3000.0 * b.cos(),
        3000.0 * b.sin(),
    );
    Waypoint {
        pos: GeoPoint::from_deg(lat, lon),
        alt_m: 0.0,
    }
}

/// Initial great-circle bearing in f64, written out independently of the firmware's f32 code.
fn bearing_deg(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let (p1, p2, dl) = (
        lat1.to_radians(),
        lat2.to_radians(),
        (lon2 - lon1).to_radians(),
    );
    let y = dl.sin() * p2.cos();
    let x = p1.cos() * p2.sin() - p1.sin() * p2.cos() * dl.cos();
    y.atan2(x).to_degrees().rem_euclid(360.0)
}

#[test]
fn steering_pulse_turns_toward_a_target_right_or_left_of_the_course() {
    // Heading north with home about 30° right (then left) of the nose: Kp 0.35 · 30° = 10.5° of
    // the 25° full scale → about 210 µs either side of the 1500 µs trim. The exact expectation
    // comes from the last fix's position.
    let track = quick_descent(8);
    let last = *track.samples.last().expect("samples");
    let t_check = last.t_s + 0.9;
    for bearing in [30.0, -30.0] {
        let home = home_at_bearing(&track, bearing);
        let err = (bearing_deg(
            last.lat_deg,
            last.lon_deg,
            home.pos.lat_deg(),
            home.pos.lon_deg(),
        ) + 180.0)
            .rem_euclid(360.0)
            - 180.0;
        let want_us = (1500.0 + 500.0 * (0.35 * err).clamp(-25.0, 25.0) / 25.0).round() as i64;
        assert!(
            (want_us - 1500).abs() > 150,
            "the scenario must ask for a clear turn"
        );
        let image = eeprom_image(&quick_flight_params(), Some(home), &[]);
        for chip in CHIPS {
            let run = fly(chip, "steer", &track, Some(&image.0), track.now().t_s + 0.5);
            let texts = status_texts(&run.msgs);
            assert!(
                texts.iter().any(|(_, t)| t == "PHASE CONTROL: canopy open"),
                "{chip}: {texts:?}"
            );
            let us = pwm_at(&run.stdout, t_check);
            assert!(
                (us - want_us).abs() <= 2,
                "{chip}: home {err:.2}° off the nose gave {us} µs, want {want_us}"
            );
            // Before the canopy opened the servo sat at trim.
            assert_eq!(pwm_at(&run.stdout, 3.0), 1500, "{chip}");
        }
    }
}

#[test]
fn a_corrupted_mission_in_eeprom_falls_back_to_flying_home() {
    // Home 60° right of the nose, the mission's waypoints 60° left: the turn tells which is flown.
    let track = quick_descent(6);
    let home = home_at_bearing(&track, 60.0);
    let wp = home_at_bearing(&track, -60.0);
    let mission = [Waypoint { alt_m: 200.0, ..wp }, wp];
    let good = eeprom_image(&quick_flight_params(), Some(home), &mission);
    let mut corrupt = good.clone();
    corrupt.0[0x100 + 8 + 5] ^= 0x20; // one bit of the first waypoint's latitude (slot A)
    let t_check = track.now().t_s - 1.0;
    for chip in CHIPS {
        let run = fly(
            chip,
            "mission-good",
            &track,
            Some(&good.0),
            track.now().t_s + 0.5,
        );
        assert!(
            pwm_at(&run.stdout, t_check) < 1400,
            "{chip}: a valid mission turns left"
        );
        let current = run
            .msgs
            .iter()
            .rev()
            .find(|m| m.kind == "MISSION_CURRENT")
            .expect("MISSION_CURRENT");
        assert_eq!(current.fields["total"], 2, "{chip}");

        let run = fly(
            chip,
            "mission-corrupt",
            &track,
            Some(&corrupt.0),
            track.now().t_s + 0.5,
        );
        assert!(
            pwm_at(&run.stdout, t_check) > 1600,
            "{chip}: the fallback turns right, toward home"
        );
        let texts = status_texts(&run.msgs);
        assert!(
            texts
                .iter()
                .any(|(_, t)| t == "NO VALID MISSION: flying to home"),
            "{chip}: {texts:?}"
        );
        let current = run
            .msgs
            .iter()
            .rev()
            .find(|m| m.kind == "MISSION_CURRENT")
            .expect("MISSION_CURRENT");
        assert_eq!(current.fields["total"], 0, "{chip}");
    }
}

#[test]
fn a_blank_eeprom_says_it_has_neither_mission_nor_home_then_takes_the_first_fix() {
    let track = Track::start(LAT0, LON0, 300.0).fly(2, 0.0, 0.0, 0.0);
    let run = fly("atmega1280", "blank", &track, None, 2.5);
    let texts: Vec<String> = status_texts(&run.msgs)
        .into_iter()
        .map(|(_, t)| t)
        .collect();
    let no_home = texts
        .iter()
        .position(|t| t == "NO MISSION, NO HOME: home = first fix");
    let home_set = texts.iter().position(|t| t == "HOME SET");
    assert!(
        matches!((no_home, home_set), (Some(a), Some(b)) if a < b),
        "{texts:?}"
    );
}

#[test]
fn a_frozen_altitude_and_corrupted_sentences_are_counted_and_never_flown_on() {
    // Like the EM-406A on ASTRO-15: the altitude sticks at 23 735 m while the payload still
    // moves. Two sentences also arrive with a flipped character.
    let track = Track::start(LAT0, LON0, 23_600.0)
        .fly(2, 0.0, 0.0, 0.0)
        .until_alt(23_735.0, 50.0, 90.0, 10.0)
        .fly(16, 0.0, 90.0, 10.0);
    let mut gps = gps_file(&track.samples);
    for n in [4, 7] {
        // Corrupt the n-th GGA line's altitude digits, leaving its checksum as it was.
        let start = gps.match_indices("GPGGA").nth(n).expect("enough fixes").0;
        let at = start + gps[start..].find(",M,").expect("altitude field") - 3;
        gps.replace_range(at..at + 1, "7");
    }
    for chip in CHIPS {
        let dir = scratch(&format!("gps-faults-{chip}"));
        let gps_path = write_file(&dir, "gps.txt", gps.as_bytes());
        let log = dir.join("link.log");
        let log_s = log.to_string_lossy().into_owned();
        let stdout = run_harness(
            chip,
            track.now().t_s + 1.5,
            &["--gps", &gps_path, "--link-log", &log_s],
        );
        let (msgs, errors) = decode_link_log(&log);
        assert_eq!(errors, 0);
        let texts = status_texts(&msgs);
        let frozen_at = texts
            .iter()
            .find(|(_, t)| t == "GPS FIX REFUSED: frozen altitude")
            .map(|(t, _)| *t)
            .unwrap_or_else(|| panic!("{chip}: no frozen-altitude report in {texts:?}"));
        let sys = msgs
            .iter()
            .rev()
            .find(|m| m.kind == "SYS_STATUS")
            .expect("SYS_STATUS");
        assert_eq!(sys.fields["errors_count1"], 2, "{chip}: bad NMEA checksums");
        assert!(
            sys.fields["errors_count2"].as_u64().unwrap_or(0) >= 3,
            "{chip}: refused fixes"
        );
        // After the freeze is detected the reported position no longer advances.
        let positions: Vec<u64> = msgs
            .iter()
            .filter(|m| m.kind == "GLOBAL_POSITION_INT" && m.t_us / 1e6 > frozen_at + 1.5)
            .map(|m| m.fields["time_boot_ms"].as_u64().unwrap_or(0))
            .collect();
        assert!(positions.len() >= 2, "{chip}");
        assert!(
            positions.windows(2).all(|w| w[0] == w[1]),
            "{chip}: a refused fix was used: {positions:?}"
        );
        // In ASCENT the servo stays neutral and nothing is released.
        assert!(
            pwm_changes(&stdout).iter().all(|&(_, us)| us == 1500),
            "{chip}"
        );
        assert!(
            pin_edges(&stdout, "cutdown").iter().all(|e| e.1 == 0),
            "{chip}"
        );
        let hb = msgs
            .iter()
            .rev()
            .find(|m| m.kind == "HEARTBEAT")
            .expect("HEARTBEAT");
        assert_eq!(
            hb.fields["custom_mode"], 1,
            "{chip}: still ASCENT (phase 1)"
        );
    }
}

/// A balloon that bursts at 1200 m (the cut-down altitude is never reached) and falls at
/// 50 m/s to 450 m: the EEPROM image, the track, and the time of the peak.
fn burst_at_1200_m() -> (RamEeprom, Track, f64) {
    let mut params = quick_flight_params();
    params
        .set(homeward_firmware::params::Param::CutAltM, 30_000.0)
        .expect("in range");
    let image = eeprom_image(&params, None, &[]);
    let track = Track::start(LAT0, LON0, 100.0)
        .fly(2, 0.0, 0.0, 0.0)
        .until_alt(1200.0, 100.0, 0.0, 5.0)
        .until_alt(450.0, -50.0, 0.0, 5.0);
    let t_peak = track
        .samples
        .iter()
        .max_by(|a, b| a.alt_m.total_cmp(&b.alt_m))
        .expect("peak")
        .t_s;
    (image, track, t_peak)
}

#[test]
fn a_burst_fires_the_cut_down_and_the_parafoil_deploys_at_the_deployment_altitude() {
    // The cut-down altitude is never reached: the balloon bursts at 1200 m and the payload
    // falls at 50 m/s. Sustained sink for BURST_S = 2 s → RELEASE (relay), then DEPLOY at 500 m.
    let (image, track, t_peak) = burst_at_1200_m();
    let t_deploy = track
        .samples
        .iter()
        .find(|s| s.t_s > t_peak && s.alt_m <= 500.0)
        .expect("deploys")
        .t_s;

    for chip in CHIPS {
        let run = fly(chip, "burst", &track, Some(&image.0), track.now().t_s + 0.5);
        let texts: Vec<String> = status_texts(&run.msgs)
            .into_iter()
            .map(|(_, t)| t)
            .collect();
        let release = texts
            .iter()
            .position(|t| t == "PHASE RELEASE: burst: sustained descent");
        let deploy = texts
            .iter()
            .position(|t| t == "PHASE DEPLOY: deployment altitude");
        assert!(
            matches!((release, deploy), (Some(r), Some(d)) if r < d),
            "{chip}: {texts:?}"
        );
        let cut = pin_edges(&run.stdout, "cutdown");
        let t_cut = cut
            .iter()
            .find(|e| e.1 == 1)
            .map(|e| e.0)
            .expect("cut-down relay fired");
        // The first sinking fix comes 1 s after the peak; 2 s later the sink has been sustained.
        assert!(
            (t_peak + 3.0..t_peak + 4.0).contains(&t_cut),
            "{chip}: cut-down at {t_cut:.2} s, peak at {t_peak} s"
        );
        let dep = pin_edges(&run.stdout, "deploy");
        let t_dep = dep
            .iter()
            .find(|e| e.1 == 1)
            .map(|e| e.0)
            .expect("deploy relay fired");
        assert!(
            (t_deploy..t_deploy + 1.0).contains(&t_dep),
            "{chip}: deploy at {t_dep:.2} s, fix at {t_deploy} s"
        );
    }
}

/// Seconds of the day of an NMEA "HHMMSS.ss" time field.
fn nmea_day_s(field: &str) -> u32 {
    let hms: u32 = field
        .split('.')
        .next()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    hms / 10000 * 3600 + hms / 100 % 100 * 60 + hms % 100
}

#[test]
fn the_recorded_burst_of_a_real_balloon_flight_fires_the_cut_down_relay() {
    // EOSS-322-22 (../shared/data/flights): the minute before and 40 s after its burst at
    // 28 076 m, replayed at the recorded 1 Hz into USART1 with default parameters.
    let data = std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| repo_root().join("../shared/data"));
    let path = data.join("flights/EOSS-322-22.nmea");
    let nmea = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let gga_alt = |l: &str| l.split(',').nth(9).and_then(|a| a.parse::<f64>().ok());
    let (t_burst, _) = nmea
        .lines()
        .filter(|l| l.starts_with("$GPGGA"))
        .filter_map(|l| Some((nmea_day_s(l.split(',').nth(1)?), gga_alt(l)?)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a peak");
    let t0 = t_burst - 60;
    let mut feed = String::new();
    for l in nmea.lines() {
        let t = nmea_day_s(l.split(',').nth(1).unwrap_or("0"));
        if (t0..t_burst + 40).contains(&t) {
            feed.push_str(&format!("{} {l}\n", (t - t0) * 1000 + 100));
        }
    }
    for chip in CHIPS {
        let dir = scratch(&format!("eoss-burst-{chip}"));
        let gps = write_file(&dir, "gps.txt", feed.as_bytes());
        let stdout = run_harness(chip, 101.0, &["--gps", &gps]);
        let rises: Vec<f64> = pin_edges(&stdout, "cutdown")
            .iter()
            .filter(|e| e.1 == 1)
            .map(|e| e.0)
            .collect();
        assert_eq!(rises.len(), 1, "{chip}: {rises:?}");
        let after_burst_s = rises[0] - 60.0;
        assert!(
            (5.0..13.0).contains(&after_burst_s),
            "{chip}: relay {after_burst_s:.1} s after the recorded burst"
        );
        assert!(
            pin_edges(&stdout, "deploy").iter().all(|e| e.1 == 0),
            "{chip}: deployed at altitude"
        );
    }
}

#[test]
fn passing_a_waypoint_sequences_to_the_next_and_steers_for_it() {
    // Gliding north: waypoint 0 lies on the track 4 s into CONTROL, waypoint 1 (the target)
    // 3 km east of it. Before wp0 the nose points at it (trim); after, a right turn.
    let track = quick_descent(10);
    let control = canopy_start(&track) + 4;
    let s0 = track.samples[control + 4];
    let wp0 = Waypoint {
        pos: GeoPoint::from_deg(s0.lat_deg, s0.lon_deg),
        alt_m: 0.0,
    };
    let (lat1, lon1) = offset(s0.lat_deg, s0.lon_deg, 0.0, 3000.0);
    let wp1 = Waypoint {
        pos: GeoPoint::from_deg(lat1, lon1),
        alt_m: 0.0,
    };
    let image = eeprom_image(&quick_flight_params(), None, &[wp0, wp1]);
    // The first fix inside the 15.24 m capture radius (flat-Earth distance, ample at 15 m).
    let t_capture = track
        .samples
        .iter()
        .find(|s| {
            let dn = (s.lat_deg - s0.lat_deg) * support::nmea::M_PER_DEG;
            let de =
                (s.lon_deg - s0.lon_deg) * support::nmea::M_PER_DEG * s0.lat_deg.to_radians().cos();
            dn.hypot(de) <= 15.24
        })
        .expect("passes wp0")
        .t_s;
    for chip in CHIPS {
        let run = fly(
            chip,
            "sequence",
            &track,
            Some(&image.0),
            track.now().t_s + 0.5,
        );
        let reached: Vec<&Decoded> = run
            .msgs
            .iter()
            .filter(|m| m.kind == "MISSION_ITEM_REACHED")
            .collect();
        assert_eq!(reached.len(), 1, "{chip}");
        assert_eq!(reached[0].fields["seq"], 0, "{chip}");
        let t_reached = reached[0].t_us / 1e6;
        assert!(
            (t_capture..t_capture + 1.0).contains(&t_reached),
            "{chip}: reached at {t_reached:.2} s"
        );
        let current = run
            .msgs
            .iter()
            .rev()
            .find(|m| m.kind == "MISSION_CURRENT")
            .expect("MISSION_CURRENT");
        assert_eq!(
            (
                current.fields["seq"].as_u64(),
                current.fields["total"].as_u64()
            ),
            (Some(1), Some(2)),
            "{chip}"
        );
        let before = pwm_at(&run.stdout, t_capture - 0.2);
        let after = pwm_at(&run.stdout, track.now().t_s);
        assert!(
            (before - 1500).abs() <= 3,
            "{chip}: heading for wp0 gave {before} µs"
        );
        assert_eq!(after, 2000, "{chip}: wp1 is 90° right: full right turn");
    }
}

#[test]
fn a_reset_during_free_fall_resumes_it_and_still_deploys_at_the_deployment_altitude() {
    let (image, track, t_peak) = burst_at_1200_m();
    // Power is lost 7 s after the burst (FREE_FALL since about 4 s) and comes back at once.
    let t_reset = t_peak + 7.0;
    let (before, after): (Vec<Sample>, Vec<Sample>) =
        track.samples.iter().partition(|s| s.t_s < t_reset);
    let after: Vec<_> = after
        .into_iter()
        .map(|s| Sample {
            t_s: s.t_s - t_reset,
            ..s
        })
        .collect();
    let t_deploy = after
        .iter()
        .find(|s| s.alt_m <= 500.0)
        .expect("deploys")
        .t_s;
    for chip in CHIPS {
        let dir = scratch(&format!("reset-{chip}"));
        let ee_in = write_file(&dir, "eeprom-in.bin", &image.0);
        let ee_mid = dir.join("eeprom-mid.bin").to_string_lossy().into_owned();
        let gps1 = write_file(&dir, "gps1.txt", gps_file(&before).as_bytes());
        let first = run_harness(
            chip,
            t_reset,
            &[
                "--gps",
                &gps1,
                "--eeprom-in",
                &ee_in,
                "--eeprom-out",
                &ee_mid,
            ],
        );
        assert!(
            pin_edges(&first, "deploy").iter().all(|e| e.1 == 0),
            "{chip}: deployed before the reset"
        );

        let gps2 = write_file(&dir, "gps2.txt", gps_file(&after).as_bytes());
        let log = dir.join("link.log");
        let log_s = log.to_string_lossy().into_owned();
        let second = run_harness(
            chip,
            after.last().expect("samples").t_s + 1.5,
            &["--gps", &gps2, "--eeprom-in", &ee_mid, "--link-log", &log_s],
        );
        let (msgs, _) = decode_link_log(&log);
        let texts: Vec<String> = status_texts(&msgs).into_iter().map(|(_, t)| t).collect();
        assert!(
            texts.iter().any(|t| t == "RESUMED FREE_FALL after a reset"),
            "{chip}: {texts:?}"
        );
        let t_dep = pin_edges(&second, "deploy")
            .iter()
            .find(|e| e.1 == 1)
            .map(|e| e.0)
            .unwrap_or_else(|| panic!("{chip}: no deploy after the reset: {texts:?}"));
        assert!(
            (t_deploy..t_deploy + 1.0).contains(&t_dep),
            "{chip}: deploy at {t_dep:.2} s, fix at {t_deploy} s"
        );
        assert!(
            pin_edges(&second, "cutdown").iter().all(|e| e.1 == 0),
            "{chip}: cut-down fired again"
        );
    }
}
