//! Wind: one field type that every flight stage and the simulator query.
//!
//! Winds are east/north components in m/s (the direction the air moves TO);
//! parsers convert from meteorological "blowing from" directions at the edge.

/// Horizontal wind vector, m/s; `east_mps` > 0 blows toward the east.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wind {
    pub east_mps: f64,
    pub north_mps: f64,
}

/// Anything that can tell the wind at a time and place.
pub trait WindField {
    /// Wind at `t_s` seconds after the field's reference time, at a position and
    /// geometric altitude above mean sea level.
    fn wind_at(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind;
}

/// The same wind everywhere: analytic test cases and calm-air runs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConstantWind(pub Wind);

impl WindField for ConstantWind {
    fn wind_at(&self, _t_s: f64, _lat_deg: f64, _lon_deg: f64, _alt_m: f64) -> Wind {
        self.0
    }
}
