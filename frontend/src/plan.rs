//! In-browser replanning: the planning panel's inputs become a planner `Scenario`, the
//! planner predicts and plans it (the same code the server runs), and the result is
//! flattened into what the map draws. Dragging the target recomputes this in a few tens
//! of milliseconds; the server's `/api/plan` stays the reference.

use homeward_planner::geo::{GeoPoint, LocalFrame};
use homeward_planner::mission::{plan_scenario, predict_scenario, Plan};
use homeward_planner::predict::balloon::{BalloonSpec, Gas};
use homeward_planner::predict::final_approach::FinalApproach;
use homeward_planner::predict::parafoil::{Parafoil, Steering};
use homeward_planner::predict::{predict, Stage, State, Trajectory};
use homeward_planner::region::{Convex, Uncertainty};
use homeward_planner::scenario::{
    parse_wind_file, Ascent, DeployAlt, FreeFallSpec, ParachuteSpec, ParafoilSpec, PlanSpec,
    Scenario, WindFormat, WindSpec,
};
use homeward_planner::wind::WindField;
use homeward_wire::Waypoint;

/// The planner's example winds (planner/scenarios/example.toml) in the table text form,
/// so the panel opens on a scenario whose target is reachable.
pub const DEFAULT_WIND_TABLE: &str = "\
# Directions are where the wind blows FROM (meteorological).
alt_unit = m
speed_unit = mps
step = 2000
base = 0
speed = 4 8 12 16 20 26 32 28 20 12 8 6 6 8 10 12
direction = 250 260 270 275 280 280 285 280 275 270 260 250 100 90 90 80
";

/// Every prediction input the planning panel shows, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanInputs {
    pub launch_lat_deg: f64,
    pub launch_lon_deg: f64,
    pub launch_alt_m: f64,
    /// Launch time, Unix ms (labels predicted times; the wind sources here are steady).
    pub launch_time_ms: i64,
    pub ascent_rate_mps: f64,
    pub burst_alt_m: f64,
    /// Balloon physics instead of the constant rate and burst altitude above.
    pub balloon: Option<BalloonSpec>,
    pub mass_kg: f64,
    pub drag_coefficient: f64,
    pub area_m2: f64,
    /// Sea-level airspeed and sink of the parafoil.
    pub airspeed_mps: f64,
    pub sink_mps: f64,
    /// `None`: automatic (thesis App. B).
    pub deploy_alt_m: Option<f64>,
    pub capture_radius_m: f64,
    pub final_approach_agl_m: f64,
    /// Sea-level rate of the round parachute drawn for comparison.
    pub parachute_rate_mps: f64,
    pub target_lat_deg: f64,
    pub target_lon_deg: f64,
    pub target_alt_m: f64,
    pub uncertainty: Uncertainty,
    pub stage_m: f64,
    pub wind_format: WindFormat,
    pub wind_text: String,
    /// Waypoints moved by hand on the map: (index in the mission, lat, lon). The guided
    /// path is flown through them; moving the target or the launch clears them.
    pub waypoint_moves: Vec<(usize, f64, f64)>,
}

impl Default for PlanInputs {
    /// The planner's example scenario (Deer Trail, Colorado).
    fn default() -> Self {
        Self {
            launch_lat_deg: 39.6082,
            launch_lon_deg: -104.0414,
            launch_alt_m: 1592.0,
            launch_time_ms: 0,
            ascent_rate_mps: 5.0,
            burst_alt_m: 28_000.0,
            balloon: None,
            mass_kg: 5.0,
            drag_coefficient: 0.8,
            area_m2: 0.0465,
            airspeed_mps: 9.0,
            sink_mps: 3.0,
            deploy_alt_m: None,
            capture_radius_m: 15.24,
            final_approach_agl_m: 304.8,
            parachute_rate_mps: 5.0,
            target_lat_deg: 39.5450,
            target_lon_deg: -103.1630,
            target_alt_m: 1500.0,
            uncertainty: Uncertainty {
                wind_speed_mps: 1.5,
                wind_direction_deg: 10.0,
                start_m: 300.0,
                airspeed_shortfall_mps: 1.0,
                margin_m: 100.0,
            },
            stage_m: 100.0,
            wind_format: WindFormat::Table,
            wind_text: DEFAULT_WIND_TABLE.to_string(),
            waypoint_moves: Vec::new(),
        }
    }
}

