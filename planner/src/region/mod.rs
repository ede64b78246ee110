//! Feasible regions of the guided descent (thesis Ch. 3): what the parafoil can reach,
//! what can still reach the target, and the corridor between them, nominal and robust.

pub mod convex;
pub mod geojson;
pub mod reach;
pub mod stages;
pub mod uncertainty;

pub use convex::Convex;
pub use reach::{regions, RegionSet, Regions};
pub use stages::{descent_stages, DescentStage};
pub use uncertainty::Uncertainty;
