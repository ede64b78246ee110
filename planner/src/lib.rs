//! Homeward planner: the physics and planning of a return-to-point balloon flight.
//!
//! Invariant: this crate does no I/O and needs no threads or async runtime, so it runs
//! the same in the server, in the `homeward` CLI and in the wasm console.

pub mod atmosphere;
pub mod canopy;
pub mod crosswind;
pub mod deploy;
pub mod geo;
pub mod line_error;
pub mod mission;
pub mod output;
pub mod predict;
pub mod region;
pub mod replay;
pub mod scenario;
pub mod sim;
pub mod track;
pub mod units;
pub mod waypoints;
pub mod wind;
pub mod window;
