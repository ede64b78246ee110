//! In-browser replanning: the planning panel's inputs become a planner `Scenario`, the
//! planner predicts and plans it (the same code the server runs), and the result is
//! flattened into what the map draws. Dragging the target recomputes this in a few tens
//! of milliseconds; the server's `/api/plan` stays the reference.

use homeward_planner::geo::{GeoPoint, LocalFrame, Ne};
use homeward_planner::mission::{plan_scenario, predict_scenario, Plan};
use homeward_planner::predict::parafoil::Steering;
use homeward_planner::predict::{predict, Stage, StageKind, State, Trajectory};
use homeward_planner::region::Convex;
use homeward_planner::scenario::parse_wind_file;
use homeward_planner::wind::WindField;
use homeward_wire::{MissionRequest, ParamSetting, RegionKind, Waypoint};

use crate::plan_inputs::PlanInputs;

/// A region polygon to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionRing {
    pub kind: RegionKind,
    pub robust: bool,
    pub alt_m: f64,
    /// (lat, lon), not closed.
    pub ring: Vec<(f64, f64)>,
}

/// A point of a drawn path: (lat, lon, alt_m).
pub type PathPoint = (f64, f64, f64);

/// Everything the plan layers draw.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanView {
    pub ascent: Vec<PathPoint>,
    pub burst: Option<PathPoint>,
    pub free_fall: Vec<PathPoint>,
    pub deployment: Option<PathPoint>,
    pub regions: Vec<RegionRing>,
    /// Stage-boundary altitudes that have a corridor polygon, highest first.
    pub corridor_alts_m: Vec<f64>,
    /// The mission: the route down to the final-approach aim, then the target.
    pub waypoints: Vec<Waypoint>,
    /// Firmware parameters the plan depends on (DEPLOY_ALT_M, …), sent with the mission.
    pub params: Vec<ParamSetting>,
    pub guided: Vec<PathPoint>,
    pub guided_miss_m: Option<f64>,
    pub unguided: Vec<PathPoint>,
    pub unguided_landing: Option<PathPoint>,
    pub target: (f64, f64),
    pub deploy_alt_m: Option<f64>,
    /// Burst and landing (guided, else as predicted), seconds after launch.
    pub burst_s: Option<f64>,
    pub landing_s: Option<f64>,
    /// Forecast winds for the wind chart: (alt_m, east_mps, north_mps) every 500 m.
    pub forecast_winds: Vec<(f64, f64, f64)>,
    /// What went wrong, if part of the plan could not be made.
    pub error: Option<String>,
}

/// Corridor polygons are drawn every this many stage boundaries (with 100 m stages, one
/// per 500 m of altitude: enough to see the funnel without hiding the map).
pub const CORRIDOR_EVERY: usize = 5;

/// Altitude step of the forecast-wind samples for the chart, m.
const WIND_CHART_STEP_M: f64 = 500.0;

fn points(t: &Trajectory, stage: StageKind) -> Vec<PathPoint> {
    t.stages
        .iter()
        .filter(|s| s.stage == stage)
        .flat_map(|s| s.points.iter().map(|p| (p.lat_deg, p.lon_deg, p.alt_m)))
        .collect()
}

fn all_points(t: &Trajectory) -> Vec<PathPoint> {
    t.stages
        .iter()
        .flat_map(|s| s.points.iter().map(|p| (p.lat_deg, p.lon_deg, p.alt_m)))
        .collect()
}

fn pp(s: &State) -> PathPoint {
    (s.lat_deg, s.lon_deg, s.alt_m)
}

fn ring(region: &Convex, frame: &LocalFrame) -> Vec<(f64, f64)> {
    let mut r: Vec<(f64, f64)> = region
        .vertices()
        .into_iter()
        .map(|(e, n)| {
            frame.to_geo(Ne {
                north_m: n,
                east_m: e,
            })
        })
        .collect();
    r.dedup();
    r
}

/// The landing regions (nominal, robust) and every `CORRIDOR_EVERY`-th corridor
/// (nominal, robust) above the last boundary; empty regions are left out.
fn region_rings(plan: &Plan) -> (Vec<RegionRing>, Vec<f64>) {
    let r = &plan.regions;
    let mut out = Vec::new();
    for robust in [false, true] {
        let v = ring(r.landing(robust), &plan.frame);
        if v.len() >= 3 {
            out.push(RegionRing {
                kind: RegionKind::Landing,
                robust,
                alt_m: *r.boundary_alts_m.last().unwrap_or(&0.0),
                ring: v,
            });
        }
    }
    let mut alts = Vec::new();
    let last = r.boundary_alts_m.len().saturating_sub(1);
    for k in (0..last).step_by(CORRIDOR_EVERY) {
        let alt_m = r.boundary_alts_m[k];
        let mut any = false;
        for (robust, set) in [(false, &r.nominal), (true, &r.robust)] {
            let v = ring(&set.corridor[k], &plan.frame);
            if v.len() >= 3 {
                any = true;
                out.push(RegionRing {
                    kind: RegionKind::Corridor,
                    robust,
                    alt_m,
                    ring: v,
                });
            }
        }
        if any {
            alts.push(alt_m);
        }
    }
    (out, alts)
}

