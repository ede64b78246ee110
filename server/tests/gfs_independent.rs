//! The prediction driven by a real GFS file against the same flight computed independently
//! (issue 13: within 0.5 km): `scripts/gfs_independent.py` decodes the GRIB2 file with
//! ecCodes, builds the US76 atmosphere from its defining constants and integrates the ascent
//! and the parachute descent itself; `homeward predict --json` flies the same scenario.
//! Skipped (and says so) where Python has no ecCodes; `scripts/setup.sh` installs
//! python3-eccodes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use homeward_planner::geo::ground_distance_m;
use serde_json::Value;

/// The goal of issue 13: the two computations' burst and landing agree within this, m.
const AGREEMENT_M: f64 = 500.0;

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn grib(name: &str) -> PathBuf {
    std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join("../shared/data"))
        .join("grib")
        .join(name)
}

/// A Python with ecCodes: the one on PATH, else Debian's (a pyenv may shadow it).
fn python_with_eccodes() -> Option<&'static str> {
    ["python3", "/usr/bin/python3"].into_iter().find(|p| {
        Command::new(p)
            .args(["-c", "import eccodes, numpy"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// One flight: launch, constant-rate ascent to burst, parachute (k = ½) to the launch altitude.
struct Case {
    name: &'static str,
    grib: &'static str,
    launch_time: &'static str,
    lat_deg: f64,
    lon_deg: f64,
    alt_m: f64,
    ascent_mps: f64,
    burst_alt_m: f64,
    descent_mps: f64,
}

const CASES: [Case; 4] = [
    // Regional 0.5° file, four forecast hours: the flight spans 21Z, so the winds are
    // interpolated in time; the launch longitude is given east of Greenwich.
    Case {
        name: "daytona",
        grib: "gfs_0p50_2017_daytona_4times.grib2",
        launch_time: "2017-04-25T19:00:00Z",
        lat_deg: 29.2,
        lon_deg: 279.0,
        alt_m: 10.0,
        ascent_mps: 5.0,
        burst_alt_m: 25_000.0,
        descent_mps: 5.0,
    },
    // Same file across midnight (00Z), a higher burst, a signed longitude.
    Case {
        name: "tampa",
        grib: "gfs_0p50_2017_daytona_4times.grib2",
        launch_time: "2017-04-25T23:30:00Z",
        lat_deg: 28.0,
        lon_deg: -82.5,
        alt_m: 5.0,
        ascent_mps: 4.0,
        burst_alt_m: 30_000.0,
        descent_mps: 6.0,
    },
    // Global 2.5° NCEP file, one forecast hour: January westerlies over Colorado.
    Case {
        name: "colorado",
        grib: "gfs.t12z.pgrbf120.2p5deg.grib2",
        launch_time: "2011-01-15T12:00:00Z",
        lat_deg: 39.5,
        lon_deg: -104.04,
        alt_m: 1500.0,
        ascent_mps: 5.0,
        burst_alt_m: 28_000.0,
        descent_mps: 5.0,
    },
    // Drifting east across 0°: the global grid's last column to its first.
    Case {
        name: "greenwich",
        grib: "gfs.t12z.pgrbf120.2p5deg.grib2",
        launch_time: "2011-01-15T12:00:00Z",
        lat_deg: 52.0,
        lon_deg: -1.0,
        alt_m: 50.0,
        ascent_mps: 5.0,
        burst_alt_m: 28_000.0,
        descent_mps: 5.0,
    },
];

fn success(out: &Output, what: &str) -> Value {
    assert!(
        out.status.success(),
        "{what} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{what}: not JSON: {e}"))
}

/// (lat, lon) of the prediction's point feature of `kind`.
fn feature_point(doc: &Value, kind: &str) -> (f64, f64) {
    let f = doc["features"]
        .as_array()
        .expect("features")
        .iter()
        .find(|f| f["properties"]["kind"] == kind)
        .unwrap_or_else(|| panic!("no {kind} feature"));
    let c = &f["geometry"]["coordinates"];
    (c[1].as_f64().unwrap(), c[0].as_f64().unwrap())
}

fn script_point(doc: &Value, key: &str) -> (f64, f64) {
    (
        doc[key]["lat_deg"].as_f64().unwrap(),
        doc[key]["lon_deg"].as_f64().unwrap(),
    )
}

fn ours(case: &Case, dir: &Path) -> Value {
    let scenario = format!(
        "name = {:?}\n[launch]\nlat_deg = {}\nlon_deg = {}\nalt_m = {}\n\
         [ascent]\nrate_mps = {}\nburst_alt_m = {}\n[parachute]\ndescent_rate_mps = {}\n\
         [wind]\nsource = \"file\"\nformat = \"gfs\"\npath = {:?}\nlaunch_time = {:?}\n",
        case.name,
        case.lat_deg,
        case.lon_deg,
        case.alt_m,
        case.ascent_mps,
        case.burst_alt_m,
        case.descent_mps,
        grib(case.grib),
        case.launch_time,
    );
    let path = dir.join(format!("{}.toml", case.name));
    std::fs::write(&path, scenario).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_homeward"))
        .args(["predict", path.to_str().unwrap(), "--json"])
        .output()
        .expect("run homeward");
    success(&out, "homeward predict")
}

fn independent(python: &str, case: &Case) -> Value {
    let out = Command::new(python)
        .arg(repo_root().join("scripts/gfs_independent.py"))
        .arg(grib(case.grib))
        .args(["--launch-time", case.launch_time])
        .args(["--lat", &case.lat_deg.to_string()])
        .args(["--lon", &case.lon_deg.to_string()])
        .args(["--alt", &case.alt_m.to_string()])
        .args(["--ascent-rate", &case.ascent_mps.to_string()])
        .args(["--burst-alt", &case.burst_alt_m.to_string()])
        .args(["--descent-rate", &case.descent_mps.to_string()])
        .output()
        .expect("run python");
    success(&out, "scripts/gfs_independent.py")
}

#[test]
fn gfs_predictions_agree_with_an_independent_eccodes_computation_within_half_a_km() {
    let Some(python) = python_with_eccodes() else {
        eprintln!("SKIPPED: no Python with ecCodes and numpy (Debian python3-eccodes; scripts/setup.sh installs it)");
        return;
    };
    let dir = std::env::temp_dir().join(format!("homeward-gfs-independent-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut failures = Vec::new();
    for case in &CASES {
        let (a, b) = (ours(case, &dir), independent(python, case));
        let launch = (case.lat_deg, case.lon_deg);
        let d = |p: (f64, f64), q: (f64, f64)| ground_distance_m(p.0, p.1, q.0, q.1);
        let (burst, landing) = (feature_point(&a, "burst"), feature_point(&a, "landing"));
        let burst_m = d(burst, script_point(&b, "burst"));
        let landing_m = d(landing, script_point(&b, "landing"));
        let drift_m = d(launch, landing);
        eprintln!(
            "{}: burst differs by {burst_m:.1} m, landing by {landing_m:.1} m (drift {:.1} km)",
            case.name,
            drift_m / 1000.0
        );
        // The comparison is about the winds: the flights must have drifted well beyond it.
        assert!(
            drift_m > 20.0 * AGREEMENT_M,
            "{}: drift {drift_m} m",
            case.name
        );
        if burst_m > AGREEMENT_M || landing_m > AGREEMENT_M {
            failures.push(format!(
                "{}: burst {burst_m:.0} m, landing {landing_m:.0} m",
                case.name
            ));
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        failures.is_empty(),
        "disagree by more than {AGREEMENT_M} m: {failures:?}"
    );
}
