//! A scenario's flight end to end: build the stages, predict the flight, and plan the
//! guided descent (regions, waypoints, nominal guided path).

use crate::deploy::automatic_deployment_alt_m;
use crate::geo::{ground_distance_m, GeoPoint, LocalFrame, Ne};
use crate::predict::descent::{DensityLaw, Drag};
use crate::predict::parafoil::Steering;
use crate::predict::{predict, Stage, StageKind, State, Trajectory};
use crate::region::{descent_stages, regions, Regions};
use crate::scenario::{DeployAlt, InvalidScenario, Scenario, ScenarioError};
use crate::waypoints::{plan_waypoints, MissionItem, WaypointPlan};
use crate::wind::WindField;

/// Altitude step of the automatic deployment-altitude scan, m.
const DEPLOY_SCAN_STEP_M: f64 = 50.0;

/// A predicted flight with its key points.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Prediction {
    pub trajectory: Trajectory,
    pub burst: State,
    pub deployment: Option<State>,
    pub landing: State,
    pub deploy_alt_m: f64,
    /// Ascent rate and burst altitude used (from balloon physics when given).
    pub ascent_rate_mps: f64,
    pub burst_alt_m: f64,
    /// Distance from the landing to the target, if there is one, m.
    pub miss_m: Option<f64>,
    /// The launch, Unix seconds, when the scenario gives it: states' `t_s` count from it.
    pub launch_unix_s: Option<i64>,
    /// The parafoil's stability ceiling (`sim::stability`), m MSL, when it has an airframe.
    pub stability_ceiling_m: Option<f64>,
}

impl Prediction {
    /// True when a canopy opens below the burst (a free fall first, or a parafoil's
    /// deployment), not a parachute open from the burst on.
    pub fn has_deployment(&self) -> bool {
        self.deployment.is_some_and(|d| {
            d.alt_m < self.burst.alt_m || self.trajectory.first(StageKind::Parafoil).is_some()
        })
    }
}

/// The guided-descent plan. The regions and waypoints cover the controlled descent
/// from deployment to the final-approach aim point; the mission ends with the target.
#[derive(Debug, Clone)]
pub struct Plan {
    pub prediction: Prediction,
    pub frame: LocalFrame,
    pub regions: Regions,
    pub waypoints: WaypointPlan,
    /// The flight following the waypoints from deployment to the ground.
    pub guided: Trajectory,
    pub guided_miss_m: f64,
    pub target: GeoPoint,
}

impl Plan {
    /// The mission to upload: the planner's stages down to where terminal guidance takes
    /// over (TERMINAL_AGL_M above the target), then the target itself. Left out are the
    /// stages below that and the planner's last waypoint, the thesis spiral's aim upwind of
    /// the target: terminal guidance homes on the route's last point and plans its own final
    /// into the wind.
    pub fn mission(&self) -> Vec<MissionItem> {
        let mut m = self.waypoints.mission();
        m.pop();
        m.retain(|w| w.alt_m >= self.target.alt_m + TERMINAL_AGL_M);
        m.push(MissionItem {
            lat_deg: self.target.lat_deg,
            lon_deg: self.target.lon_deg,
            alt_m: self.target.alt_m,
        });
        m
    }
}

/// Height above the target from which the vehicle's terminal guidance takes over: the stage
/// waypoints below it are left out. It covers a lap of the upwind pattern and the approach
/// (about 400 + 300 m for the thesis parafoil at the firmware defaults), and from it the
/// canopy reaches ~3 km in still air, far more than the stages' drift leaves to make up.
pub const TERMINAL_AGL_M: f64 = 1000.0;