fn forecast_winds(wind: &dyn WindField, inputs: &PlanInputs) -> Vec<(f64, f64, f64)> {
    let top = inputs.burst_alt_m.max(inputs.launch_alt_m);
    let mut out = Vec::new();
    let mut z = inputs.launch_alt_m;
    while z <= top {
        let w = wind.wind_at(0.0, inputs.launch_lat_deg, inputs.launch_lon_deg, z);
        out.push((z, w.east_mps, w.north_mps));
        z += WIND_CHART_STEP_M;
    }
    out
}

/// Predicts and plans the inputs. A failure of the plan (no corridor, no flyable path)
/// still returns the prediction, with the reason in `error`.
pub fn compute(inputs: &PlanInputs) -> PlanView {
    let mut view = PlanView {
        target: (inputs.target_lat_deg, inputs.target_lon_deg),
        ..PlanView::default()
    };
    let wind = match parse_wind_file(inputs.wind_format, inputs.wind_text.as_bytes(), None) {
        Ok(w) => w,
        Err(e) => {
            view.error = Some(e.to_string());
            return view;
        }
    };
    view.forecast_winds = forecast_winds(wind.as_ref(), inputs);
    let scenario = inputs.scenario();
    let prediction = match predict_scenario(&scenario, wind.as_ref()) {
        Ok(p) => p,
        Err(e) => {
            view.error = Some(e.to_string());
            return view;
        }
    };
    view.ascent = points(&prediction.trajectory, StageKind::Ascent);
    view.burst = Some(pp(&prediction.burst));
    view.burst_s = Some(prediction.burst.t_s);
    view.landing_s = Some(prediction.landing.t_s);
    view.free_fall = points(&prediction.trajectory, StageKind::FreeFall);
    view.deployment = prediction.deployment.as_ref().map(pp);
    view.deploy_alt_m = Some(prediction.deploy_alt_m);
    if let Ok(unguided) = predict_scenario(
        &inputs.unguided_scenario(prediction.deploy_alt_m),
        wind.as_ref(),
    ) {
        view.unguided = points(&unguided.trajectory, StageKind::Parachute);
        view.unguided_landing = Some(pp(&unguided.landing));
    }
    match plan_scenario(&scenario, wind.as_ref()) {
        Ok(plan) => {
            let (regions, alts) = region_rings(&plan);
            view.regions = regions;
            view.corridor_alts_m = alts;
            // What the vehicle will fly: the stages above terminal guidance, then the target.
            let vehicle = plan.vehicle(&scenario);
            view.waypoints = vehicle
                .waypoints
                .into_iter()
                .map(|m| Waypoint {
                    lat_deg: m.lat_deg,
                    lon_deg: m.lon_deg,
                    alt_m: m.alt_m,
                })
                .collect();
            view.params = vehicle
                .params
                .into_iter()
                .map(|(name, value)| ParamSetting {
                    name: name.into(),
                    value,
                })
                .collect();
            view.guided = all_points(&plan.guided);
            view.guided_miss_m = Some(plan.guided_miss_m);
            if let Some(l) = plan.guided.landing() {
                view.landing_s = Some(l.t_s);
            }
            if !inputs.waypoint_moves.is_empty() {
                fly_moved_waypoints(inputs, &plan, wind.as_ref(), &mut view);
            }
        }
        Err(e) => view.error = Some(e.to_string()),
    }
    view
}

/// What the upload sends for the plan: the route (its last item the target, which terminal
/// guidance homes on), the target again as the vehicle's home, the parameters. `None`
/// without a mission.
pub fn mission_request(view: &PlanView) -> Option<MissionRequest> {
    let target = view.waypoints.last()?;
    Some(MissionRequest {
        waypoints: view.waypoints.clone(),
        target: Some(*target),
        params: view.params.clone(),
        release_alt_m: view.burst.map(|b| b.2),
    })
    .filter(|r| !r.waypoints.is_empty())
}

