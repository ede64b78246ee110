//! Mission upload from the server to the firmware's autopilot (host build) over a
//! pseudo-terminal whose relay drops 20 % of the MAVLink frames each way, then read back
//! and compared; a whole plan (parameters, target, route) and how the firmware flies its
//! end; and the refusals.

mod support;

use std::sync::atomic::Ordering;
use std::time::Duration;

use futures_util::StreamExt;
use homeward_firmware::geo::GeoPoint;
use homeward_firmware::gps::Fix;
use homeward_firmware::params::Param;
use homeward_firmware::phase::Phase;
use homeward_wire::{ApiError, Flight, FlightEvent, LiveMessage, MissionResult, Waypoint};
use support::vehicle::LossyVehicle;
use support::{FakeSerial, Server};

fn mission() -> Vec<Waypoint> {
    (0..6)
        .map(|i| Waypoint {
            lat_deg: 39.6 + 0.01 * f64::from(i),
            lon_deg: -104.0 - 0.013 * f64::from(i),
            alt_m: 3000.0 - 400.0 * f64::from(i),
        })
        .collect()
}

/// Waits until the server has decoded an autopilot status (its phase) and returns the flight.
async fn flight_with_autopilot(server: &Server) -> i64 {
    let (mut ws, _) = tokio_tungstenite::connect_async(server.ws_url("/api/live"))
        .await
        .unwrap();
    loop {
        let msg = tokio::time::timeout(Duration::from_secs(15), ws.next())
            .await
            .expect("an autopilot status in time");
        let text = msg.unwrap().unwrap().into_text().unwrap();
        if let LiveMessage::Status { flight_id, .. } = serde_json::from_str(&text).unwrap() {
            return flight_id;
        }
    }
}

/// `POST /api/flights/{id}/mission` with the token.
async fn upload(server: &Server, id: i64, body: &impl serde::Serialize) -> reqwest::Response {
    reqwest::Client::new()
        .post(server.url(&format!("/api/flights/{id}/mission")))
        .bearer_auth(server.token())
        .json(body)
        .send()
        .await
        .unwrap()
}

/// A server with a tracker and, at 57600 baud, the autopilot behind a relay dropping
/// `share` of the frames (seeded).
fn lossy_server(share: f64, seed: u64) -> (tempfile::TempDir, FakeSerial, LossyVehicle, Server) {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let vehicle = LossyVehicle::start(share, seed);
    let server = Server::start(
        dir.path(),
        &[
            "--tracker",
            &tracker.path,
            "--autopilot",
            &format!("{}:57600", vehicle.path),
        ],
    );
    (dir, tracker, vehicle, server)
}

#[tokio::test(flavor = "multi_thread")]
async fn mission_reaches_the_autopilot_through_a_link_dropping_a_fifth_of_the_frames() {
    let (_dir, _tracker, vehicle, server) = lossy_server(0.20, 7);
    let id = flight_with_autopilot(&server).await;
    let http = reqwest::Client::new();
    let url = server.url(&format!("/api/flights/{id}/mission"));
    let body = serde_json::json!({ "waypoints": mission() });

    let resp = http.post(&url).json(&body).send().await.unwrap();
    assert_eq!(resp.status(), 401, "no token, no upload");

    let resp = http
        .post(&url)
        .bearer_auth(server.token())
        .json(&body)
        .send()
        .await
        .unwrap();
    let status = resp.status();
    let text = resp.text().await.unwrap();
    assert_eq!(status, 200, "{text}");
    let result: MissionResult = serde_json::from_str(&text).unwrap();
    assert!(result.ok, "{}", result.message);
    assert_eq!(result.read_back.len(), 6);
    let dropped = vehicle.dropped.load(Ordering::Relaxed);
    let passed = vehicle.passed.load(Ordering::Relaxed);
    println!(
        "mission upload: {} frames sent, {} retries; relay dropped {dropped} of {} frames",
        result.frames_sent,
        result.retries,
        dropped + passed
    );
    assert!(
        dropped > 0 && result.retries > 0,
        "the link really was lossy and the protocol really retried"
    );

    // The vehicle's own stored mission is what was sent.
    let stored: Vec<(i32, i32, f32)> = vehicle
        .vehicle
        .lock()
        .unwrap()
        .ap
        .mission()
        .items()
        .iter()
        .map(|w| (w.pos.lat_deg_e7, w.pos.lon_deg_e7, w.alt_m))
        .collect();
    let sent: Vec<(i32, i32, f32)> = mission()
        .iter()
        .map(|w| {
            (
                (w.lat_deg * 1e7).round() as i32,
                (w.lon_deg * 1e7).round() as i32,
                w.alt_m as f32,
            )
        })
        .collect();
    assert_eq!(stored, sent);

    let events: Vec<FlightEvent> = http
        .get(server.url(&format!("/api/flights/{id}/events")))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert!(events.iter().any(|e| e.kind == "mission_attempt"));
    assert!(
        events
            .iter()
            .any(|e| e.kind == "mission_result" && e.message.contains("read back identical")),
        "{events:?}"
    );
}

