//! Flight prediction, Tawhiri style: a flight is a list of stages, each a small model of
//! velocity at a time and place plus the condition that ends it, and one solver
//! integrates whichever stage is current. The wind is one shared part every stage asks.
//!
//! Adding a stage (a float, a drogue) means one new file implementing [`Stage`].

pub mod ascent;
pub mod balloon;
pub mod final_approach;
pub mod free_fall;
pub mod parachute;
pub mod parafoil;
pub mod solver;

use thiserror::Error;

use crate::wind::WindField;

/// Where the payload is and when: seconds after launch, degrees, metres above mean sea level.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct State {
    pub t_s: f64,
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_m: f64,
}

/// Velocity over the ground, m/s: east, north, up.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Velocity {
    pub east_mps: f64,
    pub north_mps: f64,
    pub up_mps: f64,
}

/// One phase of a flight.
pub trait Stage {
    /// Short name in output: "ascent", "free_fall", "parafoil", …
    fn name(&self) -> &'static str;
    /// Velocity of the payload at a state, given the wind field.
    fn velocity(&self, state: &State, wind: &dyn WindField) -> Velocity;
    /// True once the stage is over (e.g. at or above the burst altitude).
    fn is_done(&self, state: &State) -> bool;
    /// Integration step, s: short where the velocity changes quickly.
    fn step_s(&self) -> f64 {
        10.0
    }
    /// The altitude where the stage ends, when that is what ends it: lets the solver
    /// land exactly on it instead of bisecting on [`Stage::is_done`].
    fn end_alt_m(&self) -> Option<f64> {
        None
    }
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum PredictError {
    #[error("stage {stage} did not end within {limit_s} s (does it ever reach its end altitude?)")]
    StageDidNotEnd { stage: &'static str, limit_s: f64 },
    #[error("invalid flight: {0}")]
    Invalid(String),
}

/// The states of one stage, from its start to its end.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StageTrack {
    pub stage: &'static str,
    pub points: Vec<State>,
}

/// A predicted flight, stage by stage.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Trajectory {
    pub stages: Vec<StageTrack>,
}

impl Trajectory {
    /// End of the ascent: the burst point.
    pub fn burst(&self) -> Option<State> {
        self.end_of("ascent")
    }

    /// Where the canopy opens: start of the first parachute or parafoil stage.
    pub fn deployment(&self) -> Option<State> {
        self.stages
            .iter()
            .find(|s| s.stage == parachute::NAME || s.stage == parafoil::NAME)
            .and_then(|s| s.points.first().copied())
    }

    pub fn landing(&self) -> Option<State> {
        self.stages.last().and_then(|s| s.points.last().copied())
    }

    fn end_of(&self, name: &str) -> Option<State> {
        self.stages
            .iter()
            .find(|s| s.stage == name)
            .and_then(|s| s.points.last().copied())
    }
}

/// Longest any one stage may last before the prediction gives up, s (two days).
pub const MAX_STAGE_DURATION_S: f64 = 172_800.0;

/// Runs the stages in order from `start`.
pub fn predict(
    start: State,
    stages: &[Box<dyn Stage>],
    wind: &dyn WindField,
) -> Result<Trajectory, PredictError> {
    let mut state = start;
    let mut out = Vec::with_capacity(stages.len());
    for stage in stages {
        let points = solver::integrate(stage.as_ref(), state, wind, MAX_STAGE_DURATION_S)?;
        state = *points.last().unwrap_or(&state);
        out.push(StageTrack {
            stage: stage.name(),
            points,
        });
    }
    Ok(Trajectory { stages: out })
}
