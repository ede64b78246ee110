//! Decoders: raw link records in, typed observations out. Pure, no I/O.

pub mod nmea;
