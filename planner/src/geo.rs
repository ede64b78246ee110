//! Positions on the Earth: a local east/north plane for planning and great-circle
//! distances for reporting misses. A sphere is plenty for the tens of km a flight spans.

/// Mean Earth radius (IUGG), m.
pub const EARTH_MEAN_RADIUS_M: f64 = 6_371_008.8;

/// A point on the ground or in the air, degrees and metres above mean sea level.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GeoPoint {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_m: f64,
}

/// Great-circle (haversine) distance between two points, m; altitude is ignored.
pub fn ground_distance_m(lat1_deg: f64, lon1_deg: f64, lat2_deg: f64, lon2_deg: f64) -> f64 {
    let (p1, p2) = (lat1_deg.to_radians(), lat2_deg.to_radians());
    let dp = p2 - p1;
    let dl = (lon2_deg - lon1_deg).to_radians();
    let a = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
    2.0 * EARTH_MEAN_RADIUS_M * a.sqrt().min(1.0).asin()
}

/// Initial great-circle bearing from point 1 to point 2, degrees clockwise from north in [0, 360).
pub fn bearing_deg(lat1_deg: f64, lon1_deg: f64, lat2_deg: f64, lon2_deg: f64) -> f64 {
    let (p1, p2) = (lat1_deg.to_radians(), lat2_deg.to_radians());
    let dl = (lon2_deg - lon1_deg).to_radians();
    let y = dl.sin() * p2.cos();
    let x = p1.cos() * p2.sin() - p1.sin() * p2.cos() * dl.cos();
    y.atan2(x).to_degrees().rem_euclid(360.0)
}

/// A point in a [`LocalFrame`], metres north and east of its origin. Named fields so that
/// no caller has to remember which of two bare numbers is which.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ne {
    pub north_m: f64,
    pub east_m: f64,
}

/// A flat north/east plane tangent at an origin (equirectangular): exact enough over
/// ~100 km, where flights and the planner's regions live, and trivially invertible.
/// Longitude differences are wrapped, so a frame is right across the antimeridian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    pub origin_lat_deg: f64,
    pub origin_lon_deg: f64,
    cos_lat: f64,
}

impl Default for LocalFrame {
    fn default() -> Self {
        Self::new(0.0, 0.0)
    }
}

impl LocalFrame {
    pub fn new(origin_lat_deg: f64, origin_lon_deg: f64) -> Self {
        Self {
            origin_lat_deg,
            origin_lon_deg,
            cos_lat: origin_lat_deg.to_radians().cos(),
        }
    }

    /// Where a latitude/longitude lies in this frame.
    pub fn to_local(&self, lat_deg: f64, lon_deg: f64) -> Ne {
        let dlon = wrap_lon_deg(lon_deg - self.origin_lon_deg);
        Ne {
            north_m: (lat_deg - self.origin_lat_deg).to_radians() * EARTH_MEAN_RADIUS_M,
            east_m: dlon.to_radians() * EARTH_MEAN_RADIUS_M * self.cos_lat,
        }
    }

    /// (lat_deg, lon_deg) of a point of this frame, longitude in [−180, 180).
    pub fn to_geo(&self, p: Ne) -> (f64, f64) {
        let lat = self.origin_lat_deg + (p.north_m / EARTH_MEAN_RADIUS_M).to_degrees();
        let lon =
            self.origin_lon_deg + (p.east_m / (EARTH_MEAN_RADIUS_M * self.cos_lat)).to_degrees();
        (lat, wrap_lon_deg(lon))
    }
}

/// Longitude wrapped into [−180, 180).
pub fn wrap_lon_deg(lon_deg: f64) -> f64 {
    let x = lon_deg + 180.0;
    // Already in range (nearly always), rem_euclid would return x itself: skip its fmod,
    // which is most of a local-to-geographic conversion.
    if (0.0..360.0).contains(&x) {
        x - 180.0
    } else {
        x.rem_euclid(360.0) - 180.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_skips_the_remainder_only_where_it_changes_nothing() {
        let mut xs = vec![
            -180.0,
            180.0,
            -180.000_000_000_000_03,
            179.999_999_999_999_97,
            -0.0,
            0.0,
            540.0,
            -540.0,
            1e300,
            f64::NAN,
            f64::INFINITY,
        ];
        xs.extend((0..200_000).map(|k| k as f64 * 0.004_567 - 457.0));
        for x in xs {
            let want = (x + 180.0).rem_euclid(360.0) - 180.0;
            assert_eq!(wrap_lon_deg(x).to_bits(), want.to_bits(), "{x}");
        }
    }

    #[test]
    fn one_degree_of_latitude_is_about_111_km() {
        let d = ground_distance_m(0.0, 0.0, 1.0, 0.0);
        assert!((d - EARTH_MEAN_RADIUS_M * std::f64::consts::PI / 180.0).abs() < 1e-6);
    }

    #[test]
    fn bearing_east_along_equator_is_90() {
        assert!((bearing_deg(0.0, 0.0, 0.0, 1.0) - 90.0).abs() < 1e-9);
        assert!((bearing_deg(10.0, 0.0, 9.0, 0.0) - 180.0).abs() < 1e-9);
    }

    #[test]
    fn local_frame_round_trips_and_matches_haversine_nearby() {
        let f = LocalFrame::new(39.6, -104.0);
        let (lat, lon) = f.to_geo(Ne {
            north_m: -15_000.0,
            east_m: 20_000.0,
        });
        let p = f.to_local(lat, lon);
        assert!((p.east_m - 20_000.0).abs() < 1e-6 && (p.north_m + 15_000.0).abs() < 1e-6);
        let d = ground_distance_m(39.6, -104.0, lat, lon);
        assert!((d - 25_000.0).abs() < 25.0, "{d}");
    }

    #[test]
    fn local_frame_is_continuous_across_the_antimeridian() {
        // Origin just west of 180°: a point 0.2° further east has longitude −179.9.
        let f = LocalFrame::new(-40.0, 179.9);
        let p = f.to_local(-40.0, -179.9);
        let expected_east_m = ground_distance_m(-40.0, 179.9, -40.0, -179.9);
        assert!(p.east_m > 0.0, "east of the origin, got {p:?}");
        assert!(
            (p.east_m - expected_east_m).abs() < 1.0,
            "{p:?} vs {expected_east_m}"
        );
        assert!(p.north_m.abs() < 1e-6);
        // And back: 10 km east of the origin is a longitude in [−180, 180).
        let (lat, lon) = f.to_geo(Ne {
            north_m: 0.0,
            east_m: 10_000.0,
        });
        assert!((-180.0..-179.0).contains(&lon), "{lon}");
        let back = f.to_local(lat, lon);
        assert!((back.east_m - 10_000.0).abs() < 1e-6, "{back:?}");
    }
}
