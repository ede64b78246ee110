//! Monte Carlo landing dispersion: reproducible from a seed whatever the threads do,
//! and its statistics mean what they say.

use homeward_firmware::params::Param;
use homeward_planner::sim::gps::GpsModel;
use homeward_planner::sim::kinematic::KinematicParams;
use homeward_planner::sim::montecarlo::{fly_one, run_ensemble, summarize, ReleasePlan, RunResult};
use homeward_planner::sim::scenario::{ModelKind, SimScenario, SimUncertainty};

fn result_with_miss(run: u64, miss_m: f64) -> RunResult {
    RunResult {
        run,
        wind_speed_bias_mps: 0.0,
        wind_turn_deg: 0.0,
        airspeed_error_mps: 0.0,
        sink_factor: 1.0,
        release_north_m: 0.0,
        release_east_m: 0.0,
        deploy_north_m: 0.0,
        deploy_east_m: 0.0,
        deploy_alt_m: 0.0,
        land_north_m: miss_m,
        land_east_m: 0.0,
        miss_m,
        flight_time_s: 1.0,
        landed: true,
    }
}

#[test]
fn cep50_and_cep95_are_the_nearest_rank_percentiles_of_the_miss_distance() {
    // Misses 1..=20 m: the median by nearest rank is the 10th, the 95th percentile the 19th.
    let results: Vec<RunResult> = (1..=20)
        .map(|k| result_with_miss(k, k as f64))
        .rev()
        .collect();
    let s = summarize(&results, 3);
    assert_eq!((s.runs, s.seed), (20, 3));
    assert_eq!((s.cep50_m, s.cep95_m, s.max_miss_m), (10.0, 19.0, 20.0));
    assert_eq!(s.mean_miss_m, 10.5);
}

#[test]
fn same_seed_gives_the_same_ensemble_and_another_seed_does_not() {
    let s = SimScenario::thesis();
    let a = run_ensemble(&s, 40, 11).unwrap();
    let b = run_ensemble(&s, 40, 11).unwrap();
    let c = run_ensemble(&s, 40, 12).unwrap();
    assert_eq!(a.results, b.results);
    assert_ne!(a.results, c.results);
}

#[test]
fn parallel_ensemble_equals_the_runs_flown_one_by_one() {
    let s = SimScenario::thesis();
    let kin = KinematicParams::identify(&s.airframe).unwrap();
    let plan = ReleasePlan::new(&s, &kin);
    let ensemble = run_ensemble(&s, 16, 5).unwrap();
    let serial: Vec<RunResult> = (0..16)
        .map(|i| fly_one(&s, &kin, &plan, 5, i).unwrap())
        .collect();
    assert_eq!(ensemble.results, serial);
}

#[test]
fn without_errors_or_gps_noise_every_run_lands_on_the_same_spot() {
    let mut s = SimScenario::thesis();
    s.uncertainty = SimUncertainty::none();
    s.sitl.gps = GpsModel::perfect(1.0);
    let e = run_ensemble(&s, 8, 1).unwrap();
    let first = e.results[0];
    assert!(first.landed);
    for r in &e.results {
        assert_eq!(
            (r.land_north_m, r.land_east_m),
            (first.land_north_m, first.land_east_m)
        );
    }
}

#[test]
fn the_thesis_errors_spread_the_landings_wider_than_gps_noise_alone() {
    let mut quiet = SimScenario::thesis();
    quiet.uncertainty = SimUncertainty::none();
    let noisy = SimScenario::thesis();
    let q = run_ensemble(&quiet, 100, 2).unwrap().summary;
    let n = run_ensemble(&noisy, 100, 2).unwrap().summary;
    println!("GPS noise only: {q:?}\nthesis errors: {n:?}");
    assert!(n.cep50_m > q.cep50_m && n.cep95_m > q.cep95_m);
}

