//! A closed-loop ensemble of the mission the user planned: the planner's deployment point,
//! altitude and waypoints, flown by the thesis parafoil in the scenario's wind, with the
//! scenario's uncertainty set drawn per run.

use std::sync::Arc;

use super::airframe::Airframe;
use super::free_fall::FreeFallBody;
use super::montecarlo::ReleasePlan;
use super::scenario::{ModelKind, SimFinalMode, SimScenario, SimUncertainty};
use super::sitl::SitlConfig;
use super::vec3::Vec3;
use crate::geo::{LocalFrame, Ne};
use crate::mission::Plan;
use crate::region::Uncertainty;
use crate::scenario::Scenario;
use crate::wind::profile::WindProfile;
use crate::wind::WindField;
use homeward_firmware::params::{Param, ParamError, Params};

/// The run starts this far above the planned deployment, as in the thesis default: the
/// firmware sees the fall and opens the canopy itself.
pub const RELEASE_ABOVE_M: f64 = 500.0;
/// Level spacing of the wind column the ensemble flies, m (finer than any forecast's levels).
pub const COLUMN_STEP_M: f64 = 10.0;

/// Why a plan cannot be flown.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FromPlanError {
    #[error("the plan has no deployment point")]
    NoDeployment,
    #[error("the scenario has no [parafoil]")]
    NoParafoil,
    #[error("the plan's mission is empty")]
    EmptyMission,
    #[error("{0}")]
    Airframe(String),
    #[error("firmware parameter from the scenario: {0}")]
    Param(#[from] ParamError),
}

/// A sim scenario and the release point and route every run of it is given.
#[derive(Clone)]
pub struct PlannedEnsemble {
    pub scenario: SimScenario,
    pub route: ReleasePlan,
}

/// The planner's robust-region error bounds as the ensemble's draws: the same wind speed
/// and direction bounds, the start error as the deployment disc, the airspeed shortfall as
/// an airspeed range below nominal. The margin only shapes planning and has no draw.
pub fn uncertainty_from_plan(u: &Uncertainty) -> SimUncertainty {
    SimUncertainty {
        wind_speed_mps: u.wind_speed_mps,
        wind_dir_deg: u.wind_direction_deg,
        deploy_radius_m: u.start_m,
        airspeed_min_mps: -u.airspeed_shortfall_mps,
        airspeed_max_mps: 0.0,
        ..SimUncertainty::none()
    }
}

/// The wind column the planner plans in (halfway between deployment and target, at the
/// deployment time), sampled every [`COLUMN_STEP_M`] from `bottom_m` to `top_m`. The sim
/// shares its wind across threads, which a planner wind field does not promise to allow;
/// every non-GFS source depends on altitude only, so for them this is the field itself.
pub fn column_wind(
    wind: &dyn WindField,
    t_s: f64,
    (lat_deg, lon_deg): (f64, f64),
    bottom_m: f64,
    top_m: f64,
) -> WindProfile {
    let levels = ((top_m - bottom_m) / COLUMN_STEP_M).ceil().max(0.0) as usize;
    WindProfile::new(
        (0..=levels)
            .map(|i| {
                let z = bottom_m + i as f64 * COLUMN_STEP_M;
                (z, wind.wind_at(t_s, lat_deg, lon_deg, z))
            })
            .collect(),
    )
}