/// What goes to the vehicle for a plan. The hand-over: [`Plan::mission`], the planner's stages
/// down to TERMINAL_AGL_M above the target, then the target, which is also the vehicle's home
/// (the ground terminal guidance and FINAL_AGL_M count height from). Once the stages are
/// flown, the firmware's terminal guidance (GUIDE_MODE 1) homes on the target: an upwind
/// pattern while there is height to lose, an approach, a final into the wind.
#[derive(Debug, Clone, PartialEq)]
pub struct VehiclePlan {
    pub waypoints: Vec<MissionItem>,
    pub target: GeoPoint,
    /// Firmware parameters by their MAVLink names (`homeward_firmware::params::DEFS`).
    pub params: Vec<(&'static str, f64)>,
    /// The release the plan assumes (burst, or the cut-down below it), m.
    pub release_alt_m: f64,
}

impl Plan {
    /// The plan as the vehicle must hold it: route, target, and the parameters it depends on
    /// (deployment altitude, capture radius, final-approach height and the spiral it starts,
    /// cut-down if the scenario sets one).
    pub fn vehicle(&self, s: &Scenario) -> VehiclePlan {
        use homeward_firmware::params::Param;
        let name = |p: Param| p.def().name;
        let mut params = vec![(name(Param::DeployAltM), self.prediction.deploy_alt_m)];
        if let Some(p) = &s.parafoil {
            params.push((name(Param::CaptureM), p.capture_radius_m));
            params.push((name(Param::FinalAglM), p.final_approach_agl_m));
            params.push((name(Param::GuideMode), 1.0));
        }
        if s.ascent.cut_alt_m.is_some() {
            params.push((name(Param::CutAltM), self.prediction.burst_alt_m));
        }
        VehiclePlan {
            waypoints: self.mission(),
            target: self.target,
            params,
            release_alt_m: self.prediction.burst_alt_m,
        }
    }
}

/// The ascent rate and release altitude, m/s and m: the burst (given, or from the balloon's
/// physics), or the cut-down below it.
pub fn ascent_rate_and_burst(s: &Scenario) -> Result<(f64, f64), ScenarioError> {
    let (rate_mps, burst_alt_m) = match (&s.ascent.balloon, s.ascent.rate_mps, s.ascent.burst_alt_m)
    {
        (Some(b), _, _) => {
            let e = b.estimate().map_err(InvalidScenario::from)?;
            (e.ascent_rate_mps, s.launch.alt_m + e.burst_alt_m)
        }
        (None, Some(rate_mps), Some(burst_alt_m)) => (rate_mps, burst_alt_m),
        _ => return Err(InvalidScenario::AscentForm.into()),
    };
    Ok((
        rate_mps,
        s.ascent
            .cut_alt_m
            .map_or(burst_alt_m, |c| c.min(burst_alt_m)),
    ))
}

/// Height step of the final-approach drift integration, m.
const AIM_STEP_M: f64 = 10.0;

/// Where to start the final-approach spiral so that its drift ends on the target: the
/// target moved upwind by the wind drift of the spiral from `final_approach_agl_m`
/// down to the ground, integrated in the column over the target at time `t_s`.
pub fn final_approach_aim(s: &Scenario, wind: &dyn WindField, t_s: f64) -> Option<GeoPoint> {
    let (p, target) = (s.parafoil.as_ref()?, s.target?);
    let canopy = s.canopy()?;
    let top = target.alt_m + p.final_approach_agl_m;
    let (mut de, mut dn, mut z) = (0.0, 0.0, top);
    while z > target.alt_m {
        let dz = AIM_STEP_M.min(z - target.alt_m);
        let mid = z - dz / 2.0;
        let w = wind.wind_at(t_s, target.lat_deg, target.lon_deg, mid);
        let dt = dz / canopy.sink_at(mid);
        de += w.east_mps * dt;
        dn += w.north_mps * dt;
        z -= dz;
    }
    let frame = LocalFrame::new(target.lat_deg, target.lon_deg);
    let (lat_deg, lon_deg) = frame.to_geo(Ne {
        north_m: -dn,
        east_m: -de,
    });
    Some(GeoPoint {
        lat_deg,
        lon_deg,
        alt_m: top,
    })
}

/// The canopy stages from deployment to the ground, steering to `steering` if a parafoil
/// (by default homing on the final-approach aim point).
fn canopy_stages(
    s: &Scenario,
    wind: &dyn WindField,
    t_s: f64,
    steering: Option<Steering>,
) -> Vec<Stage> {
    let ground = s.ground_alt_m();
    let mut out = Vec::new();
    if let (Some(p), Some(canopy), Some(aim)) =
        (&s.parafoil, s.canopy(), final_approach_aim(s, wind, t_s))
    {
        let steering = steering.unwrap_or(Steering::Waypoints {
            points: vec![aim],
            capture_radius_m: p.capture_radius_m,
        });
        out.push(Stage::parafoil(
            canopy,
            steering,
            ground + p.final_approach_agl_m,
        ));
        out.push(Stage::final_approach(canopy.sink_mps, ground));
    } else if let Some(c) = &s.parachute {
        out.push(Stage::parachute(
            DensityLaw::fixed_dynamic_pressure(c.descent_rate_mps),
            ground,
        ));
    }
    out
}

/// Predicts the scenario's flight: ascent, free fall to the deployment altitude
/// (automatic or given), canopy flight homing on the target, final approach.
pub fn predict_scenario(s: &Scenario, wind: &dyn WindField) -> Result<Prediction, ScenarioError> {
    let (ascent_rate_mps, burst_alt_m) = ascent_rate_and_burst(s)?;
    let launch = State {
        t_s: 0.0,
        lat_deg: s.launch.lat_deg,
        lon_deg: s.launch.lon_deg,
        alt_m: s.launch.alt_m,
    };
    let up = [Stage::ascent(ascent_rate_mps, burst_alt_m)];
    let mut trajectory = predict(launch, &up, wind)?;
    let burst = trajectory.landing().unwrap_or(launch);
    let ground = s.ground_alt_m();
    let stability_ceiling_m = match &s.parafoil {
        Some(p) => p.stability_ceiling_m()?,
        None => None,
    };
    let deploy_alt_m = match (&s.parafoil, &s.parachute) {
        (Some(p), _) => {
            let canopy = p.canopy()?;
            // Automatic deployment stays where the canopy's glide is stable; an explicit
            // height is the team's call, and the output says when it is above.
            let top = burst.alt_m;
            let auto_top = stability_ceiling_m.map_or(top, |c| c.min(top));
            match p.deploy_alt_m {
                DeployAlt::Metres(m) => m.min(top),
                DeployAlt::Word(_) => automatic_deployment_alt_m(
                    wind,
                    &burst,
                    &canopy,
                    ground + p.final_approach_agl_m,
                    auto_top,
                    DEPLOY_SCAN_STEP_M,
                )?,
            }
        }
        (None, Some(c)) => c.deploy_alt_m.unwrap_or(burst.alt_m).min(burst.alt_m),
        (None, None) => burst.alt_m,
    };
    let mut down = Vec::new();
    if deploy_alt_m < burst.alt_m {
        if let Some(f) = s.free_fall {
            let drag = Drag {
                mass_kg: f.mass_kg,
                drag_coefficient: f.drag_coefficient,
                area_m2: f.area_m2,
            };
            down.push(Stage::free_fall(drag, deploy_alt_m));
        }
    }
    down.extend(canopy_stages(s, wind, burst.t_s, None));
    let rest = predict(burst, &down, wind)?;
    trajectory.stages.extend(rest.stages);
    let landing = trajectory.landing().unwrap_or(burst);
    let miss_m = s
        .target
        .map(|t| ground_distance_m(landing.lat_deg, landing.lon_deg, t.lat_deg, t.lon_deg));
    Ok(Prediction {
        deployment: trajectory.deployment(),
        trajectory,
        burst,
        landing,
        deploy_alt_m,
        ascent_rate_mps,
        burst_alt_m,
        miss_m,
        launch_unix_s: s.launch_unix_s(),
        stability_ceiling_m,
    })
}

/// The controlled descent's feasible regions, from the predicted deployment down to the
/// final-approach aim, in the local frame of the deployment point.
#[derive(Debug, Clone)]
pub struct Reach {
    pub frame: LocalFrame,
    pub regions: Regions,
    /// Where the final approach starts (its drift then ends on the target).
    pub aim: GeoPoint,
    /// The aim in `frame`, (east, north) m.
    pub aim_local: (f64, f64),
}

impl Reach {
    /// The aim lies in the robust landing region: the target is reachable whatever the
    /// uncertainty set does.
    pub fn reachable(&self) -> bool {
        let (x, y) = self.aim_local;
        self.regions.landing(true).contains(x, y, 1.0)
    }

