//! GeoJSON documents of predictions and plans, for the CLI, the server and the console.

use serde_json::{json, Value};

use crate::geo::wrap_lon_deg;
use crate::mission::{Plan, Prediction};
use crate::predict::{State, Trajectory};
use crate::region::geojson::region_features;

/// A Unix time as RFC 3339 UTC, to the second.
pub fn utc_string(unix_s: f64) -> Option<String> {
    let t = chrono::DateTime::from_timestamp(unix_s.round() as i64, 0)?;
    Some(t.format("%Y-%m-%dT%H:%M:%SZ").to_string())
}

fn point(kind: &str, s: &State, launch_unix_s: Option<i64>) -> Value {
    let mut props = json!({ "kind": kind, "alt_m": s.alt_m, "t_s": s.t_s });
    if let Some(t) = launch_unix_s.and_then(|l| utc_string(l as f64 + s.t_s)) {
        props["time_utc"] = json!(t);
    }
    json!({
        "type": "Feature",
        "geometry": { "type": "Point", "coordinates": [wrap_lon_deg(s.lon_deg), s.lat_deg, s.alt_m] },
        "properties": props,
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
                .map(|p| [wrap_lon_deg(p.lon_deg), p.lat_deg, p.alt_m])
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
    let t = p.launch_unix_s;
    f.push(point("burst", &p.burst, t));
    if let Some(d) = p.deployment.filter(|_| p.has_deployment()) {
        f.push(point("deployment", &d, t));
    }
    f.push(point("landing", &p.landing, t));
    let utc = |s: &State| t.and_then(|l| utc_string(l as f64 + s.t_s));
    json!({
        "type": "FeatureCollection",
        "features": f,
        "properties": {
            "ascent_rate_mps": p.ascent_rate_mps,
            "burst_alt_m": p.burst_alt_m,
            "deploy_alt_m": p.has_deployment().then_some(p.deploy_alt_m),
            "stability_ceiling_m": p.stability_ceiling_m,
            "miss_m": p.miss_m,
            "launch_utc": t.and_then(|l| utc_string(l as f64)),
            "burst_utc": utc(&p.burst),
            "landing_utc": utc(&p.landing),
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
        f.push(point("deployment", d, plan.prediction.launch_unix_s));
    }
    json!({
        "type": "FeatureCollection",
        "features": f,
        "properties": {
            "scenario_count": plan.regions.scenario_count,
            "deploy_alt_m": plan.prediction.deploy_alt_m,
            "stability_ceiling_m": plan.prediction.stability_ceiling_m,
            "objective": plan.waypoints.objective,
            "mission": plan.mission(),
            "guided_miss_m": plan.guided_miss_m,
            "feasible_paths": plan.waypoints.feasible_paths,
        },
    })
}