/// The sim ensemble of a planned mission: the scenario's airframe (kinematic model) released
/// [`RELEASE_ABOVE_M`] above the plan's deployment point, upwind of it by its own free-fall
/// drift, told the mission and parameters `Plan::vehicle` uploads (target last), flying the
/// scenario's wind column with its uncertainty set.
pub fn ensemble_from_plan(
    s: &Scenario,
    plan: &Plan,
    wind: &dyn WindField,
) -> Result<PlannedEnsemble, FromPlanError> {
    let deploy = plan
        .prediction
        .deployment
        .ok_or(FromPlanError::NoDeployment)?;
    let parafoil = s.parafoil.as_ref().ok_or(FromPlanError::NoParafoil)?;
    let target = plan.target;
    let frame = LocalFrame::new(target.lat_deg, target.lon_deg);
    let deploy_alt_m = deploy.alt_m;
    let column = (
        0.5 * (deploy.lat_deg + target.lat_deg),
        0.5 * (deploy.lon_deg + target.lon_deg),
    );
    let top_m = deploy_alt_m + RELEASE_ABOVE_M + COLUMN_STEP_M;
    let wind = Arc::new(column_wind(wind, deploy.t_s, column, target.alt_m, top_m));
    let vehicle = plan.vehicle(s);
    let route: Vec<(f64, f64, f64)> = vehicle
        .waypoints
        .iter()
        .map(|m| {
            let Ne {
                north_m: n,
                east_m: e,
            } = frame.to_local(m.lat_deg, m.lon_deg);
            (n, e, m.alt_m)
        })
        .collect();
    if route.is_empty() {
        return Err(FromPlanError::EmptyMission);
    }
    let airframe = parafoil
        .airframe()
        .map_err(|e| FromPlanError::Airframe(e.to_string()))?;
    let Ne {
        north_m: deploy_n,
        east_m: deploy_e,
    } = frame.to_local(deploy.lat_deg, deploy.lon_deg);
    let (fall_n, fall_e) = free_fall_drift(&airframe, &*wind, &frame, deploy_alt_m);
    // The parameters exactly as `Plan::vehicle` hands them over (named from the same table).
    let mut params = Params::defaults();
    for (name, value) in &vehicle.params {
        if let Some(p) = Param::from_name(name.as_bytes()) {
            params.set(p, *value as f32)?;
        }
    }
    let scenario = SimScenario {
        airframe,
        frame,
        ground_alt_m: target.alt_m,
        deploy_alt_m,
        wind,
        stage_m: s.plan.stage_m,
        uncertainty: uncertainty_from_plan(&s.uncertainty),
        sitl: SitlConfig {
            ground_alt_m: target.alt_m,
            ..SitlConfig::default()
        },
        model: ModelKind::Kinematic,
        params,
        final_approach: SimFinalMode::Firmware,
        release_above_m: RELEASE_ABOVE_M,
        feed: super::autopilot::FixFeed::Direct,
        truth_wind: None,
    };
    Ok(PlannedEnsemble {
        scenario,
        route: ReleasePlan {
            release_north_m: deploy_n - fall_n,
            release_east_m: deploy_e - fall_e,
            route,
        },
    })
}

