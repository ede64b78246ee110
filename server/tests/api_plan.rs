//! Planning over HTTP: the planner's prediction and plan of a scenario as GeoJSON, and the
//! Tawhiri-compatible endpoint on the real GFS file, compared with the public API's shape.

mod support;

use std::path::PathBuf;

use serde_json::Value;
use support::{repo_root, FakeSerial, Server};

fn shared(rel: &str) -> PathBuf {
    let root = std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join("../shared/data"));
    let p = root.join(rel);
    assert!(
        p.exists(),
        "{} missing (set HOMEWARD_SHARED_DATA)",
        p.display()
    );
    p
}

fn example_scenario() -> String {
    std::fs::read_to_string(repo_root().join("planner/scenarios/example.toml")).unwrap()
}

fn kinds(fc: &Value) -> Vec<String> {
    fc["features"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["properties"]["kind"].as_str().unwrap_or("").to_string())
        .collect()
}

#[tokio::test(flavor = "multi_thread")]
async fn the_example_scenario_is_predicted_and_planned_as_geojson() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let http = reqwest::Client::new();
    let body = serde_json::json!({ "scenario_toml": example_scenario() });

    // A prediction changes nothing: no token needed.
    let resp = http
        .post(server.url("/api/predict"))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 200);
    let fc: Value = resp.json().await.unwrap();
    assert_eq!(fc["type"], "FeatureCollection");
    let k = kinds(&fc);
    for want in ["burst", "deployment", "landing", "trajectory"] {
        assert!(k.iter().any(|x| x == want), "{want} missing from {k:?}");
    }
    let burst = fc["features"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["properties"]["kind"] == "burst")
        .unwrap();
    assert!(
        (burst["properties"]["alt_m"].as_f64().unwrap() - 28_000.0).abs() < 1.0,
        "burst at the scenario's 28 km"
    );

    // A plan is kept in the store: it needs the token.
    let resp = http
        .post(server.url("/api/plan"))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 401);
    let token = std::fs::read_to_string(server.data_dir.join("token")).unwrap();
    let resp = http
        .post(server.url("/api/plan"))
        .bearer_auth(token.trim())
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 200);
    let plan: Value = resp.json().await.unwrap();
    let k = kinds(&plan);
    assert!(
        k.iter()
            .any(|x| x.contains("region") || x.contains("corridor")),
        "regions in {k:?}"
    );
    assert!(k.iter().any(|x| x == "waypoint"), "waypoints in {k:?}");

    // A broken scenario names the line.
    let bad = serde_json::json!({ "scenario_toml": "[launch]\nlat_deg = \"north\"\n" });
    let resp = http
        .post(server.url("/api/predict"))
        .json(&bad)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 400);
    let err: homeward_wire::ApiError = resp.json().await.unwrap();
    assert!(
        err.message.starts_with("scenario_toml:") && err.message.contains("line 2"),
        "{}",
        err.message
    );
}

fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v
        .as_object()
        .unwrap()
        .keys()
        .filter(|k| !k.starts_with('_'))
        .cloned()
        .collect();
    k.sort();
    k
}

