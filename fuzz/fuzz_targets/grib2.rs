//! GRIB2 (a GFS forecast file) as `--wind`, `wind fetch` and the forecast watcher read it.
#![no_main]
use homeward_planner::wind::gfs::GfsWind;
use homeward_planner::wind::WindField;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(g) = GfsWind::from_grib2(data) {
        let _ = g.wind_at(0.0, 28.6, -81.7, 5000.0);
    }
});