#[tokio::test(flavor = "multi_thread")]
async fn an_invalid_waypoint_is_refused_naming_it_and_nothing_is_sent() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let vehicle = LossyVehicle::start(0.0, 1);
    let server = Server::start(
        dir.path(),
        &["--tracker", &tracker.path, "--autopilot", &vehicle.path],
    );
    let id = flight_with_autopilot(&server).await;
    let mut wps = mission();
    wps[2].lon_deg = 200.0;
    let resp = upload(&server, id, &serde_json::json!({ "waypoints": wps })).await;
    assert_eq!(resp.status(), 400);
    let err: ApiError = resp.json().await.unwrap();
    assert_eq!(err.message, "waypoint 2: lon_deg 200 is outside -180..180");
    assert!(vehicle.vehicle.lock().unwrap().ap.mission().is_empty());
}

#[tokio::test(flavor = "multi_thread")]
async fn upload_is_refused_while_the_autopilot_link_is_silent() {
    let dir = tempfile::tempdir().unwrap();
    let tracker = FakeSerial::new();
    let silent = FakeSerial::new();
    let mut gps = FakeSerial::new();
    let server = Server::start(
        dir.path(),
        &["--tracker", &gps.path, "--autopilot", &silent.path],
    );
    drop(tracker);
    // A tracker fix creates the flight; the autopilot never says anything.
    gps.write(support::epoch("120000", 39.6, -104.0, 1600.0).as_bytes());
    let id = server.wait_for_flight().await;
    let resp = upload(&server, id, &serde_json::json!({ "waypoints": mission() })).await;
    assert_eq!(resp.status(), 409);
    let err: ApiError = resp.json().await.unwrap();
    assert!(
        err.message.contains("autopilot link is down"),
        "{}",
        err.message
    );
}

/// The example scenario's plan as the console would send it: the stages, then the target
/// (also the home), and the parameters.
fn example_plan() -> (
    homeward_planner::mission::VehiclePlan,
    homeward_wire::MissionRequest,
) {
    use std::str::FromStr;
    let text = include_str!("../../planner/scenarios/example.toml");
    let s = homeward_planner::scenario::Scenario::from_str(text).unwrap();
    let wind = s.wind_field(None).unwrap();
    let plan = homeward_planner::mission::plan_scenario(&s, wind.as_ref()).unwrap();
    let v = plan.vehicle(&s);
    let req = homeward_server::mission::request_for(&v);
    (v, req)
}

