//! `homeward predict` and `homeward plan` on the example scenario and on the real EOSS
//! flight logs in shared/data.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

fn homeward(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_homeward"))
        .args(args)
        .output()
        .expect("run the homeward binary")
}

fn example() -> String {
    let p: PathBuf = [
        env!("CARGO_MANIFEST_DIR"),
        "..",
        "planner",
        "scenarios",
        "example.toml",
    ]
    .iter()
    .collect();
    p.to_string_lossy().into_owned()
}

fn shared_data(relative: &str) -> String {
    let root = std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"));
    root.join(relative).to_string_lossy().into_owned()
}

fn json_of(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "homeward failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

/// Stdout of a run that must succeed.
fn stdout_of(out: &Output) -> String {
    assert!(
        out.status.success(),
        "homeward failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn features_of_kind<'a>(doc: &'a Value, kind: &str) -> Vec<&'a Value> {
    doc["features"]
        .as_array()
        .expect("features")
        .iter()
        .filter(|f| f["properties"]["kind"] == kind)
        .collect()
}

#[test]
fn predict_json_is_a_feature_collection_with_burst_deployment_and_landing() {
    let doc = json_of(&homeward(&["predict", &example(), "--json"]));
    assert_eq!(doc["type"], "FeatureCollection");
    for kind in ["burst", "deployment", "landing"] {
        assert_eq!(features_of_kind(&doc, kind).len(), 1, "{kind}");
    }
    let stages: Vec<&str> = features_of_kind(&doc, "trajectory")
        .iter()
        .map(|f| f["properties"]["stage"].as_str().unwrap())
        .collect();
    assert_eq!(
        stages,
        ["ascent", "free_fall", "parafoil", "final_approach"]
    );
    let burst = features_of_kind(&doc, "burst")[0];
    assert!((burst["geometry"]["coordinates"][2].as_f64().unwrap() - 28_000.0).abs() < 1e-3);
    // Homing on the aim point upwind of the target, the spiral drifts onto it.
    assert!(doc["properties"]["miss_m"].as_f64().unwrap() < 60.0);
}

#[test]
fn predict_summary_names_burst_deployment_and_landing() {
    let out = homeward(&["predict", &example()]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for word in ["burst", "deployment", "landing", "miss"] {
        assert!(text.contains(word), "{word} missing from:\n{text}");
    }
}

#[test]
fn a_deployment_above_the_canopys_stability_ceiling_is_flagged_and_auto_stays_below() {
    // Automatic: the deployment is at or below the ceiling, and no warning.
    let doc = json_of(&homeward(&["predict", &example(), "--json"]));
    let ceiling = doc["properties"]["stability_ceiling_m"].as_f64().unwrap();
    let deploy = doc["properties"]["deploy_alt_m"].as_f64().unwrap();
    assert!(deploy <= ceiling + 1e-6, "{deploy} > {ceiling}");
    assert!(!stdout_of(&homeward(&["predict", &example()])).contains("warning"));
    // The team's own height above it is flown, with the warning.
    let dir = std::env::temp_dir().join(format!("homeward-cli-ceiling-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(example())
        .unwrap()
        .replace("deploy_alt_m = \"auto\"", "deploy_alt_m = 15000.0");
    let path = dir.join("high.toml");
    std::fs::write(&path, text).unwrap();
    let out = stdout_of(&homeward(&["predict", path.to_str().unwrap()]));
    assert!(
        out.contains("warning     deployment above the canopy's stability ceiling"),
        "{out}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plan_json_holds_robust_corridors_waypoints_and_a_mission_ending_on_the_target() {
    let doc = json_of(&homeward(&["plan", &example(), "--json"]));
    assert_eq!(doc["type"], "FeatureCollection");
    assert_eq!(doc["properties"]["scenario_count"], 162);
    let corridors = features_of_kind(&doc, "corridor");
    assert!(corridors.iter().any(|f| f["properties"]["robust"] == true));
    assert!(corridors.iter().all(|f| f["geometry"]["type"] == "Polygon"));
    let landing = features_of_kind(&doc, "landing");
    assert_eq!(landing.len(), 2, "nominal and robust landing regions");
    let ring = landing[0]["geometry"]["coordinates"][0].as_array().unwrap();
    assert_eq!(ring.first(), ring.last(), "closed ring");
    assert!(!features_of_kind(&doc, "waypoint").is_empty());
    assert!(!features_of_kind(&doc, "guided_path").is_empty());
    let mission = doc["properties"]["mission"].as_array().unwrap();
    let last = mission.last().unwrap();
    assert_eq!(last["alt_m"], 1500.0);
    assert!((last["lat_deg"].as_f64().unwrap() - 39.5450).abs() < 1e-9);
    assert!((last["lon_deg"].as_f64().unwrap() + 103.1630).abs() < 1e-9);
    let alts: Vec<f64> = mission
        .iter()
        .map(|m| m["alt_m"].as_f64().unwrap())
        .collect();
    assert!(alts.windows(2).all(|w| w[1] < w[0]), "{alts:?}");
}

#[test]
fn predict_log_reports_the_miss_from_the_recorded_landing_of_real_flights() {
    for name in ["EOSS-322-22", "EOSS-340-23"] {
        let log = shared_data(&format!("flights/{name}.nmea"));
        let doc = json_of(&homeward(&[
            "predict",
            "--log",
            &log,
            "--from",
            "burst+600",
            "--json",
        ]));
        let p = &doc["properties"];
        let miss = p["miss_m"].as_f64().unwrap();
        eprintln!(
            "{name} from burst+600: miss_m = {miss:.0} (descent {:.2} m/s, k {:.3} fitted)",
            p["descent_rate_mps"].as_f64().unwrap(),
            p["descent_k"].as_f64().unwrap()
        );
        assert!(p["descent_fit"]["samples"].as_u64().unwrap() > 10);
        assert_eq!(p["ground_source"], "launch");
        assert!(p["predicted_landing"]["lat_deg"].is_number());
        assert!(p["recorded_landing"]["lon_deg"].is_number());
        // The planner's own tests pin the accuracy; here: a real, finite prediction
        // within the tens of km the descent drifts.
        assert!(miss > 0.0 && miss < 10_000.0, "{name}: {miss}");
        assert_eq!(features_of_kind(&doc, "recorded_landing").len(), 1);
    }
}

#[test]
fn predict_log_from_burst_uses_the_given_descent_rate_and_the_given_ground() {
    let log = shared_data("flights/EOSS-322-22.nmea");
    let doc = json_of(&homeward(&[
        "predict",
        "--log",
        &log,
        "--from",
        "burst",
        "--descent-rate",
        "4.5",
        "--ground-alt",
        "1540",
        "--json",
    ]));
    let p = &doc["properties"];
    eprintln!(
        "EOSS-322-22 from burst at 4.5 m/s: miss_m = {:.0}",
        p["miss_m"].as_f64().unwrap()
    );
    // Nothing of the descent seen at the burst: the plan's law.
    assert_eq!(p["descent_fit"]["samples"], 0);
    assert_eq!(p["descent_rate_mps"], 4.5);
    assert_eq!(p["ground_alt_m"], 1540.0);
    assert_eq!(p["ground_source"], "landing_area");
    assert!((p["predicted_landing"]["alt_m"].as_f64().unwrap() - 1540.0).abs() < 1e-3);
}

#[test]
fn predict_log_from_burst_needs_no_given_rate() {
    let log = shared_data("flights/EOSS-340-23.nmea");
    let text = stdout_of(&homeward(&["predict", "--log", &log, "--from", "burst"]));
    assert!(text.contains("(default)"), "{text}");
    assert!(text.contains("the launch altitude"), "{text}");
}

#[test]
fn predict_log_with_a_forecast_that_does_not_cover_the_flight_is_an_error() {
    let log = shared_data("flights/EOSS-340-23.nmea");
    let grib = shared_data("grib/gfs_0p50_2017_daytona_4times.grib2");
    let out = homeward(&["predict", "--log", &log, "--wind", &grib, "--sweep"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("outside the file's forecast hours"), "{err}");
}

#[test]
fn predict_log_sweep_prints_the_miss_at_every_moment_after_burst() {
    let log = shared_data("flights/EOSS-340-23.nmea");
    let text = stdout_of(&homeward(&["predict", "--log", &log, "--sweep"]));
    eprintln!("{text}");
    for s in [0, 120, 300, 600, 900, 1200, 1500] {
        let row = text
            .lines()
            .find(|l| l.starts_with(&format!("burst+{s} ")))
            .unwrap_or_else(|| panic!("no row for burst+{s} in\n{text}"));
        let miss: f64 = row.split_whitespace().last().unwrap().parse().unwrap();
        assert!((0.0..20_000.0).contains(&miss), "{row}");
    }
    let doc = json_of(&homeward(&["predict", "--log", &log, "--sweep", "--json"]));
    let rows = doc.as_array().expect("an array");
    assert_eq!(rows.len(), 7);
    // Burst+1200 falls in a 144 s telemetry gap of this flight: predicted from after it.
    let r = &rows[5];
    assert_eq!(r["requested_s"], 1200.0);
    assert!(r["seconds_after_burst"].as_f64().unwrap() >= 1200.0, "{r}");
    assert!(r["miss_m"].as_f64().unwrap() < 20_000.0, "{r}");
}

#[test]
fn predict_log_rejects_a_start_other_than_burst() {
    let log = shared_data("flights/EOSS-322-22.nmea");
    let out = homeward(&["predict", "--log", &log, "--from", "launch+60"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("burst+SECONDS"));
}

#[test]
fn a_bad_scenario_fails_naming_the_line() {
    let dir = std::env::temp_dir().join(format!("homeward-cli-planner-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = std::fs::read_to_string(example())
        .unwrap()
        .replace("airframe = \"thesis-parafoil\"", "airframe = nine");
    let line = bad.lines().position(|l| l.contains("nine")).unwrap() + 1;
    let path = dir.join("bad.toml");
    std::fs::write(&path, bad).unwrap();
    let out = homeward(&["plan", path.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&format!("line {line}")), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn predict_runs_on_gfs_winds_named_by_the_scenario() {
    let dir = std::env::temp_dir().join(format!("homeward-cli-gfs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(example()).unwrap();
    let (start, end) = (
        text.find("[wind]").unwrap(),
        text.find("[uncertainty]").unwrap(),
    );
    let grib = shared_data("grib/gfs.t12z.pgrbf120.2p5deg.grib2");
    let scenario = format!(
        "{}[wind]\nsource = \"file\"\nformat = \"gfs\"\npath = {:?}\nlaunch_time = \"2011-01-15T12:00:00Z\"\n\n{}",
        &text[..start],
        grib,
        &text[end..]
    )
    .replace("deploy_alt_m = \"auto\"", "deploy_alt_m = 3000.0");
    let path = dir.join("gfs.toml");
    std::fs::write(&path, scenario).unwrap();
    let doc = json_of(&homeward(&["predict", path.to_str().unwrap(), "--json"]));
    let burst = features_of_kind(&doc, "burst")[0]["geometry"]["coordinates"]
        .as_array()
        .unwrap()
        .clone();
    // January westerlies over Colorado carry the balloon east during the ascent.
    assert!(burst[0].as_f64().unwrap() > -104.0414 + 0.3, "{burst:?}");
    assert!(
        (features_of_kind(&doc, "deployment")[0]["properties"]["alt_m"]
            .as_f64()
            .unwrap()
            - 3000.0)
            .abs()
            < 1e-3
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plan_writes_the_mission_as_csv_ending_on_the_target() {
    let dir = std::env::temp_dir().join(format!("homeward-cli-mission-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("mission.csv");
    let out = homeward(&["plan", &example(), "--mission-csv", csv.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("lat_deg,lon_deg,alt_m"));
    let last = lines.last().unwrap();
    assert_eq!(last, "39.5450000,-103.1630000,1500.0");
    std::fs::remove_dir_all(&dir).ok();
}

/// A parachute flight near Daytona in the real regional GFS file of shared/data, launched
/// at `launch` (a `[wind]` line, or nothing), from a longitude given east of Greenwich.
fn daytona_scenario(tag: &str, launch: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("homeward-cli-gfs-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let grib = shared_data("grib/gfs_0p50_2017_daytona_4times.grib2");
    let text = format!(
        "name = \"Daytona GFS\"\n[launch]\nlat_deg = 29.2\nlon_deg = 279.0\nalt_m = 10.0\n\
         [ascent]\nrate_mps = 5.0\nburst_alt_m = 25000.0\n[parachute]\ndescent_rate_mps = 5.0\n\
         [wind]\nsource = \"file\"\npath = {grib:?}\nformat = \"gfs\"\n{launch}\n"
    );
    let p = dir.join("daytona.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_gfs_prediction_says_when_in_utc_and_where_in_signed_longitudes() {
    let p = daytona_scenario("ok", "launch_time = \"2017-04-25T19:00:00Z\"");
    let text = stdout_of(&homeward(&["predict", p.to_str().unwrap()]));
    eprintln!("{text}");
    assert!(text.contains("launch      2017-04-25T19:00:00Z"), "{text}");
    for key in ["burst ", "landing "] {
        let line = text.lines().find(|l| l.starts_with(key)).unwrap();
        assert!(
            line.contains("2017-04-25T") && line.ends_with("Z)"),
            "{line}"
        );
        let lon: f64 = line
            .split(',')
            .nth(1)
            .unwrap()
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!((-90.0..-70.0).contains(&lon), "{line}");
    }
    // A parachute open from the burst: nothing is deployed.
    assert!(!text.contains("deployment"), "{text}");
    assert!(!text.contains("-0 m"), "{text}");
    let doc = json_of(&homeward(&["predict", p.to_str().unwrap(), "--json"]));
    assert!(doc["properties"]["landing_utc"]
        .as_str()
        .unwrap()
        .starts_with("2017-04-25T"));
    assert!(features_of_kind(&doc, "deployment").is_empty());
}

#[test]
fn a_gfs_launch_outside_the_files_hours_or_not_given_is_an_error() {
    for (tag, launch, says) in [
        ("early", "launch_time = \"2017-04-24T12:00:00Z\"", "outside"),
        ("none", "", "launch_time"),
    ] {
        let p = daytona_scenario(tag, launch);
        let out = homeward(&["predict", p.to_str().unwrap()]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{err}");
    }
}
