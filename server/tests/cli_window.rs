//! `homeward window` on the real GFS 0.5° forecast in shared/data (Florida, 2017-04-25/26,
//! four forecast hours): every launch time planned through the time-varying field.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// The Florida scenario on the GFS file, written where the CLI can read it.
fn scenario(dir: &Path) -> PathBuf {
    let text = format!(
        "{}[wind]\nsource = \"file\"\nformat = \"gfs\"\npath = {:?}\n",
        support::florida_scenario_without_wind(),
        support::florida_gfs().to_string_lossy()
    );
    let path = dir.join("florida.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `homeward window SCENARIO --from FROM --to TO EXTRA…`.
fn window(scenario: &Path, from: &str, to: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "window",
        scenario.to_str().unwrap(),
        "--from",
        from,
        "--to",
        to,
    ];
    args.extend_from_slice(extra);
    homeward(&args)
}

fn homeward(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_homeward"))
        .args(args)
        .output()
        .expect("run the homeward binary")
}

#[test]
fn every_launch_hour_is_planned_on_its_own_forecast_time() {
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(dir.path());
    let out = window(
        &s,
        "2017-04-25T18:00:00Z",
        "2017-04-26T03:00:00Z",
        &["--step", "1h", "--json"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let entries = doc.as_array().expect("one object per launch time");
    assert_eq!(entries.len(), 10);
    assert_eq!(entries[0]["launch_time"], "2017-04-25T18:00:00Z");
    assert_eq!(entries[9]["launch_time"], "2017-04-26T03:00:00Z");
    let mut burst_lons = Vec::new();
    for e in entries {
        for key in [
            "launch_time",
            "reachable",
            "margin_m",
            "burst",
            "deployment",
        ] {
            assert!(e.get(key).is_some(), "{key} missing in {e}");
        }
        let reachable = e["reachable"].as_bool().unwrap();
        if let Some(lon) = e["burst"]["lon_deg"].as_f64() {
            burst_lons.push(lon);
        }
        match e["margin_m"].as_f64() {
            Some(m) => {
                // Inside the robust region means a positive margin and a guided plan;
                // outside, a negative margin and the nearest point the payload can reach.
                assert_eq!(reachable, m >= -1.0, "{e}");
                assert_eq!(reachable, e["guided_miss_m"].is_number(), "{e}");
                assert_eq!(!reachable, e["nearest_reachable"].is_object(), "{e}");
            }
            // No region: the hour could not be planned, and says why.
            None => assert!(!reachable && e["error"].is_string(), "{e}"),
        }
    }
    // The field changes with time: the bursts of the hours are not one point.
    let spread = burst_lons.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - burst_lons.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(burst_lons.len() >= 5 && spread > 0.05, "{burst_lons:?}");
}

#[test]
fn a_window_outside_the_forecast_names_the_hours_it_has() {
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(dir.path());
    let out = window(&s, "2017-04-26T00:00:00Z", "2017-04-27T00:00:00Z", &[]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("2017-04-26T04:00:00Z is outside the forecast")
            && err.contains("+36, +39, +42, +45"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "one clear line: {err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn a_scenario_without_a_forecast_is_told_what_to_give() {
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../planner/scenarios/example.toml");
    let out = window(
        &example,
        "2017-04-26T00:00:00Z",
        "2017-04-26T03:00:00Z",
        &[],
    );
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--wind FILE.grib2"), "{err}");
}