/// A fix as the firmware's GPS parser hands it to the autopilot.
fn fix(t_ms: u32, lat_deg: f64, lon_deg: f64, alt_m: f64, climb_mps: f32) -> Fix {
    Fix {
        time_ms: t_ms,
        utc_ms: t_ms,
        pos: GeoPoint::from_deg(lat_deg, lon_deg),
        alt_m: alt_m as f32,
        course_deg: 90.0,
        ground_speed_mps: 8.0,
        satellites: 8,
        climb_mps,
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn the_plan_goes_to_the_vehicle_whole_and_its_terminal_guidance_homes_on_the_target() {
    let (_dir, _tracker, vehicle, server) = lossy_server(0.10, 11);
    let id = flight_with_autopilot(&server).await;
    let (plan, req) = example_plan();
    let started = std::time::Instant::now();
    let resp = upload(&server, id, &req).await;
    let status = resp.status();
    let text = resp.text().await.unwrap();
    assert_eq!(status, 200, "{text}");
    let result: MissionResult = serde_json::from_str(&text).unwrap();
    println!(
        "plan upload: {} waypoints, {} parameters, target in {:.2} s; {} frames, {} retries",
        result.read_back.len(),
        result.params.len(),
        started.elapsed().as_secs_f64(),
        result.frames_sent,
        result.retries
    );
    assert!(result.ok, "{}", result.message);
    assert_eq!(result.read_back.len(), req.waypoints.len());
    assert_eq!(result.target, req.target);
    let names: Vec<&str> = result.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        ["DEPLOY_ALT_M", "CAPTURE_M", "FINAL_AGL_M", "GUIDE_MODE"]
    );
    assert!(result
        .params
        .iter()
        .all(|p| p.matches && p.read_back.is_some()));

    let vehicle_state = vehicle.vehicle.clone();
    let deploy_alt_m = plan.params[0].1;
    let final_agl_m = plan.params[2].1;
    let t = plan.target;
    {
        let v = vehicle_state.lock().unwrap();
        assert_eq!(v.ap.params.get(Param::DeployAltM), deploy_alt_m as f32);
        assert!(
            deploy_alt_m < 15_000.0,
            "the default would deploy at 15.24 km"
        );
        let home = *v.ap.home().unwrap();
        assert_eq!(home.alt_m, t.alt_m as f32);
        assert!((f64::from(home.pos.lat_deg_e7) * 1e-7 - t.lat_deg).abs() < 1e-5);
        assert!((f64::from(home.pos.lon_deg_e7) * 1e-7 - t.lon_deg).abs() < 1e-5);
        // The route ends at the target: terminal guidance homes on its last point.
        let last = *v.ap.mission().items().last().unwrap();
        assert_eq!(last.alt_m, t.alt_m as f32);
        assert!((f64::from(last.pos.lat_deg_e7) * 1e-7 - t.lat_deg).abs() < 1e-5);
        assert!((f64::from(last.pos.lon_deg_e7) * 1e-7 - t.lon_deg).abs() < 1e-5);
    }

    // A flight on scripted fixes handed to the autopilot (its link keeps reporting to the
    // server): up, burst, free fall through the default deployment altitude to the uploaded
    // one, canopy open, then over the target and down.
    let (lat0, lon0) = (39.6082, -104.0414);
    let mut now = 100_000_000u32;
    let mut step = |lat: f64, lon: f64, alt: f64, climb: f32| {
        now += 1000;
        let mut v = vehicle_state.lock().unwrap();
        v.ap.step_fix(&fix(now, lat, lon, alt, climb));
        (v.ap.phase(), v.ap.last_nav().copied())
    };
    for i in 0..4 {
        step(lat0, lon0, 1600.0 + 30.0 * f64::from(i), 5.0);
    }
    let mut alt = 20_000.0;
    let mut phase = step(lat0, lon0, alt, -60.0).0;
    while alt > deploy_alt_m + 200.0 {
        assert!(
            matches!(phase, Phase::Ascent | Phase::Release | Phase::FreeFall),
            "{phase:?} at {alt:.0} m: the vehicle must fall to the uploaded DEPLOY_ALT_M"
        );
        alt -= 60.0;
        phase = step(lat0, lon0, alt, -60.0).0;
    }
    assert_eq!(phase, Phase::FreeFall);
    while phase != Phase::Deploy {
        alt -= 60.0;
        phase = step(lat0, lon0, alt, -60.0).0;
        assert!(
            alt > deploy_alt_m - 200.0,
            "no deployment near {deploy_alt_m:.0} m"
        );
    }
    for _ in 0..8 {
        alt -= 3.0;
        phase = step(lat0, lon0, alt, -3.0).0;
    }
    assert_eq!(phase, Phase::Control);
    // Below the last stage, over the target with height to spare: the terminal guidance
    // steers (the handed-over GUIDE_MODE 1), no spiral.
    let top = t.alt_m + final_agl_m;
    let (phase, nav) = step(t.lat_deg, t.lon_deg, top + 1.0, -3.0);
    assert_eq!(phase, Phase::Control);
    assert!(nav.unwrap().on_target);
    assert!(vehicle_state.lock().unwrap().ap.stage().is_some());
    // Below the target's ground plus FINAL_AGL_M (counted from the uploaded home): final.
    assert_eq!(step(t.lat_deg, t.lon_deg, top - 1.0, -3.0).0, Phase::Final);
    // Down 30 m north of the target, and still: landed.
    let (lat_l, lon_l) = (t.lat_deg + 30.0 / 111_195.0, t.lon_deg);
    for _ in 0..12 {
        step(lat_l, lon_l, t.alt_m, 0.0);
    }
    assert_eq!(step(lat_l, lon_l, t.alt_m, 0.0).0, Phase::Landed);
    // Its GPS receiver reports the spot (the telemetry's position is the receiver's).
    for s in ["120000", "120001"] {
        let nmea = support::epoch(s, lat_l, lon_l, t.alt_m);
        vehicle
            .gps
            .lock()
            .unwrap()
            .extend_from_slice(nmea.as_bytes());
        tokio::time::sleep(Duration::from_millis(1100)).await;
    }

    // The flight knows how it ended.
    let http = reqwest::Client::new();
    let flight: Flight = support::wait_for(
        Duration::from_secs(20),
        "the landing in GET /api/flights/{id}",
        || async {
            let f: Flight = http
                .get(server.url(&format!("/api/flights/{id}")))
                .send()
                .await
                .ok()?
                .json()
                .await
                .ok()?;
            f.landing.is_some().then_some(f)
        },
    )
    .await;
    assert_eq!(flight.target, req.target);
    let landing = flight.landing.unwrap();
    assert!(landing.time_ms.is_some());
    let miss = flight.miss_m.unwrap();
    assert!((miss - 30.0).abs() < 1.0, "miss {miss:.2} m");
    let listed: Vec<Flight> = http
        .get(server.url("/api/flights"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(
        listed.iter().find(|f| f.id == id).unwrap().miss_m,
        Some(miss)
    );
}

/// The flight: the vehicle's bench cut-down (12 km) under a plan that releases at
/// the burst (28 km). The upload says so instead of letting the flight be another one.
#[tokio::test(flavor = "multi_thread")]
async fn a_vehicle_cutting_down_below_the_plans_release_fails_the_upload_naming_both() {
    let (_dir, _tracker, vehicle, server) = lossy_server(0.0, 5);
    vehicle
        .vehicle
        .lock()
        .unwrap()
        .set_param(Param::CutAltM, 12_000.0)
        .unwrap();
    let id = flight_with_autopilot(&server).await;
    let (_, req) = example_plan();
    assert_eq!(req.release_alt_m, Some(28_000.0));
    let resp = upload(&server, id, &req).await;
    assert_eq!(resp.status(), 502);
    let err: ApiError = resp.json().await.unwrap();
    assert!(
        err.message.contains(
            "the vehicle cuts down at 12000 m (CUT_ALT_M), below the plan's release at 28000 m"
        ),
        "{}",
        err.message
    );
}
