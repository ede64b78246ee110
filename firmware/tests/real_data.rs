//! The firmware's NMEA front end and flight phases on real recordings (`../shared/data`, read
//! in place; override the folder with HOMEWARD_SHARED_DATA):
//! - the AeroRust `nmea` crate's aircraft log, against that crate's expected sentence types;
//! - a u-blox M8 capture with binary UBX frames mixed in, against gpsd's decoded fixes;
//! - two EOSS balloon flights (launch → burst near 28 km → parachute descent → landing), whose
//!   phase transitions are checked against times computed from the flights' CSV logs.

use std::path::PathBuf;

use homeward_firmware::autopilot::{Autopilot, Event};
use homeward_firmware::gps::{Gps, GpsEvent};
use homeward_firmware::nmea::{parse, NmeaError, Sentence};
use homeward_firmware::params::Params;
use homeward_firmware::phase::{Phase, Reason};
use homeward_firmware::storage::RamEeprom;

fn shared_data() -> PathBuf {
    std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"))
}

fn read(rel: &str) -> String {
    let p = shared_data().join(rel);
    std::fs::read_to_string(&p)
        .unwrap_or_else(|e| panic!("{}: {e} (set HOMEWARD_SHARED_DATA)", p.display()))
}

#[test]
fn parses_every_gga_rmc_and_vtg_of_a_real_aircraft_log_like_the_nmea_crate() {
    let log = read("nmea/aircraft-descent/nmea1.log");
    let expected = read("nmea/aircraft-descent/nmea1.log.expected");
    let mut counts = [0usize; 3];
    for (i, (line, want)) in log.lines().zip(expected.lines()).enumerate() {
        let body = line
            .trim_end()
            .strip_prefix('$')
            .unwrap_or_else(|| panic!("line {}: no $", i + 1));
        let got = parse(body.as_bytes());
        match (want, got) {
            ("GGA", Ok(Sentence::Gga(_))) => counts[0] += 1,
            ("RMC", Ok(Sentence::Rmc(_))) => counts[1] += 1,
            ("VTG", Ok(Sentence::Vtg(_))) => counts[2] += 1,
            ("GSA" | "GSV", Err(NmeaError::Unsupported)) => {}
            (want, got) => panic!("line {}: expected {want}, got {got:?}: {line}", i + 1),
        }
    }
    assert_eq!(counts, [1307, 1307, 1307]);
}

#[test]
fn finds_every_fix_of_a_ublox_stream_mixed_with_binary_frames_as_gpsd_does() {
    let path = shared_data().join("nmea/receivers-gpsd/ublox-8.log");
    let raw = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let chk = read("nmea/receivers-gpsd/ublox-8.log.chk");
    // gpsd's 3D fixes, by time of day.
    let mut gpsd = std::collections::HashMap::new();
    for line in chk
        .lines()
        .filter(|l| l.starts_with(r#"{"class":"TPV","mode":3"#))
    {
        let v: serde_json::Value = serde_json::from_str(line).expect("gpsd JSON");
        let time = v["time"].as_str().expect("time");
        gpsd.insert(
            day_s(&time[11..19]),
            (v["lat"].as_f64(), v["lon"].as_f64(), v["altMSL"].as_f64()),
        );
    }
    let p = Params::defaults();
    let mut gps = Gps::new();
    let mut fixes = 0;
    for (i, &b) in raw.iter().enumerate() {
        let now_ms = (i as u64 * 10_000 / 9600) as u32; // the byte's arrival at 9600 baud, 8N1
        if let Some(GpsEvent::Accepted(f)) = gps.push(b, now_ms, &p) {
            let t = f.utc_ms / 1000;
            let (lat, lon, alt) = gpsd
                .get(&t)
                .copied()
                .unwrap_or_else(|| panic!("gpsd has no fix at {t} s"));
            assert!(
                (f.pos.lat_deg() - lat.expect("lat")).abs() < 2e-7,
                "lat at {t}"
            );
            assert!(
                (f.pos.lon_deg() - lon.expect("lon")).abs() < 2e-7,
                "lon at {t}"
            );
            assert!(
                (f.alt_m as f64 - alt.expect("alt")).abs() < 0.01,
                "alt at {t}"
            );
            fixes += 1;
        }
    }
    assert_eq!(fixes, 72, "one per GGA epoch");
}

/// Seconds of the day of an "HH:MM:SS" or "HHMMSS.ss" time.
fn day_s(t: &str) -> u32 {
    let d: Vec<u32> = t
        .split([':', '.'])
        .map(|x| x.parse().unwrap_or(0))
        .collect();
    if t.contains(':') {
        d[0] * 3600 + d[1] * 60 + d[2]
    } else {
        let hms = d[0];
        hms / 10000 * 3600 + hms / 100 % 100 * 60 + hms % 100
    }
}

/// (time s of day, GPS altitude m) per CSV row.
fn csv_altitudes(csv: &str) -> Vec<(u32, f64)> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines
        .next()
        .expect("header")
        .trim_start_matches('\u{feff}')
        .split(',')
        .collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let (t, alt) = (col("Time"), col("GPS altitude"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                day_s(f[t]),
                f[alt].parse::<f64>().expect("altitude in ft") * 0.3048,
            )
        })
        .collect()
}