#[test]
fn errors_are_drawn_inside_their_bounds_and_the_firmware_deploys_at_its_altitude() {
    let s = SimScenario::thesis();
    let kin = KinematicParams::identify(&s.airframe).unwrap();
    let plan = ReleasePlan::new(&s, &kin);
    let e = run_ensemble(&s, 200, 9).unwrap();
    let u = s.uncertainty;
    for r in &e.results {
        // The release point is drawn in the disc; the canopy then opens after a free
        // fall of 500 m that drifts with the (perturbed) wind by less than 400 m.
        let off =
            (r.deploy_north_m - plan.release_north_m).hypot(r.deploy_east_m - plan.release_east_m);
        assert!(off <= u.deploy_radius_m + 400.0, "{off}");
        // The relay fires on the first fix reported below DEPLOY_ALT_M: within one fix
        // period and the latency of free fall (≤ 60 m) plus 3σ of vertical GPS noise.
        let below = s.deploy_alt_m - r.deploy_alt_m;
        assert!(below > -15.0 && below < 75.0, "{below}");
        assert!(r.wind_speed_bias_mps.abs() <= u.wind_speed_mps);
        assert!(r.wind_turn_deg.abs() <= u.wind_dir_deg);
        assert!((u.airspeed_min_mps..=u.airspeed_max_mps).contains(&r.airspeed_error_mps));
    }
}

#[test]
fn geojson_holds_the_target_and_one_point_per_run_as_lon_lat() {
    let s = SimScenario::thesis();
    let e = run_ensemble(&s, 5, 1).unwrap();
    let g = e.geojson(&s);
    let features = g["features"].as_array().unwrap();
    assert_eq!(features.len(), 6);
    assert_eq!(features[0]["properties"]["role"], "target");
    assert_eq!(
        features[0]["geometry"]["coordinates"][0],
        s.frame.origin_lon_deg
    );
    assert_eq!(
        features[0]["geometry"]["coordinates"][1],
        s.frame.origin_lat_deg
    );
    let summary = e.summary_json(&s);
    for key in ["runs", "cep50_m", "cep95_m", "max_miss_m"] {
        assert!(summary.get(key).is_some(), "{key}");
    }
}

#[test]
fn six_dof_ensembles_fly_the_same_loop_and_land_within_the_final_spiral_drift() {
    // Without drawn errors both models fly the firmware's loop to the target; what is
    // left is the thesis's final spiral, carried downwind from FINAL_AGL_M: at most the
    // strongest wind below that height for the time the slowest trim sink takes to come
    // down, plus the spiral about a point within twice the capture radius of the target.
    let mut s = SimScenario::thesis();
    s.deploy_alt_m = 1000.0;
    s.uncertainty = SimUncertainty::none();
    s.params.set(Param::GuideMode, 0.0).unwrap();
    let kin = KinematicParams::identify(&s.airframe).unwrap();
    let final_m = f64::from(s.params.get(Param::FinalAglM));
    let strongest = (0..=100)
        .map(|i| {
            s.wind
                .wind_at(
                    0.0,
                    s.frame.origin_lat_deg,
                    s.frame.origin_lon_deg,
                    final_m * i as f64 / 100.0,
                )
                .speed_mps()
        })
        .fold(0.0, f64::max);
    let sink_mps = kin.airspeed_sl_mps * kin.glide_angle_rad.sin();
    // Full servo travel is 15 % deflection (the default linkage): the spiral's diameter.
    let circle_m = 2.0 * f64::from(s.params.get(Param::CaptureM))
        + 2.0 * kin.airspeed_sl_mps / (kin.turn_rate_per_da_sl * 0.15);
    let bound_m = strongest * final_m / sink_mps + circle_m;
    let kinematic = run_ensemble(&s, 4, 3).unwrap();
    s.model = ModelKind::SixDof;
    let six = run_ensemble(&s, 4, 3).unwrap();
    println!(
        "bound {bound_m:.0} m; kinematic max {:.0} m, 6-DOF max {:.0} m",
        kinematic.summary.max_miss_m, six.summary.max_miss_m
    );
    for e in [&kinematic, &six] {
        assert!(e.results.iter().all(|r| r.landed));
        assert!(e.summary.max_miss_m < bound_m, "{:?}", e.summary);
    }
}
