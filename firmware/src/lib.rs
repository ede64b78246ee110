//! Homeward autopilot logic. `no_std` so that the same code runs on the ATmega and on the host.
//!
//! `guidance::Guidance::step` is the steering law; `params` holds every tunable.
#![no_std]

pub mod air;
pub mod autopilot;
pub mod geo;
pub mod gps;
pub mod guidance;
pub mod link;
pub mod mathf;
pub mod mavlink;
pub mod nmea;
pub mod params;
pub mod phase;
pub mod storage;
pub mod terminal;
