//! Flight simulation: 6-DOF rigid-body and kinematic parafoil models, software in the
//! loop with the firmware's own autopilot, Monte Carlo landing dispersion.
//!
//! Layers, bottom up: airframe files and aerodynamics (`airframe`, `aero`, `trim`,
//! `apparent_mass`), vehicle models behind [`flight_model::FlightModel`] (`six_dof`,
//! `kinematic`, `free_fall`, `descent`), sensors and the autopilot boundary (`gps`,
//! `autopilot`), the closed loop (`sitl`), and ensembles (`scenario`, `montecarlo`).
//! Pure like the rest of the planner: text in, numbers and text out.

// Airframes and aerodynamics.
pub mod aero;
pub mod airframe;
pub mod apparent_mass;
pub mod trim;

// Vehicle models.
pub mod descent;
pub mod flight_model;
pub mod free_fall;
pub mod kinematic;
pub mod six_dof;
pub mod stability;

// Sensors, autopilot and the loop.
pub mod autopilot;
pub mod gps;
pub mod sitl;

// Scenarios and ensembles.
pub mod from_plan;
pub mod montecarlo;
pub mod perturbed_wind;
pub mod recorded;
pub mod scenario;
pub mod time_history;
pub mod wind_error;

// Small shared pieces.
pub mod random;
pub mod vec3;

pub use aero::Controls;
pub use airframe::{Airframe, AirframeError};
pub use six_dof::{BodyState, SixDof, SixDofOptions};
pub use trim::{glide_trim, GlideTrim};
