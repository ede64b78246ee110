//! Links: the serial devices the ground station reads (tracker NMEA, later autopilot MAVLink).

pub mod serial;
pub mod tracker;
