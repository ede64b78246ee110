//! Scenario TOML as `homeward predict/plan` and `POST /api/plan` read it, and the launch
//! time in it.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = text.parse::<homeward_planner::scenario::Scenario>();
    let _ = homeward_planner::scenario::parse_launch_time(&text);
});
