//! Flight simulation: 6-DOF rigid-body and kinematic parafoil models, software in the
//! loop with the firmware's guidance, Monte Carlo dispersion.

pub mod aero;
pub mod airframe;
pub mod apparent_mass;
pub mod geo;
pub mod six_dof;
pub mod trim;
pub mod vec3;

pub use aero::Controls;
pub use airframe::{Airframe, AirframeError};
pub use six_dof::{BodyState, SixDof, SixDofOptions};
pub use trim::{glide_trim, GlideTrim};
pub mod autopilot;
pub mod descent;
pub mod flight_model;
pub mod free_fall;
pub mod gps;
pub mod kinematic;
pub mod layered_wind;
pub mod montecarlo;
pub mod perturbed_wind;
pub mod random;
pub mod scenario;
pub mod sitl;
pub mod time_history;