/// A 1200 g latex balloon on helium lifting the example's 5 kg payload: what the panel
/// offers when balloon physics is switched on.
pub const DEFAULT_BALLOON: BalloonSpec = BalloonSpec {
    balloon_mass_kg: 1.2,
    burst_diameter_m: 8.63,
    drag_coefficient: 0.3,
    gas: Gas::Helium,
    payload_mass_kg: 5.0,
    free_lift_kg: 1.5,
};

/// A region polygon to draw: `kind` is `landing` or `corridor`.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionRing {
    pub kind: &'static str,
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
    pub waypoints: Vec<Waypoint>,
    pub guided: Vec<PathPoint>,
    pub guided_miss_m: Option<f64>,
    pub unguided: Vec<PathPoint>,
    pub unguided_landing: Option<PathPoint>,
    pub target: (f64, f64),
    pub deploy_alt_m: Option<f64>,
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

impl PlanInputs {
    /// The scenario the planner runs (parafoil variant).
    pub fn scenario(&self) -> Scenario {
        Scenario {
            name: "console".into(),
            launch: GeoPoint {
                lat_deg: self.launch_lat_deg,
                lon_deg: self.launch_lon_deg,
                alt_m: self.launch_alt_m,
            },
            ascent: match self.balloon {
                Some(b) => Ascent {
                    rate_mps: None,
                    burst_alt_m: None,
                    balloon: Some(b),
                },
                None => Ascent {
                    rate_mps: Some(self.ascent_rate_mps),
                    burst_alt_m: Some(self.burst_alt_m),
                    balloon: None,
                },
            },
            free_fall: Some(FreeFallSpec {
                mass_kg: self.mass_kg,
                drag_coefficient: self.drag_coefficient,
                area_m2: self.area_m2,
            }),
            parafoil: Some(ParafoilSpec {
                airspeed_mps: self.airspeed_mps,
                sink_mps: self.sink_mps,
                density_scaled: true,
                deploy_alt_m: match self.deploy_alt_m {
                    Some(m) => DeployAlt::Metres(m),
                    None => DeployAlt::Word("auto".into()),
                },
                capture_radius_m: self.capture_radius_m,
                final_approach_agl_m: self.final_approach_agl_m,
            }),
            parachute: None,
            target: Some(GeoPoint {
                lat_deg: self.target_lat_deg,
                lon_deg: self.target_lon_deg,
                alt_m: self.target_alt_m,
            }),
            wind: WindSpec::File {
                path: "console".into(),
                format: self.wind_format,
                hours_after_run: None,
            },
            uncertainty: self.uncertainty,
            plan: PlanSpec {
                stage_m: self.stage_m,
                ..PlanSpec::default()
            },
        }
    }