#[tokio::test(flavor = "multi_thread")]
async fn the_tawhiri_endpoint_answers_like_the_public_predictor_on_the_gfs_file() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let grib = shared("grib/gfs.t12z.pgrbf120.2p5deg.grib2");
    let server = Server::start(
        dir.path(),
        &["--tracker", &tracker.path, "--wind", grib.to_str().unwrap()],
    );
    // The file's forecast is valid 2011-01-15 12Z.
    let url = server.url(
        "/api/v1/?launch_latitude=52.2&launch_longitude=359.9&launch_datetime=2011-01-15T12:00:00Z\
         &ascent_rate=5&burst_altitude=30000&descent_rate=6&profile=standard_profile",
    );
    let resp = reqwest::get(&url).await.unwrap();
    assert_eq!(resp.status(), 200);
    let ours: Value = resp.json().await.unwrap();
    let theirs: Value = serde_json::from_str(
        &std::fs::read_to_string(shared(
            "tawhiri/tawhiri_api_doc_standard_profile_example_2014-08-19.json",
        ))
        .unwrap(),
    )
    .unwrap();
    assert_eq!(keys(&ours), keys(&theirs));
    assert_eq!(keys(&ours["request"]), keys(&theirs["request"]));
    assert_eq!(keys(&ours["metadata"]), keys(&theirs["metadata"]));
    assert_eq!(
        keys(&ours["prediction"][0]["trajectory"][0]),
        keys(&theirs["prediction"][0]["trajectory"][0])
    );
    assert_eq!(ours["request"]["dataset"], "2011-01-10T12:00:00Z");
    let ascent = ours["prediction"][0]["trajectory"].as_array().unwrap();
    let descent = ours["prediction"][1]["trajectory"].as_array().unwrap();
    assert_eq!(ours["prediction"][0]["stage"], "ascent");
    assert_eq!(ours["prediction"][1]["stage"], "descent");
    let top = ascent.last().unwrap();
    assert!((top["altitude"].as_f64().unwrap() - 30_000.0).abs() < 1.0);
    // 30 km at 5 m/s: 6000 s after launch.
    let t =
        |p: &Value| chrono::DateTime::parse_from_rfc3339(p["datetime"].as_str().unwrap()).unwrap();
    assert!(((t(top) - t(&ascent[0])).num_milliseconds() as f64 / 1000.0 - 6000.0).abs() < 1.0);
    assert_eq!(descent[0], *top, "descent starts at burst");
    assert!(
        descent.last().unwrap()["altitude"].as_f64().unwrap().abs() < 1.0,
        "lands at the launch altitude (0 m)"
    );
    // Longitudes come back in 0..360, as Tawhiri gives them; a January jet drifts it east.
    let lons: Vec<f64> = descent
        .iter()
        .map(|p| p["longitude"].as_f64().unwrap())
        .collect();
    assert!(lons.iter().all(|l| (0.0..360.0).contains(l)));
    let east_km = (lons.last().unwrap() - 359.9 + 360.0).rem_euclid(360.0)
        * 111.32
        * 52.2f64.to_radians().cos();
    assert!(east_km > 20.0 && east_km < 400.0, "drift east {east_km} km");

    // Errors in Tawhiri's shape, naming the parameter.
    let resp = reqwest::get(server.url("/api/v1/?launch_latitude=52&launch_longitude=0&ascent_rate=5&burst_altitude=30000&descent_rate=5")).await.unwrap();
    assert_eq!(resp.status(), 400);
    let err: Value = resp.json().await.unwrap();
    assert_eq!(err["error"]["type"], "RequestException");
    assert!(err["error"]["description"]
        .as_str()
        .unwrap()
        .contains("launch_datetime"));
    let resp = reqwest::get(server.url("/api/v1/?launch_latitude=52&launch_longitude=0&launch_datetime=2020-01-01T00:00:00Z&ascent_rate=5&burst_altitude=30000&descent_rate=5")).await.unwrap();
    assert_eq!(resp.status(), 400);
    let err: Value = resp.json().await.unwrap();
    assert!(
        err["error"]["description"]
            .as_str()
            .unwrap()
            .contains("outside the dataset"),
        "{err}"
    );
}

/// Issue 16 item 1: a scenario whose free fall has no drag never reaches the ground (the
/// state goes NaN). The answer still comes — a 400 naming the field once the planner
/// validates it, a 503 at the wall time until then — and the server keeps serving.
#[tokio::test(flavor = "multi_thread")]
async fn a_prediction_that_cannot_end_is_answered_within_the_wall_time() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let http = reqwest::Client::new();
    let scenario = example_scenario().replace("area_m2 = 0.0465", "area_m2 = 0.0");
    assert_ne!(
        scenario,
        example_scenario(),
        "the example has a free-fall area"
    );
    let started = std::time::Instant::now();
    let resp = tokio::time::timeout(
        std::time::Duration::from_secs(40),
        http.post(server.url("/api/predict"))
            .json(&serde_json::json!({ "scenario_toml": scenario }))
            .send(),
    )
    .await
    .expect("answered within the planner's wall time")
    .unwrap();
    let status = resp.status().as_u16();
    let err: homeward_wire::ApiError = resp.json().await.unwrap();
    match status {
        400 => assert!(err.message.contains("area_m2"), "{}", err.message),
        503 => assert!(err.message.contains("did not finish"), "{}", err.message),
        other => panic!("{other}: {}", err.message),
    }
    eprintln!(
        "zero-drag prediction answered {status} after {:.1} s",
        started.elapsed().as_secs_f64()
    );
    // The rest of the API is not held up meanwhile.
    let flights = tokio::time::timeout(
        std::time::Duration::from_secs(5),
        reqwest::get(server.url("/api/flights")),
    )
    .await
    .expect("flights answered while the planner is busy")
    .unwrap();
    assert_eq!(flights.status(), 200);
}

#[tokio::test(flavor = "multi_thread")]
async fn the_console_gets_the_canopys_stability_ceiling_and_a_plan_given_it_stays_below() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let server = Server::start(dir.path(), &["--tracker", &tracker.path]);
    let config: Value = reqwest::get(server.url("/api/config"))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let ceiling = config["stability_ceiling_m"].as_f64().unwrap();
    let own = homeward_planner::sim::stability::default_ceiling_m()
        .unwrap()
        .unwrap();
    assert_eq!(ceiling, own);
    // The console's planner has no 6-DOF model: it sends the figure with the scenario, and
    // the automatic deployment the server plans from it stays below it.
    let low = ceiling - 1500.0;
    let scenario = example_scenario().replace(
        "deploy_alt_m = \"auto\"",
        &format!("deploy_alt_m = \"auto\"\nstability_ceiling_m = {low}"),
    );
    let fc: Value = reqwest::Client::new()
        .post(server.url("/api/predict"))
        .json(&serde_json::json!({ "scenario_toml": scenario }))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(fc["properties"]["stability_ceiling_m"], low);
    let deploy = fc["properties"]["deploy_alt_m"].as_f64().unwrap();
    assert!(deploy <= low + 1e-6, "{deploy} above {low}");
}
