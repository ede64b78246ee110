//! The descent cut into altitude stages, as the planner sees it: in each stage the
//! canopy sinks through `dz` in a known time, the wind carries it a known distance, and
//! its airspeed can add any displacement up to airspeed × time (a boat in a current).

use crate::canopy::CanopyPerformance;
use crate::wind::Wind;

/// One altitude stage of the controlled descent.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DescentStage {
    pub top_alt_m: f64,
    pub bottom_alt_m: f64,
    /// Time to sink through the stage, s.
    pub duration_s: f64,
    /// Wind at the middle of the stage.
    #[serde(skip)]
    pub wind: Wind,
    /// True airspeed at the middle of the stage, m/s.
    pub airspeed_mps: f64,
}

/// Cuts `top_alt_m` → `bottom_alt_m` into stages of `stage_m` (the last may be shorter),
/// each sampled at its middle altitude (midpoint rule).
pub fn descent_stages(
    wind_at_alt: impl Fn(f64) -> Wind,
    canopy: &CanopyPerformance,
    top_alt_m: f64,
    bottom_alt_m: f64,
    stage_m: f64,
) -> Vec<DescentStage> {
    let mut out = Vec::new();
    let mut top = top_alt_m;
    while top > bottom_alt_m + 1e-9 {
        let bottom = (top - stage_m).max(bottom_alt_m);
        let mid = 0.5 * (top + bottom);
        out.push(DescentStage {
            top_alt_m: top,
            bottom_alt_m: bottom,
            duration_s: (top - bottom) / canopy.sink_at(mid),
            wind: wind_at_alt(mid),
            airspeed_mps: canopy.airspeed_at(mid),
        });
        top = bottom;
    }
    out
}
