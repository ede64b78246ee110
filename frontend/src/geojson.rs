//! Reading the GeoJSON the server sends (live reachable regions, Monte Carlo results)
//! into what the map draws: (lat, lon) pairs, RFC 7946 stores them as [lon, lat].

use serde_json::Value;

fn features(v: &Value) -> impl Iterator<Item = &Value> {
    v["features"].as_array().into_iter().flatten()
}

fn lat_lon(c: &Value) -> Option<(f64, f64)> {
    Some((c[1].as_f64()?, c[0].as_f64()?))
}

/// Landing points (lat, lon) of a Monte Carlo job's GeoJSON result: its Point features.
pub fn scatter_points(result: &Value) -> Vec<(f64, f64)> {
    features(result)
        .filter(|f| f["geometry"]["type"] == "Point")
        .filter_map(|f| lat_lon(&f["geometry"]["coordinates"]))
        .collect()
}

/// Outer rings of the Polygon features, without the closing point.
pub fn polygon_rings(collection: &Value) -> Vec<Vec<(f64, f64)>> {
    features(collection)
        .filter(|f| f["geometry"]["type"] == "Polygon")
        .filter_map(|f| {
            let ring: Vec<(f64, f64)> = f["geometry"]["coordinates"][0]
                .as_array()?
                .iter()
                .filter_map(lat_lon)
                .collect();
            let open = match (ring.first(), ring.last()) {
                (Some(a), Some(b)) if ring.len() > 1 && a == b => ring[..ring.len() - 1].to_vec(),
                _ => ring,
            };
            (open.len() >= 3).then_some(open)
        })
        .collect()
}

/// (lat, lon, alt) of a position; alt 0 when the position has none.
fn lat_lon_alt(c: &Value) -> Option<(f64, f64, f64)> {
    Some((c[1].as_f64()?, c[0].as_f64()?, c[2].as_f64().unwrap_or(0.0)))
}

fn line(f: &Value) -> Vec<(f64, f64, f64)> {
    f["geometry"]["coordinates"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(lat_lon_alt)
        .collect()
}

/// The server's plan (`POST /api/plan`, a GeoJSON FeatureCollection) as the map draws a
/// plan: trajectory by stage, deployment, landing and corridor regions, the mission and the
/// guided path. The console shows it for a launch hour it cannot plan itself (on the
/// server's forecast).
pub fn plan_view(server: &Value, target: (f64, f64)) -> crate::plan::PlanView {
    use crate::plan::{PlanView, RegionRing};
    use homeward_wire::{RegionKind, Waypoint};
    let kind = |f: &Value, k: &str| f["properties"]["kind"] == k;
    let stage = |name: &str| -> Vec<(f64, f64, f64)> {
        features(server)
            .filter(|f| kind(f, "trajectory") && f["properties"]["stage"] == name)
            .flat_map(line)
            .collect()
    };
    let ascent = stage("ascent");
    let regions: Vec<RegionRing> = features(server)
        .filter(|f| f["geometry"]["type"] == "Polygon")
        .filter_map(|f| {
            let kind = f["properties"]["kind"]
                .as_str()?
                .parse::<RegionKind>()
                .ok()?;
            let ring = polygon_rings(&serde_json::json!({ "features": [f] })).pop()?;
            Some(RegionRing {
                kind,
                robust: f["properties"]["robust"].as_bool().unwrap_or(false),
                alt_m: f["properties"]["alt_m"].as_f64().unwrap_or(0.0),
                ring,
            })
        })
        .collect();
    let mut corridor_alts_m: Vec<f64> = regions
        .iter()
        .filter(|r| r.kind == RegionKind::Corridor)
        .map(|r| r.alt_m)
        .collect();
    corridor_alts_m.sort_by(|a, b| b.total_cmp(a));
    corridor_alts_m.dedup();
    let props = &server["properties"];
    let waypoints = props["mission"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|m| {
            Some(Waypoint {
                lat_deg: m["lat_deg"].as_f64()?,
                lon_deg: m["lon_deg"].as_f64()?,
                alt_m: m["alt_m"].as_f64()?,
            })
        })
        .collect();
    PlanView {
        burst: ascent.last().copied(),
        ascent,
        free_fall: stage("free_fall"),
        deployment: features(server)
            .find(|f| kind(f, "deployment"))
            .and_then(|f| lat_lon_alt(&f["geometry"]["coordinates"])),
        regions,
        corridor_alts_m,
        waypoints,
        guided: features(server)
            .filter(|f| kind(f, "guided_path"))
            .flat_map(line)
            .collect(),
        guided_miss_m: props["guided_miss_m"].as_f64(),
        target,
        deploy_alt_m: props["deploy_alt_m"].as_f64(),
        ..PlanView::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_servers_plan_reads_back_as_the_plan_the_browser_makes() {
        // The server's answer is plan_geojson of the planner's plan: read it back and compare
        // with the browser's own flattening of the same plan.
        let inputs = crate::plan_inputs::PlanInputs::default();
        let browser = crate::plan::compute(&inputs);
        let s = inputs.scenario();
        let wind = s.wind_field(Some(inputs.wind_text.as_bytes())).unwrap();
        let plan = homeward_planner::mission::plan_scenario(&s, wind.as_ref()).unwrap();
        let server = homeward_planner::output::plan_geojson(&plan, 5);
        let v = plan_view(&server, browser.target);
        assert_eq!(v.waypoints.len(), plan.mission().len());
        assert_eq!(v.deploy_alt_m, browser.deploy_alt_m);
        assert_eq!(
            v.guided_miss_m.map(f64::round),
            browser.guided_miss_m.map(f64::round)
        );
        let d = |a: (f64, f64, f64), b: (f64, f64, f64)| (a.0 - b.0).abs().max((a.1 - b.1).abs());
        assert!(d(v.deployment.unwrap(), browser.deployment.unwrap()) < 1e-9);
        assert!(d(v.burst.unwrap(), browser.burst.unwrap()) < 1e-9);
        assert!(!v.ascent.is_empty() && !v.free_fall.is_empty() && !v.guided.is_empty());
        assert!(v
            .regions
            .iter()
            .any(|r| r.kind == homeward_wire::RegionKind::Landing && r.robust));
        assert!(!v.corridor_alts_m.is_empty());
        assert!(
            v.corridor_alts_m.windows(2).all(|w| w[0] > w[1]),
            "highest first"
        );
    }

    #[test]
    fn a_monte_carlo_result_gives_its_point_features_as_lat_lon() {
        let r = serde_json::json!({"type": "FeatureCollection", "features": [
            {"type": "Feature", "geometry": {"type": "Point", "coordinates": [-103.2, 39.5]}},
            {"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}}
        ]});
        assert_eq!(scatter_points(&r), vec![(39.5, -103.2)]);
    }

    #[test]
    fn a_closed_polygon_ring_comes_back_open_in_lat_lon_order() {
        let r = serde_json::json!({"type": "FeatureCollection", "features": [
            {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [[[-104, 39], [-103, 39], [-103, 40], [-104, 39]]]}},
            {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 1], [0, 0]]]}}
        ]});
        assert_eq!(
            polygon_rings(&r),
            vec![vec![(39.0, -104.0), (39.0, -103.0), (40.0, -103.0)]]
        );
    }
}
