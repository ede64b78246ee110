//! Flat-earth local frame: north/east metres about an origin ↔ latitude/longitude.
//! Descents cover tens of km at most, where this is well inside GPS noise.

/// Mean earth radius, m (IUGG).
pub const MEAN_EARTH_RADIUS_M: f64 = 6_371_008.8;

/// Local tangent-plane origin; x north, y east.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Degrees of longitude per metre east at the origin (cached: every model step uses it).
    lon_deg_per_m: f64,
}

impl Default for LocalFrame {
    fn default() -> Self {
        Self::new(0.0, 0.0)
    }
}

impl LocalFrame {
    pub fn new(lat_deg: f64, lon_deg: f64) -> Self {
        Self {
            lat_deg,
            lon_deg,
            lon_deg_per_m: (1.0 / (MEAN_EARTH_RADIUS_M * lat_deg.to_radians().cos())).to_degrees(),
        }
    }

    /// (lat, lon) in degrees of a point `north_m`, `east_m` from the origin.
    pub fn to_geodetic(&self, north_m: f64, east_m: f64) -> (f64, f64) {
        let lat = self.lat_deg + (north_m / MEAN_EARTH_RADIUS_M).to_degrees();
        (lat, self.lon_deg + east_m * self.lon_deg_per_m)
    }

    /// (north, east) in metres of a geodetic point.
    pub fn to_local(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        let north = (lat_deg - self.lat_deg).to_radians() * MEAN_EARTH_RADIUS_M;
        let east = (lon_deg - self.lon_deg).to_radians()
            * MEAN_EARTH_RADIUS_M
            * self.lat_deg.to_radians().cos();
        (north, east)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_and_geodetic_round_trip() {
        let f = LocalFrame::new(40.0, -88.0);
        let (lat, lon) = f.to_geodetic(1234.0, -5678.0);
        let (n, e) = f.to_local(lat, lon);
        assert!((n - 1234.0).abs() < 1e-6 && (e + 5678.0).abs() < 1e-6);
    }

    #[test]
    fn one_degree_of_latitude_is_about_111_km() {
        let (lat, _) = LocalFrame::new(0.0, 0.0).to_geodetic(111_195.0, 0.0);
        assert!((lat - 1.0).abs() < 1e-4);
    }
}
