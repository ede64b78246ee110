//! Wind: one field type that every flight stage and the simulator query.
//!
//! Winds are east/north components in m/s (the direction the air moves TO);
//! parsers convert from meteorological "blowing from" directions at the edge.
//! Between levels every source interpolates the components, never speed and angle,
//! so a wind veering through calm does not spin through the opposite direction.

pub mod ascent;
pub mod csv;
#[cfg(feature = "grib")]
pub mod gfs;
pub mod profile;
pub mod sounding;
pub mod table;

pub use profile::WindProfile;

use crate::geo::{LocalFrame, Ne};

/// Horizontal wind vector, m/s; `east_mps` > 0 blows toward the east.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wind {
    pub east_mps: f64,
    pub north_mps: f64,
}

impl Wind {
    /// From a speed and the meteorological direction the wind blows FROM (degrees
    /// clockwise from north): a 270° wind blows toward the east.
    pub fn from_speed_and_direction_from(speed_mps: f64, from_deg: f64) -> Self {
        let to = (from_deg + 180.0).to_radians();
        Self {
            east_mps: speed_mps * to.sin(),
            north_mps: speed_mps * to.cos(),
        }
    }

    pub fn speed_mps(&self) -> f64 {
        self.east_mps.hypot(self.north_mps)
    }

    /// Meteorological direction (blowing FROM), degrees in [0, 360); 0 for calm.
    pub fn direction_from_deg(&self) -> f64 {
        if self.speed_mps() == 0.0 {
            return 0.0;
        }
        (self.east_mps.atan2(self.north_mps).to_degrees() + 180.0).rem_euclid(360.0)
    }

    /// Linear blend of components: `self` at `f` = 0, `other` at `f` = 1.
    pub fn lerp(self, other: Wind, f: f64) -> Wind {
        Wind {
            east_mps: self.east_mps + (other.east_mps - self.east_mps) * f,
            north_mps: self.north_mps + (other.north_mps - self.north_mps) * f,
        }
    }
}

/// Anything that can tell the wind at a time and place.
pub trait WindField {
    /// Wind at `t_s` seconds after the field's reference time, at a position and
    /// geometric altitude above mean sea level.
    fn wind_at(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind;

    /// [`Self::wind_at`] at `ne` in `frame`. Fields that vary with height only skip the
    /// conversion to latitude and longitude: the simulator asks every model step.
    fn wind_at_local(&self, t_s: f64, frame: &LocalFrame, ne: Ne, alt_m: f64) -> Wind {
        let (lat, lon) = frame.to_geo(ne);
        self.wind_at(t_s, lat, lon, alt_m)
    }

    /// The field itself when it is a height-only profile: a caller asking along a path can
    /// then keep its place in the levels ([`WindProfile::at_alt_near`]).
    fn as_profile(&self) -> Option<&WindProfile> {
        None
    }
}

impl<T: WindField + ?Sized> WindField for &T {
    fn wind_at(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind {
        (**self).wind_at(t_s, lat_deg, lon_deg, alt_m)
    }

    fn wind_at_local(&self, t_s: f64, frame: &LocalFrame, ne: Ne, alt_m: f64) -> Wind {
        (**self).wind_at_local(t_s, frame, ne, alt_m)
    }

    fn as_profile(&self) -> Option<&WindProfile> {
        (**self).as_profile()
    }
}

impl<T: WindField + ?Sized> WindField for Box<T> {
    fn wind_at(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind {
        (**self).wind_at(t_s, lat_deg, lon_deg, alt_m)
    }

    fn wind_at_local(&self, t_s: f64, frame: &LocalFrame, ne: Ne, alt_m: f64) -> Wind {
        (**self).wind_at_local(t_s, frame, ne, alt_m)
    }

    fn as_profile(&self) -> Option<&WindProfile> {
        (**self).as_profile()
    }
}

/// A field read once and flown from another time origin: its time 0 is `offset_s` after
/// the inner field's (one forecast, many launch times).
#[derive(Debug, Clone, Copy)]
pub struct TimeShifted<W> {
    pub inner: W,
    pub offset_s: f64,
}

impl<W: WindField> WindField for TimeShifted<W> {
    fn wind_at(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind {
        self.inner
            .wind_at(t_s + self.offset_s, lat_deg, lon_deg, alt_m)
    }
}

/// The same wind everywhere: analytic test cases and calm-air runs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConstantWind(pub Wind);

impl WindField for ConstantWind {
    fn wind_at(&self, _t_s: f64, _lat_deg: f64, _lon_deg: f64, _alt_m: f64) -> Wind {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn west_wind_blows_toward_the_east() {
        let w = Wind::from_speed_and_direction_from(10.0, 270.0);
        assert!((w.east_mps - 10.0).abs() < 1e-12 && w.north_mps.abs() < 1e-12);
        assert!((w.direction_from_deg() - 270.0).abs() < 1e-9);
    }

    #[test]
    fn north_wind_blows_toward_the_south() {
        let w = Wind::from_speed_and_direction_from(5.0, 0.0);
        assert!((w.north_mps + 5.0).abs() < 1e-12 && w.east_mps.abs() < 1e-12);
        assert!(
            w.direction_from_deg().abs() < 1e-9 || (w.direction_from_deg() - 360.0).abs() < 1e-9
        );
    }
}