/// How far (north, east) the packed airframe drifts falling from [`RELEASE_ABOVE_M`] above
/// `deploy_alt_m` down to it, starting at rest as every run does.
fn free_fall_drift(
    airframe: &Airframe,
    wind: &dyn WindField,
    frame: &LocalFrame,
    deploy_alt_m: f64,
) -> (f64, f64) {
    let mut fall = FreeFallBody {
        t_s: 0.0,
        pos: Vec3::new(0.0, 0.0, deploy_alt_m + RELEASE_ABOVE_M),
        sink_mps: 0.0,
        mass_kg: airframe.mass.mass_kg,
        cd_area_m2: airframe.packed.cd_area_m2,
        step_s: 0.05,
        vel_ned: Vec3::ZERO,
    };
    while fall.pos.z > deploy_alt_m {
        fall.step(wind, frame);
    }
    (fall.pos.x, fall.pos.y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::plan_scenario;
    use crate::sim::kinematic::KinematicParams;
    use crate::sim::montecarlo::{fly_one, summarize};
    use crate::wind::Wind;

    const EXAMPLE: &str = include_str!("../../scenarios/example.toml");

    fn example() -> (Scenario, Plan, Box<dyn WindField>) {
        let s: Scenario = EXAMPLE.parse().unwrap();
        let wind = s.wind_field(None).unwrap();
        let plan = plan_scenario(&s, wind.as_ref()).unwrap();
        (s, plan, wind)
    }

    #[test]
    fn the_planner_bounds_become_the_ensemble_draws() {
        let u = uncertainty_from_plan(&Uncertainty {
            wind_speed_mps: 1.5,
            wind_direction_deg: 10.0,
            start_m: 300.0,
            airspeed_shortfall_mps: 1.0,
            margin_m: 100.0,
        });
        assert_eq!(
            u,
            SimUncertainty {
                wind_speed_mps: 1.5,
                wind_dir_deg: 10.0,
                deploy_radius_m: 300.0,
                airspeed_min_mps: -1.0,
                airspeed_max_mps: 0.0,
                ..SimUncertainty::none()
            }
        );
    }

    #[test]
    fn the_column_holds_an_altitude_only_wind_at_every_level() {
        let profile = WindProfile::new(vec![
            (
                0.0,
                Wind {
                    east_mps: 2.0,
                    north_mps: 0.0,
                },
            ),
            (
                1000.0,
                Wind {
                    east_mps: 12.0,
                    north_mps: -4.0,
                },
            ),
        ]);
        let col = column_wind(&profile, 0.0, (39.0, -103.0), 0.0, 1000.0);
        assert_eq!(col.len(), 101);
        let w = col.at_alt(255.0);
        assert!((w.east_mps - 4.55).abs() < 1e-9 && (w.north_mps + 1.02).abs() < 1e-9);
    }

    #[test]
    fn the_sim_scenario_flies_the_plans_target_route_and_deployment() {
        let (s, plan, _) = example();
        let e = ensemble_from_plan(&s, &plan, s.wind_field(None).unwrap().as_ref()).unwrap();
        let sc = &e.scenario;
        assert_eq!(
            (sc.frame.origin_lat_deg, sc.frame.origin_lon_deg),
            (39.5450, -103.1630)
        );
        assert_eq!(sc.ground_alt_m, 1500.0);
        assert_eq!(sc.sitl.ground_alt_m, 1500.0);
        let deploy = plan.prediction.deployment.unwrap();
        assert_eq!(sc.deploy_alt_m, deploy.alt_m);
        // One route point per uploaded mission item, the target (frame origin) last.
        let mission = plan.vehicle(&s).waypoints;
        assert_eq!(e.route.route.len(), mission.len());
        let last = *e.route.route.last().unwrap();
        assert!(last.0.abs() < 1e-6 && last.1.abs() < 1e-6 && last.2 == 1500.0);
        for (r, m) in e.route.route.iter().zip(&mission) {
            let (lat, lon) = sc.frame.to_geo(Ne {
                north_m: r.0,
                east_m: r.1,
            });
            assert!((lat - m.lat_deg).abs() < 1e-9 && (lon - m.lon_deg).abs() < 1e-9);
        }
        // Released upwind of the deployment (the example's winds blow from the west):
        // within the drift of a 500 m fall at terminal speed in ≤ 35 m/s winds.
        let Ne {
            north_m: dn,
            east_m: de,
        } = sc.frame.to_local(deploy.lat_deg, deploy.lon_deg);
        let (rn, re) = (e.route.release_north_m, e.route.release_east_m);
        assert!(re < de, "release {re:.0} m east, deployment {de:.0} m east");
        assert!((rn - dn).hypot(re - de) < 35.0 * 500.0 / 30.0);
        assert_eq!(sc.uncertainty, uncertainty_from_plan(&s.uncertainty));
    }

    #[test]
    fn without_errors_the_planned_mission_lands_on_the_target() {
        // Deployed at 4 km, as the demo is.
        let s: Scenario = EXAMPLE
            .replace("deploy_alt_m = \"auto\"", "deploy_alt_m = 4000.0")
            .parse()
            .unwrap();
        let wind = s.wind_field(None).unwrap();
        let plan = plan_scenario(&s, wind.as_ref()).unwrap();
        let mut e = ensemble_from_plan(&s, &plan, wind.as_ref()).unwrap();
        e.scenario.uncertainty = SimUncertainty::none();
        let kin = KinematicParams::identify(&e.scenario.airframe).unwrap();
        let results: Vec<_> = (0..8)
            .map(|i| fly_one(&e.scenario, &kin, &e.route, 7, i).unwrap())
            .collect();
        assert!(results.iter().all(|r| r.landed));
        // The firmware flies the stages, then its terminal guidance homes on the target
        // (the mission's last item): with nothing but GPS noise, within 0.6 turn radius
        // (AIRSPEED_MPS / TURN_DPS, 77 m at the defaults) of it: over 100 runs of this
        // scenario the 95th percentile is 44 m.
        let p = &e.scenario.params;
        let radius_m =
            f64::from(p.get(Param::AirspeedMps)) / f64::from(p.get(Param::TurnDps)).to_radians();
        let worst = summarize(&results, 7).max_miss_m;
        println!("worst miss {worst:.1} m");
        assert!(worst < 0.6 * radius_m, "missed by {worst:.0} m");
    }
}
