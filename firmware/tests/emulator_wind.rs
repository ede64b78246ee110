//! The AVR build estimates the wind from GPS ground velocity alone: fed the descent bench (a
//! canopy circling at 10°/s, 12 m/s through the air, in a 4 m/s wind toward the east), its
//! WIND_COV telemetry, decoded by pymavlink, converges on that wind.

mod support;

use support::*;

#[test]
fn the_avr_wind_estimate_converges_on_the_bench_descents_steady_wind() {
    let sim = repo_root().join("firmware/sim");
    let path = |name: &str| sim.join(name).to_string_lossy().into_owned();
    for chip in CHIPS {
        let dir = scratch(&format!("wind-{chip}"));
        let log = dir.join("link.log");
        let log_s = log.to_string_lossy().into_owned();
        run_harness(
            chip,
            31.0,
            &[
                "--gps",
                &path("bench-descent-nmea.txt"),
                "--eeprom-in",
                &path("bench-descent-eeprom.bin"),
                "--link-log",
                &log_s,
            ],
        );
        let (msgs, errors) = decode_link_log(&log);
        assert_eq!(errors, 0, "{chip}: undecodable link bytes");
        let winds: Vec<(f64, f64)> = msgs
            .iter()
            .filter(|m| m.kind == "WIND_COV")
            .map(|m| {
                (
                    m.fields["wind_x"].as_f64().unwrap_or(f64::NAN),
                    m.fields["wind_y"].as_f64().unwrap_or(f64::NAN),
                )
            })
            .collect();
        println!("{chip}: WIND_COV {winds:?}");
        let &(north, east) = winds
            .last()
            .unwrap_or_else(|| panic!("{chip}: no WIND_COV"));
        // The bench's fixes carry speed to 0.1 kn and course to 0.1°: a few cm/s.
        assert!(
            north.abs() < 0.3 && (east - 4.0).abs() < 0.3,
            "{chip}: wind {north:.2} N, {east:.2} E"
        );
    }
}
