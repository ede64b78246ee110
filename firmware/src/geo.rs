//! Positions and great-circle geometry on a spherical Earth.
//!
//! Latitude/longitude are kept as integer degrees × 1e7 (the MAVLink convention): f32 degrees
//! would quantise positions to ~0.5 m, too coarse against a 15 m capture radius. Differences
//! are taken in integers and only then converted to radians.

use crate::mathf::{atan2, sin_cos, sqrt};

/// Mean Earth radius (IUGG), metres.
pub const EARTH_RADIUS_M: f32 = 6_371_008.8;
const E7_TO_RAD: f32 = core::f32::consts::PI / 180.0 * 1e-7;
const HALF_TURN_E7: i32 = 1_800_000_000;
/// 360° in degE7 does not fit an i32; as a wrapping quantity it is 3.6e9 − 2^32.
const FULL_TURN_E7: i32 = (3_600_000_000u32) as i32;

/// A horizontal position, WGS-84 degrees × 1e7.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct GeoPoint {
    pub lat_deg_e7: i32,
    pub lon_deg_e7: i32,
}

impl GeoPoint {
    pub const fn new(lat_deg_e7: i32, lon_deg_e7: i32) -> Self {
        GeoPoint {
            lat_deg_e7,
            lon_deg_e7,
        }
    }

    /// From decimal degrees (for host code; rounds to 1e-7°, about 1 cm).
    pub fn from_deg(lat_deg: f64, lon_deg: f64) -> Self {
        let round = |v: f64| {
            let s = v * 1e7;
            (if s >= 0.0 { s + 0.5 } else { s - 0.5 }) as i32
        };
        GeoPoint::new(round(lat_deg), round(lon_deg))
    }

    pub fn lat_deg(&self) -> f64 {
        self.lat_deg_e7 as f64 * 1e-7
    }

    pub fn lon_deg(&self) -> f64 {
        self.lon_deg_e7 as f64 * 1e-7
    }
}

/// Longitude difference `to − from` wrapped into (−180°, 180°], in degE7, in i32 arithmetic.
/// The true difference (up to ±360°) may overflow i32; the wrapped difference is still right
/// modulo 2^32, and the wanted result always fits, so one wrapping turn fixes it.
fn dlon_e7(from: &GeoPoint, to: &GeoPoint) -> i32 {
    let d = to.lon_deg_e7.wrapping_sub(from.lon_deg_e7);
    let east = to.lon_deg_e7 > from.lon_deg_e7;
    let west = to.lon_deg_e7 < from.lon_deg_e7;
    // A sign opposite to the true direction means the subtraction overflowed (|true| ≥ 2^31).
    if east && !(0..=HALF_TURN_E7).contains(&d) {
        d.wrapping_sub(FULL_TURN_E7)
    } else if west && !(-HALF_TURN_E7 + 1..=0).contains(&d) {
        d.wrapping_add(FULL_TURN_E7)
    } else {
        d
    }
}

/// Initial bearing and distance of the great circle `from` → `to`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg {
    /// Initial true bearing, degrees in [0, 360).
    pub bearing_deg: f32,
    pub distance_m: f32,
}

