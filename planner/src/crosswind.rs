//! Flying a straight leg across a wind (thesis App. C): the heading that keeps the
//! ground track on the leg, and whether one exists.
//!
//! With the wind's cross-track component `c = avel·sin φ` (φ the angle between the wind
//! and the track), the air velocity must cancel it: `PS·sin δ = −c` for a heading offset δ
//! from the track, so the leg is flyable only if `|avel·sin φ| ≤ PS` and the resulting
//! ground speed along the track is positive.

use crate::wind::Wind;

/// The heading and speed that fly a track across a wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrosswindLeg {
    /// Heading to fly, degrees clockwise from north in [0, 360).
    pub heading_deg: f64,
    /// Ground speed along the track, m/s.
    pub ground_speed_mps: f64,
}

/// The heading that flies `track_deg` over the ground at full `airspeed_mps` in `wind`,
/// or `None` if the crosswind exceeds the airspeed or the wind pushes it backwards.
pub fn heading_for_track(track_deg: f64, wind: Wind, airspeed_mps: f64) -> Option<CrosswindLeg> {
    let t = track_deg.to_radians();
    let (air_e, air_n, ground) = air_velocity_for_track((t.sin(), t.cos()), wind, airspeed_mps)?;
    Some(CrosswindLeg {
        heading_deg: air_e.atan2(air_n).to_degrees().rem_euclid(360.0),
        ground_speed_mps: ground,
    })
}

/// The same without angles, for inner loops: given the track's unit vector (east,
/// north), the air velocity (east, north) to fly and the ground speed along the track.
pub fn air_velocity_for_track(
    track_unit: (f64, f64),
    wind: Wind,
    airspeed_mps: f64,
) -> Option<(f64, f64, f64)> {
    let (te, tn) = track_unit;
    let along = wind.east_mps * te + wind.north_mps * tn;
    // Cross-track wind to the right of the track (right normal = (tn, −te)).
    let cross_right = wind.east_mps * tn - wind.north_mps * te;
    if cross_right.abs() > airspeed_mps {
        return None;
    }
    // Cancel it: the air velocity's right component is −cross_right.
    let right = -cross_right;
    let forward = (airspeed_mps * airspeed_mps - right * right).sqrt();
    let ground = along + forward;
    if ground <= 0.0 {
        return None;
    }
    Some((forward * te + right * tn, forward * tn - right * te, ground))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crosswind_from_the_west_needs_a_heading_west_of_the_track() {
        // Track north, 10 m/s blowing toward the east, 20 m/s airspeed: crab 30° left.
        let leg = heading_for_track(
            0.0,
            Wind {
                east_mps: 10.0,
                north_mps: 0.0,
            },
            20.0,
        )
        .unwrap();
        assert!((leg.heading_deg - 330.0).abs() < 1e-9);
        assert!((leg.ground_speed_mps - 20.0 * 30f64.to_radians().cos()).abs() < 1e-9);
    }

    #[test]
    fn satisfies_the_app_c_relation_ps_sin_theta_plus_phi_equals_avel_sin_phi() {
        // App. C axes: wind `avel` along +x (east), ground track at φ from +x, heading θ
        // from −x, so x = avel − PS·cos θ = r·cos φ and y = PS·sin θ = r·sin φ.
        let (avel, ps) = (6.0_f64, 15.0_f64);
        for phi_deg in [10.0_f64, 40.0, 90.0, 135.0] {
            let phi = phi_deg.to_radians();
            let track_deg = 90.0 - phi_deg;
            let leg = heading_for_track(
                track_deg,
                Wind {
                    east_mps: avel,
                    north_mps: 0.0,
                },
                ps,
            )
            .unwrap();
            let h = leg.heading_deg.to_radians();
            let theta = h.cos().atan2(-h.sin());
            assert!(
                (ps * (theta + phi).sin() - avel * phi.sin()).abs() < 1e-9,
                "φ = {phi_deg}"
            );
            let (x, y) = (avel - ps * theta.cos(), ps * theta.sin());
            assert!(
                (y.atan2(x) - phi).abs() < 1e-9,
                "ground track off the leg at φ = {phi_deg}"
            );
            assert!((x.hypot(y) - leg.ground_speed_mps).abs() < 1e-9);
        }
    }

    #[test]
    fn crosswind_stronger_than_airspeed_is_not_flyable() {
        assert!(heading_for_track(
            0.0,
            Wind {
                east_mps: 12.0,
                north_mps: 0.0
            },
            10.0
        )
        .is_none());
        // |avel·sin φ| = 12·sin 30° = 6 ≤ 10 is flyable, at the same wind speed.
        assert!(heading_for_track(
            30.0,
            Wind {
                east_mps: 0.0,
                north_mps: 12.0
            },
            10.0
        )
        .is_some());
    }

    #[test]
    fn headwind_stronger_than_airspeed_is_not_flyable() {
        assert!(heading_for_track(
            0.0,
            Wind {
                east_mps: 0.0,
                north_mps: -12.0
            },
            10.0
        )
        .is_none());
    }
}
