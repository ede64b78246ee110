//! Homeward autopilot logic. `no_std` so that the same code runs on the ATmega and on the host.
//!
//! `guidance::Guidance::step` is the steering law; `params` holds every tunable.
#![no_std]
// `lpm` (reading constants kept in flash, `mavlink::sha256`) is inline assembly.
#![cfg_attr(target_arch = "avr", feature(asm_experimental_arch))]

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
