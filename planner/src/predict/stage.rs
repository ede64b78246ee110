//! A stage: what it is, the models that move it through the air, what ends it and its
//! integration step. The constructors are the flight's vocabulary; each names its models
//! and terminator once, and every stage drifts with the wind.

use super::ascent::ConstantRate;
use super::descent::{DensityLaw, Drag};
use super::parafoil::{Glide, Steering};
use super::{Model, State, Velocity};
use crate::canopy::CanopyPerformance;
use crate::wind::Wind;

/// What a stage is: named in output ("ascent", "free_fall", …) and how a trajectory finds
/// its burst and its deployment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StageKind {
    Ascent,
    FreeFall,
    Parachute,
    Parafoil,
    FinalApproach,
}

impl StageKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Ascent => "ascent",
            Self::FreeFall => "free_fall",
            Self::Parachute => "parachute",
            Self::Parafoil => "parafoil",
            Self::FinalApproach => "final_approach",
        }
    }

    /// True for the stages that begin when a canopy opens.
    pub fn is_canopy_opening(self) -> bool {
        matches!(self, Self::Parachute | Self::Parafoil)
    }
}

impl std::fmt::Display for StageKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What ends a stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Terminator {
    /// Reaching this altitude from below, m (the burst).
    RisesTo(f64),
    /// Reaching this altitude from above, m (a deployment, the ground).
    FallsTo(f64),
    /// This long after the stage began, s (a float).
    After(f64),
}

impl Terminator {
    /// True once a state of a stage begun at `start_t_s` is at or past this end.
    pub fn is_reached(&self, s: &State, start_t_s: f64) -> bool {
        match *self {
            Self::RisesTo(z) => s.alt_m >= z,
            Self::FallsTo(z) => s.alt_m <= z,
            Self::After(d) => s.t_s - start_t_s >= d,
        }
    }

    /// The altitude this end is at, when an altitude ends it.
    pub fn alt_m(&self) -> Option<f64> {
        match *self {
            Self::RisesTo(z) | Self::FallsTo(z) => Some(z),
            Self::After(_) => None,
        }
    }
}

/// One phase of a flight.
#[derive(Debug)]
pub struct Stage {
    pub kind: StageKind,
    /// Motion through the air, summed; the wind's drift is added to it.
    pub models: Vec<Box<dyn Model>>,
    /// The stage ends at the first of these it reaches.
    pub ends: Vec<Terminator>,
    /// Integration step, s: short where the velocity changes quickly.
    pub step_s: f64,
}

impl Stage {
    /// A stage of `kind` moved by `models`, drifting with the wind, until `end`.
    pub fn new(kind: StageKind, models: Vec<Box<dyn Model>>, end: Terminator, step_s: f64) -> Self {
        Self {
            kind,
            models,
            ends: vec![end],
            step_s,
        }
    }

    /// A descent of `kind` moved by the one `model`, down to `end_alt_m`.
    fn descent(kind: StageKind, model: impl Model + 'static, end_alt_m: f64, step_s: f64) -> Self {
        Self::new(
            kind,
            vec![Box::new(model)],
            Terminator::FallsTo(end_alt_m),
            step_s,
        )
    }

    /// Ends the stage also after `duration_s`, whichever comes first.
    pub fn or_after(mut self, duration_s: f64) -> Self {
        self.ends.push(Terminator::After(duration_s));
        self
    }

    /// Ascent at a constant rate to the burst altitude. Tawhiri's step: the velocity is
    /// the wind's, piecewise smooth over hundreds of metres.
    pub fn ascent(rate_mps: f64, burst_alt_m: f64) -> Self {
        Self::new(
            StageKind::Ascent,
            vec![Box::new(ConstantRate { up_mps: rate_mps })],
            Terminator::RisesTo(burst_alt_m),
            60.0,
        )
    }

    /// Free fall with the canopy packed, at the drag-limited terminal velocity, down to
    /// the deployment altitude.
    pub fn free_fall(drag: Drag, end_alt_m: f64) -> Self {
        Self::descent(StageKind::FreeFall, drag, end_alt_m, 5.0)
    }

    /// Descent under a round parachute by its descent law, down to `end_alt_m`.
    pub fn parachute(law: DensityLaw, end_alt_m: f64) -> Self {
        Self::descent(StageKind::Parachute, law, end_alt_m, 10.0)
    }

    /// Canopy flight under the parafoil, steered, down to `end_alt_m`.
    pub fn parafoil(canopy: CanopyPerformance, steering: Steering, end_alt_m: f64) -> Self {
        let k = if canopy.density_scaled { 0.5 } else { 0.0 };
        Self::new(
            StageKind::Parafoil,
            vec![
                Box::new(DensityLaw::new(canopy.sink_mps, k)),
                Box::new(Glide { canopy, steering }),
            ],
            Terminator::FallsTo(end_alt_m),
            10.0,
        )
    }

    /// The final-approach spiral (thesis App. B, C): at maximum turn over the target the
    /// parafoil moves only with the wind on average while sinking at `sink_mps` (sea level).
    pub fn final_approach(sink_mps: f64, end_alt_m: f64) -> Self {
        let law = DensityLaw::new(sink_mps, 0.5);
        Self::descent(StageKind::FinalApproach, law, end_alt_m, 10.0)
    }

    /// Velocity over the ground at a state: the wind's drift plus every model's air velocity.
    pub fn velocity(&self, s: &State, wind: Wind) -> Velocity {
        let mut v = Velocity::default();
        for m in &self.models {
            let a = m.air_velocity(s, wind);
            v.east_mps += a.east_mps;
            v.north_mps += a.north_mps;
            v.up_mps += a.up_mps;
        }
        v.east_mps += wind.east_mps;
        v.north_mps += wind.north_mps;
        v
    }

    /// True once any terminator is reached.
    pub fn is_done(&self, s: &State, start_t_s: f64) -> bool {
        self.ends.iter().any(|e| e.is_reached(s, start_t_s))
    }
}