/// Great-circle initial bearing `atan2(sin Δλ cos φ2, cos φ1 sin φ2 − sin φ1 cos φ2 cos Δλ)` and
/// haversine distance. The denominator is evaluated as `sin Δφ + 2 sin φ1 cos φ2 sin²(Δλ/2)`
/// (the same quantity) so that nothing cancels at short range in single precision.
pub fn leg(from: &GeoPoint, to: &GeoPoint) -> Leg {
    // |lat| <= 90e7, so the difference fits an i32 (and i32 → f32 is cheaper than i64 → f32).
    let dphi = to.lat_deg_e7.wrapping_sub(from.lat_deg_e7) as f32 * E7_TO_RAD;
    let dlam = dlon_e7(from, to) as f32 * E7_TO_RAD;
    let (sin_p1, cos_p1) = sin_cos(from.lat_deg_e7 as f32 * E7_TO_RAD);
    let (_, cos_p2) = sin_cos(to.lat_deg_e7 as f32 * E7_TO_RAD);
    let (sh_phi, ch_phi) = sin_cos(0.5 * dphi);
    let (sh_lam, ch_lam) = sin_cos(0.5 * dlam);
    let sin_dlam = 2.0 * sh_lam * ch_lam;
    let sin_dphi = 2.0 * sh_phi * ch_phi;
    let y = sin_dlam * cos_p2;
    let x = sin_dphi + 2.0 * sin_p1 * cos_p2 * sh_lam * sh_lam;
    let mut bearing_deg = atan2(y, x).to_degrees();
    if bearing_deg < 0.0 {
        bearing_deg += 360.0;
    }
    if bearing_deg >= 360.0 {
        bearing_deg -= 360.0;
    }
    let a = sh_phi * sh_phi + cos_p1 * cos_p2 * sh_lam * sh_lam;
    let a = a.clamp(0.0, 1.0);
    let h = sqrt(a);
    // Central angle 2·asin(h). Below h = 0.1 (about 1270 km) the odd series to h^5 is exact to
    // 5e-9 and saves the AVR a second square root and an arctangent.
    let c = if h < 0.1 {
        let h2 = h * h;
        2.0 * h * (1.0 + h2 * (1.0 / 6.0 + h2 * (3.0 / 40.0)))
    } else {
        2.0 * atan2(h, sqrt(1.0 - a))
    };
    let distance_m = EARTH_RADIUS_M * c;
    Leg {
        bearing_deg,
        distance_m,
    }
}

/// North and east metres of `p` from `origin` on a flat Earth about it, `cos_lat` being the
/// cosine of the origin's latitude. Always inlined: out of line, LLVM passes both points as
/// four integers and the arguments overflow onto the stack, which the AVR back end misreads
/// on the ATmega2560 (see firmware/README.md).
#[inline(always)]
pub fn local_ne_m(origin: &GeoPoint, p: &GeoPoint, cos_lat: f32) -> (f32, f32) {
    const M_PER_E7: f32 = E7_TO_RAD * EARTH_RADIUS_M;
    let dn = p.lat_deg_e7.wrapping_sub(origin.lat_deg_e7) as f32 * M_PER_E7;
    let de = dlon_e7(origin, p) as f32 * (M_PER_E7 * cos_lat);
    (dn, de)
}

/// Bearing and distance `from` → `to` on the flat Earth at their mean latitude: within 0.1 %
/// of the great circle (`leg`) out to 50 km, the bearing the mean of the great circle's along
/// the leg (its initial bearing differs by half the meridians' convergence, 0.2° for 50 km
/// east–west at 40°), for one sine/cosine, an arctangent and a square root where `leg` takes
/// four sine/cosines more: 1.2 KB of AVR flash and a quarter of the guidance step.
pub fn flat_leg(from: &GeoPoint, to: &GeoPoint) -> Leg {
    let mid_e7 = to.lat_deg_e7 / 2 + from.lat_deg_e7 / 2;
    let cos_mid = sin_cos(mid_e7 as f32 * E7_TO_RAD).1;
    let (n, e) = local_ne_m(to, from, cos_mid);
    let mut bearing_deg = atan2(-e, -n).to_degrees();
    if bearing_deg < 0.0 {
        bearing_deg += 360.0;
    }
    Leg {
        bearing_deg,
        distance_m: sqrt(n * n + e * e),
    }
}

/// Cosine of a point's latitude (for `local_ne_m`).
pub fn cos_lat(p: &GeoPoint) -> f32 {
    sin_cos(p.lat_deg_e7 as f32 * E7_TO_RAD).1
}

