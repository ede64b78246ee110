//! Wind files in text: the wind CSV, the wind table and a University of Wyoming sounding
//! (the first byte picks which), and the NMEA track the ascent winds come from.
#![no_main]
use homeward_planner::scenario::{parse_wind_file, WindFormat};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let formats = [
        WindFormat::Csv,
        WindFormat::Table,
        WindFormat::Wyoming,
        WindFormat::Nmea,
    ];
    let Some((format, rest)) = homeward_fuzz::pick(data, &formats) else {
        return;
    };
    if let Ok(w) = parse_wind_file(format, rest, None) {
        let _ = w.wind_at(0.0, 40.0, -104.0, 5000.0);
    }
});
