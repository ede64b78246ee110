//! Homeward autopilot logic. `no_std` so that the same code runs on the ATmega and on the host.
#![no_std]

pub mod mavlink;