    /// How far inside the robust landing region the aim is, m (negative outside).
    pub fn margin_m(&self) -> Option<f64> {
        let (x, y) = self.aim_local;
        self.regions.landing(true).margin_m(x, y)
    }

    /// The robust landing region's point nearest the aim: where the payload can be
    /// brought instead when the target is out of reach.
    pub fn nearest_reachable(&self) -> Option<GeoPoint> {
        let (x, y) = self.aim_local;
        let (east_m, north_m) = self.regions.landing(true).nearest(x, y)?;
        let (lat_deg, lon_deg) = self.frame.to_geo(Ne { north_m, east_m });
        Some(GeoPoint {
            lat_deg,
            lon_deg,
            alt_m: self.aim.alt_m,
        })
    }
}

/// The regions of the controlled descent of a predicted flight.
pub fn reach(
    s: &Scenario,
    wind: &dyn WindField,
    prediction: &Prediction,
) -> Result<Reach, ScenarioError> {
    let (Some(canopy), Some(target)) = (s.canopy(), s.target) else {
        return Err(ScenarioError::NotPlannable);
    };
    let deploy = prediction.deployment.ok_or(ScenarioError::NoDeployment)?;
    // Winds depend on altitude only in the planning model: take the column halfway
    // between the deployment point and the target, at the deployment time.
    let (col_lat, col_lon) = (
        0.5 * (deploy.lat_deg + target.lat_deg),
        0.5 * (deploy.lon_deg + target.lon_deg),
    );
    let column = |z: f64| wind.wind_at(deploy.t_s, col_lat, col_lon, z);
    // The controlled descent ends where the final-approach spiral begins, over the aim point.
    let aim = final_approach_aim(s, wind, deploy.t_s).ok_or(ScenarioError::NotPlannable)?;
    if deploy.alt_m <= aim.alt_m + s.plan.stage_m {
        return Err(ScenarioError::NoControlledDescent {
            deploy_alt_m: deploy.alt_m,
            aim_alt_m: aim.alt_m,
        });
    }
    let stages = descent_stages(column, &canopy, deploy.alt_m, aim.alt_m, s.plan.stage_m);
    let frame = LocalFrame::new(deploy.lat_deg, deploy.lon_deg);
    let aim_ne = frame.to_local(aim.lat_deg, aim.lon_deg);
    let aim_local = (aim_ne.east_m, aim_ne.north_m);
    let regions = regions(&stages, (0.0, 0.0), aim_local, &s.uncertainty);
    Ok(Reach {
        frame,
        regions,
        aim,
        aim_local,
    })
}

/// Plans the guided descent: regions from the predicted deployment point to the target,
/// waypoints through the robust corridor, and the flight that follows them.
pub fn plan_scenario(s: &Scenario, wind: &dyn WindField) -> Result<Plan, ScenarioError> {
    if s.canopy().is_none() || s.target.is_none() {
        return Err(ScenarioError::NotPlannable);
    }
    let prediction = predict_scenario(s, wind)?;
    let reach = reach(s, wind, &prediction)?;
    plan_in_reach(s, wind, prediction, reach)
}

/// Waypoints through the robust corridor of `reach` and the flight that follows them.
pub fn plan_in_reach(
    s: &Scenario,
    wind: &dyn WindField,
    prediction: Prediction,
    reach: Reach,
) -> Result<Plan, ScenarioError> {
    let (Some(target), Some(p)) = (s.target, &s.parafoil) else {
        return Err(ScenarioError::NotPlannable);
    };
    let deploy = prediction.deployment.ok_or(ScenarioError::NoDeployment)?;
    let Reach {
        frame,
        regions,
        aim_local,
        ..
    } = reach;
    let waypoints = plan_waypoints(&regions, &frame, (0.0, 0.0), aim_local, &s.plan.waypoints)?;
    let points: Vec<GeoPoint> = waypoints
        .mission()
        .iter()
        .map(|m| GeoPoint {
            lat_deg: m.lat_deg,
            lon_deg: m.lon_deg,
            alt_m: m.alt_m,
        })
        .collect();
    let guided_stages = canopy_stages(
        s,
        wind,
        deploy.t_s,
        Some(Steering::Waypoints {
            points,
            capture_radius_m: p.capture_radius_m,
        }),
    );
    let guided = predict(deploy, &guided_stages, wind)?;
    let end = guided.landing().unwrap_or(deploy);
    let guided_miss_m = ground_distance_m(end.lat_deg, end.lon_deg, target.lat_deg, target.lon_deg);
    Ok(Plan {
        prediction,
        frame,
        regions,
        waypoints,
        guided,
        guided_miss_m,
        target,
    })
}