/// Wraps an angle into (−180°, 180°]: the turn that reaches it the short way (negative = left).
pub fn wrap_180(deg: f32) -> f32 {
    if !deg.is_finite() {
        return 0.0;
    }
    let mut d = deg;
    while d > 180.0 {
        d -= 360.0;
    }
    while d <= -180.0 {
        d += 360.0;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    const M_PER_DEG: f64 = EARTH_RADIUS_M as f64 * core::f64::consts::PI / 180.0;

    fn close(got: f32, want: f64, tol: f64) -> bool {
        (got as f64 - want).abs() <= tol
    }

    #[test]
    fn the_flat_leg_agrees_with_the_great_circle_out_to_50_km_but_for_meridian_convergence() {
        let from = GeoPoint::from_deg(40.0, -88.0);
        for k in 0..16 {
            let b = (k as f64 * 22.5).to_radians();
            for d_m in [50.0, 1_000.0, 10_000.0, 50_000.0] {
                let to = GeoPoint::from_deg(
                    40.0 + d_m * b.cos() / M_PER_DEG,
                    -88.0 + d_m * b.sin() / (M_PER_DEG * 40f64.to_radians().cos()),
                );
                let (g, f) = (leg(&from, &to), flat_leg(&from, &to));
                // Half the meridians' convergence: Δλ·sin φ / 2.
                let dlon_rad = d_m * b.sin() / (EARTH_RADIUS_M as f64 * 40f64.to_radians().cos());
                let half_convergence =
                    0.5 * (dlon_rad * 40f64.to_radians().sin()).to_degrees().abs();
                let db = wrap_180(g.bearing_deg - f.bearing_deg).abs() as f64;
                assert!(db < half_convergence + 0.01, "{g:?} {f:?}");
                assert!(
                    (g.distance_m / f.distance_m - 1.0).abs() < 1e-3,
                    "{g:?} {f:?}"
                );
            }
        }
    }

    #[test]
    fn bearings_along_the_axes_at_the_equator_are_the_cardinal_points() {
        let o = GeoPoint::from_deg(0.0, 0.0);
        assert!(close(
            leg(&o, &GeoPoint::from_deg(1.0, 0.0)).bearing_deg,
            0.0,
            1e-4
        ));
        assert!(close(
            leg(&o, &GeoPoint::from_deg(0.0, 1.0)).bearing_deg,
            90.0,
            1e-4
        ));
        assert!(close(
            leg(&o, &GeoPoint::from_deg(-1.0, 0.0)).bearing_deg,
            180.0,
            1e-4
        ));
        assert!(close(
            leg(&o, &GeoPoint::from_deg(0.0, -1.0)).bearing_deg,
            270.0,
            1e-4
        ));
    }

    #[test]
    fn initial_bearing_a_quarter_turn_east_on_a_parallel_is_atan_of_one_over_sin_lat() {
        // Same latitude φ, Δλ = 90°: tan θ = 1 / sin φ (closed form of the great-circle formula).
        let from = GeoPoint::from_deg(35.0, 45.0);
        let to = GeoPoint::from_deg(35.0, 135.0);
        let want = (1.0 / 35f64.to_radians().sin()).atan().to_degrees(); // 60.16°
        assert!(close(leg(&from, &to).bearing_deg, want, 1e-3));
    }

    #[test]
    fn one_degree_of_latitude_is_r_pi_over_180() {
        let l = leg(
            &GeoPoint::from_deg(36.0, -97.0),
            &GeoPoint::from_deg(37.0, -97.0),
        );
        assert!(close(l.distance_m, M_PER_DEG, 0.5), "{}", l.distance_m);
        assert!(close(l.bearing_deg, 0.0, 1e-4));
    }

    #[test]
    fn a_quarter_of_the_equator_is_r_pi_over_2() {
        let l = leg(
            &GeoPoint::from_deg(0.0, 0.0),
            &GeoPoint::from_deg(0.0, 90.0),
        );
        assert!(
            close(l.distance_m, M_PER_DEG * 90.0, 20.0),
            "{}",
            l.distance_m
        );
    }

    #[test]
    fn longitude_differences_beyond_half_a_turn_go_the_other_way_round() {
        let at = |lon_a: f64, lon_b: f64| {
            dlon_e7(
                &GeoPoint::from_deg(0.0, lon_a),
                &GeoPoint::from_deg(0.0, lon_b),
            )
        };
        assert_eq!(at(179.5, -179.5), 10_000_000);
        assert_eq!(at(-179.5, 179.5), -10_000_000);
        assert_eq!(at(-100.0, 100.0), -1_600_000_000);
        assert_eq!(at(100.0, -100.0), 1_600_000_000);
        assert_eq!(at(-180.0, 180.0), 0);
        assert_eq!(at(0.0, 180.0), 1_800_000_000);
        assert_eq!(at(0.0, -180.0), 1_800_000_000);
        assert_eq!(at(10.0, 20.0), 100_000_000);
    }

    #[test]
    fn distance_is_continuous_where_the_short_range_series_hands_over() {
        // h = 0.1 is a central angle of 2·asin(0.1) = 11.479°: compare both sides along a meridian.
        let o = GeoPoint::from_deg(0.0, 0.0);
        for deg in [11.4, 11.47, 11.49, 11.6] {
            let l = leg(&o, &GeoPoint::from_deg(deg, 0.0));
            assert!(
                close(l.distance_m, M_PER_DEG * deg, 2.0),
                "{deg}: {}",
                l.distance_m
            );
        }
    }

    #[test]
    fn crossing_the_antimeridian_goes_the_short_way() {
        let l = leg(
            &GeoPoint::from_deg(0.0, 179.5),
            &GeoPoint::from_deg(0.0, -179.5),
        );
        assert!(close(l.bearing_deg, 90.0, 1e-3));
        assert!(close(l.distance_m, M_PER_DEG, 0.5));
    }

    #[test]
    fn points_home_from_the_thesis_ground_test_start_150_ft_southeast() {
        // App. A: home 36.132332 N, 97.081171 W; the truck started 150 ft (45.72 m) to the SE.
        let home = GeoPoint::from_deg(36.132332, -97.081171);
        let d = 45.72 / core::f64::consts::SQRT_2;
        let start = GeoPoint::from_deg(
            36.132332 - d / M_PER_DEG,
            -97.081171 + d / (M_PER_DEG * 36.132332f64.to_radians().cos()),
        );
        let l = leg(&start, &home);
        assert!(close(l.bearing_deg, 315.0, 0.2), "{}", l.bearing_deg);
        assert!(close(l.distance_m, 45.72, 0.05), "{}", l.distance_m);
    }

    #[test]
    fn bearing_stays_accurate_a_few_metres_from_the_waypoint() {
        // 3 m due west at 36° N: single precision must not lose the direction.
        let wp = GeoPoint::from_deg(36.132332, -97.081171);
        let east = GeoPoint::from_deg(
            36.132332,
            -97.081171 + 3.0 / (M_PER_DEG * 36.132332f64.to_radians().cos()),
        );
        let l = leg(&east, &wp);
        assert!(close(l.bearing_deg, 270.0, 0.5), "{}", l.bearing_deg);
        assert!(close(l.distance_m, 3.0, 0.02), "{}", l.distance_m);
    }

    #[test]
    fn heading_error_wraps_into_the_half_open_interval() {
        assert_eq!(wrap_180(180.0), 180.0);
        assert_eq!(wrap_180(-180.0), 180.0);
        assert_eq!(wrap_180(190.0), -170.0);
        assert_eq!(wrap_180(-190.0), 170.0);
        assert_eq!(wrap_180(350.0 - 10.0), -20.0);
        assert_eq!(wrap_180(10.0 - 350.0), 20.0);
        assert_eq!(wrap_180(f32::NAN), 0.0);
    }
}
