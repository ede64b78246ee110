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
            "{name} from burst+600: miss_m = {miss:.0} (descent rate {:.2} m/s estimated)",
            p["descent_rate_mps"].as_f64().unwrap()
        );
        assert_eq!(p["descent_rate_estimated"], true);
        assert!(p["predicted_landing"]["lat_deg"].is_number());
        assert!(p["recorded_landing"]["lon_deg"].is_number());
        // The planner's own tests pin the accuracy; here: a real, finite prediction
        // within the tens of km the descent drifts.
        assert!(miss > 0.0 && miss < 10_000.0, "{name}: {miss}");
        assert_eq!(features_of_kind(&doc, "recorded_landing").len(), 1);
    }
}

#[test]
fn predict_log_from_burst_uses_a_given_descent_rate() {
    let log = shared_data("flights/EOSS-322-22.nmea");
    let doc = json_of(&homeward(&[
        "predict",
        "--log",
        &log,
        "--from",
        "burst",
        "--descent-rate",
        "5",
        "--json",
    ]));
    eprintln!(
        "EOSS-322-22 from burst at 5 m/s: miss_m = {:.0}",
        doc["properties"]["miss_m"].as_f64().unwrap()
    );
    assert_eq!(doc["properties"]["descent_rate_estimated"], false);
    assert_eq!(doc["properties"]["descent_rate_mps"], 5.0);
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
        .replace("airspeed_mps = 9.0", "airspeed_mps = nine");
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
        "{}[wind]\nsource = \"file\"\nformat = \"gfs\"\npath = {:?}\n\n{}",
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
