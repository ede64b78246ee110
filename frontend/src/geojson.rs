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

#[cfg(test)]
mod tests {
    use super::*;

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
