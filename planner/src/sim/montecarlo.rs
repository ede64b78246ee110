//! Monte Carlo landing dispersion: N closed-loop descents, each with its own seeded
//! draw of the scenario's errors and GPS noise, run in parallel when the `parallel`
//! feature is on; the results are identical either way.

use super::autopilot::FirmwareAutopilot;
use super::kinematic::{Kinematic, KinematicParams};
use super::random::{in_disc, run_rng, uniform};
use super::scenario::{ModelKind, Scenario};
use super::sitl::{fly, Touchdown};
use super::six_dof::{SixDof, SixDofOptions};
use super::trim::{glide_trim, TrimError};
use super::vec3::Vec3;
use crate::wind::WindField;
use serde::Serialize;
use serde_json::{json, Value};

/// One descent's draws and outcome (positions north/east of the target, m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunResult {
    pub run: u64,
    pub wind_speed_bias_mps: f64,
    pub wind_turn_deg: f64,
    pub airspeed_error_mps: f64,
    pub deploy_north_m: f64,
    pub deploy_east_m: f64,
    pub land_north_m: f64,
    pub land_east_m: f64,
    pub miss_m: f64,
    pub flight_time_s: f64,
    pub landed: bool,
}

/// Miss-distance statistics about the target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    pub runs: usize,
    pub seed: u64,
    pub cep50_m: f64,
    pub cep95_m: f64,
    pub max_miss_m: f64,
    pub mean_miss_m: f64,
    /// Runs that reached the ground before the time limit.
    pub landed: usize,
}

#[derive(Debug, Clone)]
pub struct Ensemble {
    pub results: Vec<RunResult>,
    pub summary: Summary,
}

