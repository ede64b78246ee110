//! Canopy flight under the parafoil: airspeed and sink rate from the canopy's
//! performance (scaled with density), steered toward the next waypoint with the
//! crosswind heading of thesis App. C, circling once inside the capture radius of the
//! final target (spiral mode: no net motion through the air, drift with the wind).

use super::{Stage, State, Velocity};
use crate::canopy::CanopyPerformance;
use crate::crosswind::heading_for_track;
use crate::geo::{bearing_deg, ground_distance_m, GeoPoint};
use crate::wind::WindField;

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

    /// The heading to fly now, or `None` to circle over the target.
    pub fn heading_deg(
        &self,
        s: &State,
        wind: crate::wind::Wind,
        airspeed_mps: f64,
    ) -> Option<f64> {
        match &self.steering {
            Steering::Heading(h) => Some(*h),
            Steering::Waypoints {
                points,
                capture_radius_m,
            } => {
                let last = points.last()?;
                let next = points.iter().find(|p| p.alt_m < s.alt_m).unwrap_or(last);
                let d = ground_distance_m(s.lat_deg, s.lon_deg, next.lat_deg, next.lon_deg);
                if std::ptr::eq(next, last) && d <= *capture_radius_m {
                    return None;
                }
                let track = bearing_deg(s.lat_deg, s.lon_deg, next.lat_deg, next.lon_deg);
                // Crab across the wind when possible, else point straight at the waypoint.
                Some(
                    heading_for_track(track, wind, airspeed_mps)
                        .map_or(track, |leg| leg.heading_deg),
                )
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
        let (ae, an) = match self.heading_deg(s, w, v) {
            Some(h) => (v * h.to_radians().sin(), v * h.to_radians().cos()),
            None => (0.0, 0.0),
        };
        Velocity {
            east_mps: w.east_mps + ae,
            north_mps: w.north_mps + an,
            up_mps: -self.canopy.sink_at(s.alt_m),
        }
    }

    fn is_done(&self, s: &State) -> bool {
        s.alt_m <= self.end_alt_m
    }

    fn step_s(&self) -> f64 {
        5.0
    }
}