/// Flies the NMEA log through the autopilot (the clock follows the sentences' UTC) and
/// returns every phase transition with its time of day.
fn fly(nmea: &str) -> (Vec<(u32, Phase, Reason)>, Autopilot) {
    let mut e = RamEeprom::default();
    let mut ap = Autopilot::boot(&mut e);
    let mut out = Vec::new();
    let t0 = nmea
        .lines()
        .next()
        .map(|l| day_s(l.split(',').nth(1).unwrap_or("0")))
        .unwrap_or(0);
    for line in nmea.lines() {
        let t = day_s(line.split(',').nth(1).unwrap_or("0"));
        let now_ms = (t - t0) * 1000;
        for &b in line.as_bytes().iter().chain(b"\r\n") {
            if let Some(ev) = ap.gps_byte(b, now_ms) {
                ap.on_gps_event(ev);
            }
        }
        ap.tick(now_ms, &mut e);
        while let Some(ev) = ap.events.pop() {
            if let Event::Phase(tr) = ev {
                out.push((t, tr.to, tr.reason));
            }
        }
    }
    (out, ap)
}

fn check_flight(name: &str) {
    let (transitions, ap) = fly(&read(&format!("flights/{name}.nmea")));
    let alts = csv_altitudes(&read(&format!("flights/{name}.csv")));
    let at = |phase: Phase| {
        transitions
            .iter()
            .find(|t| t.1 == phase)
            .copied()
            .unwrap_or_else(|| panic!("{name}: no {phase:?} in {transitions:?}"))
    };

    // Launch: 50 m (LAUNCH_CLIMB_M) above the lowest altitude seen before it.
    let mut low = f64::MAX;
    let launch = alts
        .iter()
        .find(|&&(_, a)| {
            low = low.min(a);
            a >= low + 50.0
        })
        .expect("launch")
        .0;
    let ascent = at(Phase::Ascent);
    assert!(
        ascent.0.abs_diff(launch) <= 2,
        "{name}: ASCENT at {} s, CSV launch at {launch} s",
        ascent.0
    );

    // Burst: the highest fix; 5 s of sink ≥ 5 m/s follow within a few seconds.
    let (t_burst, _) = alts
        .iter()
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("peak");
    let release = at(Phase::Release);
    assert_eq!(release.2, Reason::Burst, "{name}");
    assert!(
        (t_burst + 5..=t_burst + 12).contains(&release.0),
        "{name}: RELEASE at {}, burst at {t_burst}",
        release.0
    );
    assert!(at(Phase::FreeFall).0 > release.0, "{name}");

    // Deploy: the first fix after burst at or below DEPLOY_ALT_M = 15 240 m.
    let t_deploy = alts
        .iter()
        .find(|&&(t, a)| t > t_burst && a <= 15_240.0)
        .expect("deploy altitude")
        .0;
    let deploy = at(Phase::Deploy);
    assert_eq!(deploy.2, Reason::DeployAltitude, "{name}");
    assert!(
        deploy.0.abs_diff(t_deploy) <= 1,
        "{name}: DEPLOY at {}, CSV at {t_deploy}",
        deploy.0
    );

    // Landing: the logs end with minutes on the ground.
    assert_eq!(ap.phase(), Phase::Landed, "{name}: {transitions:?}");
    let (t_end, a_end) = *alts.last().expect("rows");
    let t_ground = alts
        .iter()
        .rev()
        .take_while(|&&(_, a)| (a - a_end).abs() < 10.0)
        .last()
        .expect("on ground")
        .0;
    let landed = at(Phase::Landed);
    assert!(
        landed.0 >= t_ground && landed.0 <= t_end,
        "{name}: LANDED at {}, on the ground from {t_ground}",
        landed.0
    );
    assert_eq!(ap.gps.counters.bad_checksum, 0, "{name}");
}

#[test]
fn detects_launch_burst_deployment_altitude_and_landing_in_real_balloon_flight_eoss_322() {
    check_flight("EOSS-322-22");
}

#[test]
fn detects_launch_burst_deployment_altitude_and_landing_in_real_balloon_flight_eoss_340() {
    check_flight("EOSS-340-23");
}
