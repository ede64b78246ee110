//! GRIB2 (a GFS forecast file) as `--wind`, `wind fetch` and the forecast watcher read it.
//! The grib crate panics on some malformed files; `GfsWind::from_grib2` catches those and
//! returns an error (its unit tests keep them), so a panic inside that crate unwinds here
//! instead of ending the run, which libFuzzer's hook would do for any panic.
#![no_main]
use homeward_planner::wind::gfs::GfsWind;
use homeward_planner::wind::WindField;
use libfuzzer_sys::fuzz_target;

fuzz_target!(
    init: {
        let fuzzer_hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let in_grib = info.location().is_some_and(|l| l.file().contains("/grib-"));
            if !in_grib {
                fuzzer_hook(info);
            }
        }));
    },
    |data: &[u8]| {
        if let Ok(g) = GfsWind::from_grib2(data) {
            let _ = g.wind_at(0.0, 28.6, -81.7, 5000.0);
        }
    }
);
