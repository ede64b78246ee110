//! A launch window of 24 launch times, each with its robust landing region (issue 17 goal:
//! ≤ 1 s), on the real GFS 0.5° file in `../shared/data` (read in place). The file holds
//! 9 hours (+36…+45 h), so the 24 launches are 22.5 min apart across it: the same work as
//! a 24-hour window at 1 h steps. The example scenario is moved under that grid and flown
//! with the thesis's full uncertainty set (162 cases) and, as a team would, a smaller one.

use std::hint::black_box;
use std::path::PathBuf;
use std::str::FromStr;

use criterion::{criterion_group, criterion_main, Criterion};
use homeward_planner::scenario::Scenario;
use homeward_planner::wind::gfs::GfsWind;
use homeward_planner::window::{launch_times, plan_window};

fn forecast() -> GfsWind {
    let root = std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"));
    let p = root.join("grib/gfs_0p50_2017_daytona_4times.grib2");
    let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    GfsWind::from_grib2(&bytes).expect("the file decodes")
}

fn florida(uncertainty: &str) -> Scenario {
    let example = include_str!("../scenarios/example.toml");
    let head = &example[..example.find("[wind]").expect("a [wind] table")];
    let moved = head
        .replace("lat_deg = 39.6082", "lat_deg = 28.60")
        .replace("lon_deg = -104.0414", "lon_deg = -82.40")
        .replace("alt_m = 1592.0", "alt_m = 20.0")
        .replace("lat_deg = 39.5450", "lat_deg = 28.66")
        .replace("lon_deg = -103.1630", "lon_deg = -81.70")
        .replace("alt_m = 1500.0", "alt_m = 10.0");
    // The wind is given to plan_window; the table only satisfies the scenario's syntax.
    Scenario::from_str(&format!(
        "{moved}[wind]\nsource = \"constant\"\nspeed_mps = 0.0\ndirection_deg = 0.0\n{uncertainty}"
    ))
    .expect("the scenario parses")
}

fn window(c: &mut Criterion) {
    let gfs = forecast();
    let start = gfs.run_unix_s() + 36 * 3600;
    let launches = launch_times(start, start + 23 * 1350, 1350);
    assert_eq!(launches.len(), 24);
    let team = "[uncertainty]\nwind_speed_mps = 1.0\nwind_direction_deg = 5.0\nstart_m = 500.0\n\
                airspeed_shortfall_mps = 0.5\nmargin_m = 100.0\n";
    for (name, s) in [("thesis_set", florida("")), ("team_set", florida(team))] {
        c.bench_function(&format!("launch_window_24/{name}"), |b| {
            b.iter(|| plan_window(black_box(&s), &gfs, gfs.run_unix_s(), &launches))
        });
    }
}

criterion_group!(benches, window);
criterion_main!(benches);
