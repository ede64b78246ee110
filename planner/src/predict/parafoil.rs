//! Canopy flight under the parafoil: airspeed and sink rate from the canopy's
//! performance (scaled with density), steered toward the next waypoint with the
//! crosswind heading of thesis App. C, circling once inside the capture radius of the
//! final target (spiral mode: no net motion through the air, drift with the wind).

use super::{Stage, State, Velocity};
use crate::canopy::CanopyPerformance;
use crate::crosswind::air_velocity_for_track;
use crate::geo::{wrap_lon_deg, GeoPoint, EARTH_MEAN_RADIUS_M};
use crate::wind::{Wind, WindField};

pub const NAME: &str = "parafoil";

/// How the parafoil is steered.
#[derive(Debug, Clone, PartialEq)]
pub enum Steering {
    /// Hold one heading, degrees from north.
    Heading(f64),
    /// Fly to each waypoint in turn: the current one is the first whose altitude is below
    /// the payload's, so the plan's altitudes say when to move on; the last is the target.
    Waypoints {
        points: Vec<GeoPoint>,
        capture_radius_m: f64,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Parafoil {
    pub canopy: CanopyPerformance,
    pub steering: Steering,
    pub end_alt_m: f64,
}

impl Parafoil {
    /// Homing on a single target.
    pub fn homing(
        canopy: CanopyPerformance,
        target: GeoPoint,
        capture_radius_m: f64,
        end_alt_m: f64,
    ) -> Self {
        Self {
            canopy,
            steering: Steering::Waypoints {
                points: vec![target],
                capture_radius_m,
            },
            end_alt_m,
        }
    }

    /// The air velocity (east, north) to fly now: toward the current waypoint, crabbing
    /// across the wind when possible (else pointing straight at it); zero when circling
    /// inside the capture radius of the final target.
    pub fn air_velocity(&self, s: &State, wind: Wind, airspeed_mps: f64) -> (f64, f64) {
        match &self.steering {
            Steering::Heading(h) => {
                let h = h.to_radians();
                (airspeed_mps * h.sin(), airspeed_mps * h.cos())
            }
            Steering::Waypoints {
                points,
                capture_radius_m,
            } => {
                let Some(last) = points.last() else {
                    return (0.0, 0.0);
                };
                let next = points.iter().find(|p| p.alt_m < s.alt_m).unwrap_or(last);
                // Flat-earth offsets: waypoints are at most tens of km apart.
                let north = (next.lat_deg - s.lat_deg).to_radians() * EARTH_MEAN_RADIUS_M;
                let east = wrap_lon_deg(next.lon_deg - s.lon_deg).to_radians()
                    * EARTH_MEAN_RADIUS_M
                    * s.lat_deg.to_radians().cos();
                let d = east.hypot(north);
                if std::ptr::eq(next, last) && d <= *capture_radius_m || d == 0.0 {
                    return (0.0, 0.0);
                }
                let unit = (east / d, north / d);
                match air_velocity_for_track(unit, wind, airspeed_mps) {
                    Some((ae, an, _)) => (ae, an),
                    None => (airspeed_mps * unit.0, airspeed_mps * unit.1),
                }
            }
        }
    }
}

impl Stage for Parafoil {
    fn name(&self) -> &'static str {
        NAME
    }

    fn velocity(&self, s: &State, wind: &dyn WindField) -> Velocity {
        let w = wind.wind_at(s.t_s, s.lat_deg, s.lon_deg, s.alt_m);
        let v = self.canopy.airspeed_at(s.alt_m);
        let (ae, an) = self.air_velocity(s, w, v);
        Velocity {
            east_mps: w.east_mps + ae,
            north_mps: w.north_mps + an,
            up_mps: -self.canopy.sink_at(s.alt_m),
        }
    }

    fn end_alt_m(&self) -> Option<f64> {
        Some(self.end_alt_m)
    }

    fn is_done(&self, s: &State) -> bool {
        s.alt_m <= self.end_alt_m
    }

    fn step_s(&self) -> f64 {
        10.0
    }
}