    /// The scenario as the planner's TOML (planner/scenarios/example.toml), with the wind
    /// as a file the caller sends alongside: what the server's `/api/plan` takes, so the
    /// server can re-plan exactly what the browser planned.
    pub fn scenario_toml(&self) -> String {
        use std::fmt::Write;
        let f = |v: f64| format!("{v:?}");
        let mut t = String::from("name = \"console\"\n\n");
        let _ = writeln!(
            t,
            "[launch]\nlat_deg = {}\nlon_deg = {}\nalt_m = {}\n",
            f(self.launch_lat_deg),
            f(self.launch_lon_deg),
            f(self.launch_alt_m)
        );
        match &self.balloon {
            Some(b) => {
                let gas = match b.gas {
                    Gas::Helium => "helium",
                    Gas::Hydrogen => "hydrogen",
                };
                let _ = writeln!(
                    t,
                    "[ascent.balloon]\nballoon_mass_kg = {}\nburst_diameter_m = {}\ndrag_coefficient = {}\ngas = \"{gas}\"\npayload_mass_kg = {}\nfree_lift_kg = {}\n",
                    f(b.balloon_mass_kg),
                    f(b.burst_diameter_m),
                    f(b.drag_coefficient),
                    f(b.payload_mass_kg),
                    f(b.free_lift_kg)
                );
            }
            None => {
                let _ = writeln!(
                    t,
                    "[ascent]\nrate_mps = {}\nburst_alt_m = {}\n",
                    f(self.ascent_rate_mps),
                    f(self.burst_alt_m)
                );
            }
        }
        let _ = writeln!(
            t,
            "[free_fall]\nmass_kg = {}\ndrag_coefficient = {}\narea_m2 = {}\n",
            f(self.mass_kg),
            f(self.drag_coefficient),
            f(self.area_m2)
        );
        let deploy = self.deploy_alt_m.map_or_else(|| "\"auto\"".to_string(), f);
        let _ = writeln!(
            t,
            "[parafoil]\nairspeed_mps = {}\nsink_mps = {}\ndensity_scaled = true\ndeploy_alt_m = {deploy}\ncapture_radius_m = {}\nfinal_approach_agl_m = {}\n",
            f(self.airspeed_mps),
            f(self.sink_mps),
            f(self.capture_radius_m),
            f(self.final_approach_agl_m)
        );
        let _ = writeln!(
            t,
            "[target]\nlat_deg = {}\nlon_deg = {}\nalt_m = {}\n",
            f(self.target_lat_deg),
            f(self.target_lon_deg),
            f(self.target_alt_m)
        );
        let format = match self.wind_format {
            WindFormat::Table => "table",
            WindFormat::Wyoming => "wyoming",
            WindFormat::Csv => "csv",
            WindFormat::Nmea => "nmea",
            WindFormat::Gfs => "gfs",
        };
        let _ = writeln!(
            t,
            "[wind]\nsource = \"file\"\npath = \"console\"\nformat = \"{format}\"\n"
        );
        let u = &self.uncertainty;
        let _ = writeln!(
            t,
            "[uncertainty]\nwind_speed_mps = {}\nwind_direction_deg = {}\nstart_m = {}\nairspeed_shortfall_mps = {}\nmargin_m = {}\n",
            f(u.wind_speed_mps),
            f(u.wind_direction_deg),
            f(u.start_m),
            f(u.airspeed_shortfall_mps),
            f(u.margin_m)
        );
        let _ = writeln!(t, "[plan]\nstage_m = {}", f(self.stage_m));
        t
    }

    /// The same flight under a round parachute opened at `deploy_alt_m`: the unguided
    /// landing the parafoil is compared with.
    fn unguided_scenario(&self, deploy_alt_m: f64) -> Scenario {
        let mut s = self.scenario();
        s.parafoil = None;
        s.parachute = Some(ParachuteSpec {
            descent_rate_mps: self.parachute_rate_mps,
            deploy_alt_m: Some(deploy_alt_m),
        });
        s
    }
}

