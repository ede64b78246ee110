//! Decoders: raw link records in, typed observations out. Pure, no I/O.

pub mod mavlink;
pub mod nmea;