/// Applies the hand-moved waypoints to the mission and flies the guided path through them
/// from the planned deployment point (the regions stay those of the plan).
fn fly_moved_waypoints(
    inputs: &PlanInputs,
    plan: &Plan,
    wind: &dyn WindField,
    view: &mut PlanView,
) {
    // The last item is the target itself: it moves with the target, not by hand.
    let last = view.waypoints.len().saturating_sub(1);
    for &(i, lat, lon) in &inputs.waypoint_moves {
        if let Some(w) = view.waypoints.get_mut(i).filter(|_| i < last) {
            w.lat_deg = lat;
            w.lon_deg = lon;
        }
    }
    let Some(deploy) = plan.prediction.deployment else {
        return;
    };
    let ground = inputs.target_alt_m;
    let points = view
        .waypoints
        .iter()
        .map(|w| GeoPoint {
            lat_deg: w.lat_deg,
            lon_deg: w.lon_deg,
            alt_m: w.alt_m,
        })
        .collect();
    let Ok(canopy) = inputs.parafoil().canopy() else {
        return;
    };
    let steering = Steering::Waypoints {
        points,
        capture_radius_m: inputs.capture_radius_m,
    };
    let stages = [
        Stage::parafoil(canopy, steering, ground + inputs.final_approach_agl_m),
        Stage::final_approach(canopy.sink_mps, ground),
    ];
    match predict(deploy, &stages, wind) {
        Ok(t) => {
            view.guided = all_points(&t);
            view.landing_s = t.landing().map(|l| l.t_s).or(view.landing_s);
            view.guided_miss_m = t.landing().map(|l| {
                homeward_planner::geo::ground_distance_m(
                    l.lat_deg,
                    l.lon_deg,
                    inputs.target_lat_deg,
                    inputs.target_lon_deg,
                )
            });
        }
        Err(e) => view.error = Some(format!("moved waypoints: {e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan_inputs::DEFAULT_BALLOON;
    use homeward_planner::predict::balloon::BalloonSpec;

    #[test]
    fn the_example_scenario_has_a_burst_landing_regions_and_waypoints() {
        let v = compute(&PlanInputs::default());
        assert_eq!(v.error, None);
        let burst = v.burst.unwrap();
        assert!((burst.2 - 28_000.0).abs() < 1.0, "burst at {}", burst.2);
        // Westerlies carry the balloon east of the launch.
        assert!(burst.1 > -104.0414);
        let landing = v
            .regions
            .iter()
            .filter(|r| r.kind == RegionKind::Landing)
            .count();
        assert_eq!(landing, 2, "nominal and robust landing regions");
        assert!(v.regions.iter().any(|r| r.kind == RegionKind::Corridor));
        assert!(!v.waypoints.is_empty());
        // The mission ends on the target.
        let last = v.waypoints.last().unwrap();
        assert_eq!((last.lat_deg, last.lon_deg), (39.5450, -103.1630));
    }

    #[test]
    fn a_5_m_s_climb_from_1592_m_bursts_at_28_km_after_5282_s_and_lands_later() {
        let v = compute(&PlanInputs::default());
        let burst_s = v.burst_s.unwrap();
        assert!(
            (burst_s - (28_000.0 - 1592.0) / 5.0).abs() < 2.0,
            "{burst_s}"
        );
        assert!(v.landing_s.unwrap() > burst_s + 600.0, "{:?}", v.landing_s);
    }

    #[test]
    fn the_robust_landing_region_lies_inside_the_nominal_one() {
        let v = compute(&PlanInputs::default());
        let area = |r: &RegionRing| {
            let n = r.ring.len();
            (0..n)
                .map(|i| {
                    let (a, b) = (r.ring[i], r.ring[(i + 1) % n]);
                    a.1 * b.0 - b.1 * a.0
                })
                .sum::<f64>()
                .abs()
                / 2.0
        };
        let find = |robust| {
            v.regions
                .iter()
                .find(|r| r.kind == RegionKind::Landing && r.robust == robust)
                .unwrap()
        };
        assert!(area(find(true)) < area(find(false)));
    }

    #[test]
    fn moving_the_target_moves_the_corridors_but_not_the_landing_region() {
        let a = compute(&PlanInputs::default());
        let b = compute(&PlanInputs {
            target_lat_deg: 39.58,
            target_lon_deg: -103.20,
            ..PlanInputs::default()
        });
        // The last of each kind: the stage nearest the ground, where the target matters.
        let pick = |v: &PlanView, kind| {
            v.regions
                .iter()
                .rev()
                .find(|r| r.kind == kind && !r.robust)
                .map(|r| r.ring.clone())
        };
        assert_eq!(pick(&a, RegionKind::Landing), pick(&b, RegionKind::Landing));
        assert_ne!(
            pick(&a, RegionKind::Corridor),
            pick(&b, RegionKind::Corridor)
        );
    }

    #[test]
    fn an_unreachable_target_keeps_the_prediction_and_says_why() {
        let v = compute(&PlanInputs {
            target_lat_deg: 40.5,
            target_lon_deg: -106.0,
            ..PlanInputs::default()
        });
        assert!(v.burst.is_some() && !v.ascent.is_empty());
        assert!(v.error.is_some());
    }

    #[test]
    fn a_malformed_wind_table_is_reported_with_its_line() {
        let v = compute(&PlanInputs {
            wind_text:
                "alt_unit = m\nspeed_unit = mps\nstep = 2000\nspeed = 4 x\ndirection = 1 2\n".into(),
            ..PlanInputs::default()
        });
        let e = v.error.unwrap();
        assert!(e.contains("line 4"), "{e}");
    }

    #[test]
    fn balloon_physics_replaces_the_fixed_burst_altitude() {
        let v = compute(&PlanInputs {
            balloon: Some(DEFAULT_BALLOON),
            ..PlanInputs::default()
        });
        let burst = v.burst.unwrap().2;
        // More free lift means more gas and a faster rise.
        let w = compute(&PlanInputs {
            balloon: Some(BalloonSpec {
                free_lift_kg: 3.0,
                ..DEFAULT_BALLOON
            }),
            ..PlanInputs::default()
        });
        assert!(
            (burst - 28_000.0).abs() > 1.0,
            "burst {burst} from the balloon, not the form"
        );
        assert!(
            w.ascent.len() < v.ascent.len(),
            "more free lift rises faster"
        );
    }

    #[test]
    fn a_waypoint_moved_by_hand_bends_the_guided_path_but_not_the_corridors() {
        let plain = compute(&PlanInputs::default());
        let w = plain.waypoints[1];
        let moved = compute(&PlanInputs {
            waypoint_moves: vec![(1, w.lat_deg + 0.02, w.lon_deg)],
            ..PlanInputs::default()
        });
        assert_eq!(moved.waypoints[1].lat_deg, w.lat_deg + 0.02);
        assert_eq!(moved.regions, plain.regions);
        assert_ne!(moved.guided, plain.guided);
        // The guided path now passes nearer the moved waypoint.
        let nearest = |v: &PlanView| {
            v.guided
                .iter()
                .map(|p| (p.0 - (w.lat_deg + 0.02)).hypot(p.1 - w.lon_deg))
                .fold(f64::MAX, f64::min)
        };
        assert!(nearest(&moved) < nearest(&plain));
    }

    #[test]
    fn the_upload_ends_the_route_at_the_target_and_sends_it_as_home_with_the_plans_parameters() {
        let v = compute(&PlanInputs::default());
        let r = mission_request(&v).unwrap();
        assert_eq!(r.waypoints, v.waypoints);
        assert_eq!(r.target, v.waypoints.last().copied());
        let param = |n: &str| r.params.iter().find(|p| p.name == n).map(|p| p.value);
        assert_eq!(param("DEPLOY_ALT_M"), v.deploy_alt_m);
        let i = PlanInputs::default();
        assert_eq!(param("CAPTURE_M"), Some(i.capture_radius_m));
        assert_eq!(param("FINAL_AGL_M"), Some(i.final_approach_agl_m));
        assert_eq!(
            param("GUIDE_MODE"),
            Some(1.0),
            "terminal guidance homes on the target"
        );
        // Every stage before the target lies above where terminal guidance takes over.
        let (t, stages) = r.waypoints.split_last().unwrap();
        assert!((t.alt_m - i.target_alt_m).abs() < 1e-6);
        let floor = i.target_alt_m + homeward_planner::mission::TERMINAL_AGL_M;
        assert!(!stages.is_empty() && stages.iter().all(|w| w.alt_m >= floor));
    }

    #[test]
    fn the_target_item_cannot_be_moved_by_hand() {
        let plain = compute(&PlanInputs::default());
        let last = plain.waypoints.len() - 1;
        let moved = compute(&PlanInputs {
            waypoint_moves: vec![(last, 40.0, -103.0)],
            ..PlanInputs::default()
        });
        assert_eq!(moved.waypoints[last], plain.waypoints[last]);
    }

    #[test]
    fn the_parachute_lands_downwind_of_the_deployment_point() {
        let v = compute(&PlanInputs::default());
        let (d, u) = (v.deployment.unwrap(), v.unguided_landing.unwrap());
        // Low-level winds blow from ~255°: toward the east-north-east.
        assert!(u.1 > d.1);
    }
}