/// Fly `runs` descents of `scenario` from `seed`.
pub fn run_ensemble(scenario: &Scenario, runs: usize, seed: u64) -> Result<Ensemble, TrimError> {
    let kin = KinematicParams::identify(&scenario.airframe)?;
    let plan = Plan::new(scenario, &kin);
    let one = |i: usize| fly_one(scenario, &kin, &plan, seed, i as u64);
    #[cfg(feature = "parallel")]
    let results: Vec<RunResult> = {
        use rayon::prelude::*;
        (0..runs).into_par_iter().map(one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let results: Vec<RunResult> = (0..runs).map(one).collect();
    let summary = summarize(&results, seed);
    Ok(Ensemble { results, summary })
}

/// What every run of an ensemble is planned to do: deploy point and route.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub deploy_north_m: f64,
    pub deploy_east_m: f64,
    /// `(north_m, east_m, alt_m)` waypoints, the target last.
    pub route: Vec<(f64, f64, f64)>,
}

impl Plan {
    pub fn new(scenario: &Scenario, kin: &KinematicParams) -> Self {
        let (n, e) = scenario.planned_deployment(kin);
        Plan {
            deploy_north_m: n,
            deploy_east_m: e,
            route: scenario.planned_route(kin),
        }
    }
}

/// One run: draw the errors, then fly the closed loop.
pub fn fly_one(
    scenario: &Scenario,
    kin: &KinematicParams,
    plan: &Plan,
    seed: u64,
    run: u64,
) -> RunResult {
    let planned = (plan.deploy_north_m, plan.deploy_east_m);
    let u = &scenario.uncertainty;
    let mut rng = run_rng(seed, run);
    let speed_bias = uniform(&mut rng, -u.wind_speed_mps, u.wind_speed_mps);
    let turn = uniform(&mut rng, -u.wind_dir_deg, u.wind_dir_deg);
    let (dn, de) = in_disc(&mut rng, u.deploy_radius_m);
    let airspeed_err = uniform(&mut rng, u.airspeed_min_mps, u.airspeed_max_mps);
    let wind = scenario.wind.perturbed(speed_bias, turn);
    let deploy = Vec3::new(planned.0 + dn, planned.1 + de, scenario.deploy_alt_m);
    // Deploy heading toward the target.
    let heading = (-deploy.y).atan2(-deploy.x);
    let mut autopilot = FirmwareAutopilot::with_route(
        scenario.frame,
        &plan.route,
        scenario.ground_alt_m,
        scenario.params.clone(),
    );
    autopilot.final_approach = scenario.final_approach;
    let touchdown = match scenario.model {
        ModelKind::Kinematic => {
            let mut m = Kinematic::new(*kin, scenario.frame, deploy, heading);
            m.airspeed_offset_mps = airspeed_err;
            fly(
                &mut m,
                &mut autopilot,
                &wind,
                &scenario.sitl,
                &mut rng,
                |_, _| {},
            )
        }
        ModelKind::SixDof => {
            match six_dof_at(scenario, kin, deploy, heading, airspeed_err, &wind) {
                Some(mut m) => fly(
                    &mut m,
                    &mut autopilot,
                    &wind,
                    &scenario.sitl,
                    &mut rng,
                    |_, _| {},
                ),
                None => Touchdown {
                    time_s: 0.0,
                    north_m: deploy.x,
                    east_m: deploy.y,
                    landed: false,
                    fixes: 0,
                },
            }
        }
    };
    RunResult {
        run,
        wind_speed_bias_mps: speed_bias,
        wind_turn_deg: turn,
        airspeed_error_mps: airspeed_err,
        deploy_north_m: deploy.x,
        deploy_east_m: deploy.y,
        land_north_m: touchdown.north_m,
        land_east_m: touchdown.east_m,
        miss_m: touchdown.north_m.hypot(touchdown.east_m),
        flight_time_s: touchdown.time_s,
        landed: touchdown.landed,
    }
}

/// A 6-DOF vehicle in steady glide at `deploy`, moving with the wind there. The
/// airspeed error is made physical as a payload mass change (V ∝ √m, eq. 2.8).
pub fn six_dof_at<W: WindField + ?Sized>(
    scenario: &Scenario,
    kin: &KinematicParams,
    deploy: Vec3,
    heading_rad: f64,
    airspeed_err_mps: f64,
    wind: &W,
) -> Option<SixDof> {
    let mut af = scenario.airframe.clone();
    let scale = ((kin.airspeed_sl_mps + airspeed_err_mps) / kin.airspeed_sl_mps).max(0.1);
    af.mass.mass_kg *= scale * scale;
    let trim = glide_trim(&af, deploy.z).ok()?;
    let mut state = trim.state(deploy.z, heading_rad);
    state.pos_ned_m = Vec3::new(deploy.x, deploy.y, -deploy.z);
    let (lat, lon) = scenario.frame.to_geodetic(deploy.x, deploy.y);
    let w = wind.wind_at(0.0, lat, lon, deploy.z);
    state.vel_body_mps = state.vel_body_mps
        + state
            .attitude
            .rotate_inverse(Vec3::new(w.north_mps, w.east_mps, 0.0));
    Some(SixDof::new(
        af,
        SixDofOptions::default(),
        scenario.frame,
        state,
    ))
}

/// CEP50/CEP95 as nearest-rank percentiles of the miss distance.
pub fn summarize(results: &[RunResult], seed: u64) -> Summary {
    let mut miss: Vec<f64> = results.iter().map(|r| r.miss_m).collect();
    miss.sort_by(f64::total_cmp);
    let n = miss.len();
    let pct = |p: f64| {
        if n == 0 {
            0.0
        } else {
            miss[((p * n as f64).ceil() as usize).clamp(1, n) - 1]
        }
    };
    Summary {
        runs: n,
        seed,
        cep50_m: pct(0.5),
        cep95_m: pct(0.95),
        max_miss_m: miss.last().copied().unwrap_or(0.0),
        mean_miss_m: if n == 0 {
            0.0
        } else {
            miss.iter().sum::<f64>() / n as f64
        },
        landed: results.iter().filter(|r| r.landed).count(),
    }
}

impl Ensemble {
    /// The summary plus what was flown, as JSON.
    pub fn summary_json(&self, scenario: &Scenario) -> Value {
        let u = &scenario.uncertainty;
        let mut v = serde_json::to_value(self.summary).unwrap_or(Value::Null);
        if let Value::Object(map) = &mut v {
            map.insert(
                "scenario".into(),
                json!({
                    "airframe": scenario.airframe.name,
                    "model": match scenario.model { ModelKind::Kinematic => "kinematic", ModelKind::SixDof => "six-dof" },
                    "deploy_alt_m": scenario.deploy_alt_m,
                    "ground_alt_m": scenario.ground_alt_m,
                    "target": { "lat_deg": scenario.frame.lat_deg, "lon_deg": scenario.frame.lon_deg },
                    "uncertainty": {
                        "wind_speed_mps": u.wind_speed_mps,
                        "wind_dir_deg": u.wind_dir_deg,
                        "deploy_radius_m": u.deploy_radius_m,
                        "airspeed_min_mps": u.airspeed_min_mps,
                        "airspeed_max_mps": u.airspeed_max_mps,
                    },
                }),
            );
        }
        v
    }

    /// Target and landing points as a GeoJSON FeatureCollection ([lon, lat]).
    pub fn geojson(&self, scenario: &Scenario) -> Value {
        let f = &scenario.frame;
        let mut features = vec![json!({
            "type": "Feature",
            "geometry": { "type": "Point", "coordinates": [f.lon_deg, f.lat_deg] },
            "properties": { "role": "target" },
        })];
        for r in &self.results {
            let (lat, lon) = f.to_geodetic(r.land_north_m, r.land_east_m);
            features.push(json!({
                "type": "Feature",
                "geometry": { "type": "Point", "coordinates": [lon, lat] },
                "properties": { "role": "landing", "run": r.run, "miss_m": r.miss_m, "landed": r.landed },
            }));
        }
        json!({ "type": "FeatureCollection", "features": features })
    }
}
