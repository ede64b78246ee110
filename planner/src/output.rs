//! GeoJSON documents of predictions and plans, for the CLI, the server and the console.

use serde_json::{json, Value};

use crate::mission::{Plan, Prediction};
use crate::predict::{State, Trajectory};
use crate::region::geojson::region_features;

fn point(kind: &str, s: &State) -> Value {
    json!({
        "type": "Feature",
        "geometry": { "type": "Point", "coordinates": [s.lon_deg, s.lat_deg, s.alt_m] },
        "properties": { "kind": kind, "alt_m": s.alt_m, "t_s": s.t_s },
    })
}

/// One LineString per stage, `kind` = `path_kind`, `stage` = the stage's name.
pub fn trajectory_features(t: &Trajectory, path_kind: &str) -> Vec<Value> {
    t.stages
        .iter()
        .filter(|s| s.points.len() >= 2)
        .map(|s| {
            let coords: Vec<[f64; 3]> = s
                .points
                .iter()
                .map(|p| [p.lon_deg, p.lat_deg, p.alt_m])
                .collect();
            json!({
                "type": "Feature",
                "geometry": { "type": "LineString", "coordinates": coords },
                "properties": { "kind": path_kind, "stage": s.stage },
            })
        })
        .collect()
}

pub fn prediction_geojson(p: &Prediction) -> Value {
    let mut f = trajectory_features(&p.trajectory, "trajectory");
    f.push(point("burst", &p.burst));
    if let Some(d) = &p.deployment {
        f.push(point("deployment", d));
    }
    f.push(point("landing", &p.landing));
    json!({
        "type": "FeatureCollection",
        "features": f,
        "properties": {
            "ascent_rate_mps": p.ascent_rate_mps,
            "burst_alt_m": p.burst_alt_m,
            "deploy_alt_m": p.deploy_alt_m,
            "miss_m": p.miss_m,
        },
    })
}

pub fn plan_geojson(plan: &Plan, region_every: usize) -> Value {
    let mut f = region_features(&plan.regions, &plan.frame, region_every);
    for (i, (w, l)) in plan
        .waypoints
        .waypoints
        .iter()
        .zip(&plan.waypoints.legs)
        .enumerate()
    {
        f.push(json!({
            "type": "Feature",
            "geometry": { "type": "Point", "coordinates": [w.lon_deg, w.lat_deg, w.alt_m] },
            "properties": {
                "kind": "waypoint", "index": i, "alt_m": w.alt_m, "robust": w.robust,
                "heading_deg": l.heading_deg, "flying_time_s": l.flying_time_s, "descent_time_s": l.descent_time_s,
            },
        }));
    }
    f.extend(trajectory_features(&plan.guided, "guided_path"));
    f.extend(trajectory_features(
        &plan.prediction.trajectory,
        "trajectory",
    ));
    if let Some(d) = &plan.prediction.deployment {
        f.push(point("deployment", d));
    }
    json!({
        "type": "FeatureCollection",
        "features": f,
        "properties": {
            "scenario_count": plan.regions.scenario_count,
            "deploy_alt_m": plan.prediction.deploy_alt_m,
            "objective": plan.waypoints.objective,
            "mission": plan.mission(),
            "guided_miss_m": plan.guided_miss_m,
            "feasible_paths": plan.waypoints.feasible_paths,
        },
    })
}