fn points(t: &Trajectory, stage: &str) -> Vec<PathPoint> {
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
        .map(|(e, n)| frame.to_geo(e, n))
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
                kind: "landing",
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
                    kind: "corridor",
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
    view.ascent = points(&prediction.trajectory, "ascent");
    view.burst = Some(pp(&prediction.burst));
    view.free_fall = points(&prediction.trajectory, "free_fall");
    view.deployment = prediction.deployment.as_ref().map(pp);
    view.deploy_alt_m = Some(prediction.deploy_alt_m);
    if let Ok(unguided) = predict_scenario(
        &inputs.unguided_scenario(prediction.deploy_alt_m),
        wind.as_ref(),
    ) {
        view.unguided = points(&unguided.trajectory, "parachute");
        view.unguided_landing = Some(pp(&unguided.landing));
    }
    match plan_scenario(&scenario, wind.as_ref()) {
        Ok(plan) => {
            let (regions, alts) = region_rings(&plan);
            view.regions = regions;
            view.corridor_alts_m = alts;
            view.waypoints = plan
                .mission()
                .into_iter()
                .map(|m| Waypoint {
                    lat_deg: m.lat_deg,
                    lon_deg: m.lon_deg,
                    alt_m: m.alt_m,
                })
                .collect();
            view.guided = all_points(&plan.guided);
            view.guided_miss_m = Some(plan.guided_miss_m);
            if !inputs.waypoint_moves.is_empty() {
                fly_moved_waypoints(inputs, &plan, wind.as_ref(), &mut view);
            }
        }
        Err(e) => view.error = Some(e.to_string()),
    }
    view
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
    let stages: Vec<Box<dyn Stage>> = vec![
        Box::new(Parafoil {
            canopy: homeward_planner::canopy::CanopyPerformance {
                airspeed_mps: inputs.airspeed_mps,
                sink_mps: inputs.sink_mps,
                density_scaled: true,
            },
            steering: Steering::Waypoints {
                points,
                capture_radius_m: inputs.capture_radius_m,
            },
            end_alt_m: ground + inputs.final_approach_agl_m,
        }),
        Box::new(FinalApproach {
            sink_mps: inputs.sink_mps,
            end_alt_m: ground,
        }),
    ];
    match predict(deploy, &stages, wind) {
        Ok(t) => {
            view.guided = all_points(&t);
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

/// Parses the name of a wind format as the panel's selector spells it.
pub fn wind_format(name: &str) -> Option<WindFormat> {
    Some(match name {
        "table" => WindFormat::Table,
        "wyoming" => WindFormat::Wyoming,
        "csv" => WindFormat::Csv,
        "nmea" => WindFormat::Nmea,
        _ => return None,
    })
}

/// Guesses an uploaded wind file's format from its content (Wyoming's column header,
/// NMEA sentences, the table's `key = value` lines), else from its name; CSV otherwise.
pub fn wind_format_for_file(name: &str, text: &str) -> WindFormat {
    let lower = name.to_ascii_lowercase();
    let first = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("");
    if text.contains("PRES") && text.contains("HGHT") || lower.contains("wyoming") {
        WindFormat::Wyoming
    } else if text.contains("$GPGGA") || text.contains("$GNGGA") || lower.ends_with(".nmea") {
        WindFormat::Nmea
    } else if first.contains('=') {
        WindFormat::Table
    } else {
        WindFormat::Csv
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_example_scenario_has_a_burst_landing_regions_and_waypoints() {
        let v = compute(&PlanInputs::default());
        assert_eq!(v.error, None);
        let burst = v.burst.unwrap();
        assert!((burst.2 - 28_000.0).abs() < 1.0, "burst at {}", burst.2);
        // Westerlies carry the balloon east of the launch.
        assert!(burst.1 > -104.0414);
        let landing = v.regions.iter().filter(|r| r.kind == "landing").count();
        assert_eq!(landing, 2, "nominal and robust landing regions");
        assert!(v.regions.iter().any(|r| r.kind == "corridor"));
        assert!(!v.waypoints.is_empty());
        // The mission ends on the target.
        let last = v.waypoints.last().unwrap();
        assert_eq!((last.lat_deg, last.lon_deg), (39.5450, -103.1630));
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
                .find(|r| r.kind == "landing" && r.robust == robust)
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
        let pick = |v: &PlanView, kind| {
            v.regions
                .iter()
                .find(|r| r.kind == kind && !r.robust)
                .map(|r| r.ring.clone())
        };
        assert_eq!(pick(&a, "landing"), pick(&b, "landing"));
        assert_ne!(pick(&a, "corridor"), pick(&b, "corridor"));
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
        // The guided path now reaches further north.
        let north = |v: &PlanView| v.guided.iter().map(|p| p.0).fold(f64::MIN, f64::max);
        assert!(north(&moved) > north(&plain));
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
    fn uploaded_wind_files_are_recognised_by_their_content() {
        let wyoming = "Sounding\n   PRES   HGHT   TEMP\n";
        assert_eq!(wind_format_for_file("x.txt", wyoming), WindFormat::Wyoming);
        assert_eq!(
            wind_format_for_file("flight.txt", "$GPGGA,1,2*00\n"),
            WindFormat::Nmea
        );
        assert_eq!(
            wind_format_for_file("w.txt", DEFAULT_WIND_TABLE),
            WindFormat::Table
        );
        assert_eq!(
            wind_format_for_file("w.csv", "alt_m,speed_mps,direction_deg\n0,3,270\n"),
            WindFormat::Csv
        );
    }

    #[test]
    fn the_scenario_toml_reads_back_as_the_same_scenario() {
        let mut inputs = PlanInputs {
            deploy_alt_m: Some(4200.5),
            ..PlanInputs::default()
        };
        let back: Scenario = inputs.scenario_toml().parse().unwrap();
        assert_eq!(back, inputs.scenario());
        inputs.balloon = Some(DEFAULT_BALLOON);
        inputs.deploy_alt_m = None;
        inputs.wind_format = WindFormat::Wyoming;
        let back: Scenario = inputs.scenario_toml().parse().unwrap();
        assert_eq!(back, inputs.scenario());
    }

    #[test]
    fn the_parachute_lands_downwind_of_the_deployment_point() {
        let v = compute(&PlanInputs::default());
        let (d, u) = (v.deployment.unwrap(), v.unguided_landing.unwrap());
        // Low-level winds blow from ~255°: toward the east-north-east.
        assert!(u.1 > d.1);
    }
}
