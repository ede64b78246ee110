//! Predicting the rest of a flight from the fixes known so far: the winds measured on its
//! own ascent (over a forecast when there is one) and the descent law fitted to the
//! descent so far (see [`crate::predict::descent_fit`]). The live server calls these
//! functions during a flight; `homeward predict --log` calls them on a recorded one and
//! measures the miss against the real landing.

use thiserror::Error;

use crate::geo::{ground_distance_m, GeoPoint};
use crate::predict::descent_fit::{fit_descent_law, DescentFit, DescentPrior};
use crate::predict::{predict, PredictError, Stage, State, Trajectory};
use crate::track::{highest_index, Fix, Track};
use crate::wind::ascent::{
    launch_alt_m, measured_ascent_winds, measured_descent_winds, MeasuredOverForecast,
};
use crate::wind::WindField;

/// Altitude bin of ascent-measured winds, m.
pub const WIND_BIN_M: f64 = 250.0;
/// Bins crossed faster than this are dropped, s.
pub const WIND_MIN_SPAN_S: f64 = 10.0;
/// The moments after burst `--sweep` predicts from, s.
pub const SWEEP_SECONDS: [f64; 7] = [0.0, 120.0, 300.0, 600.0, 900.0, 1200.0, 1500.0];
/// Vertical speeds of a live ascent are averaged over this long, s.
pub const CLIMB_SPAN_S: f64 = 30.0;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum ReplayError {
    #[error("expected --from burst or burst+SECONDS, found {0:?}")]
    BadFrom(String),
    #[error("the log ends {0:.0} s after burst: nothing to predict from that late")]
    TooLate(f64),
    #[error("no fixes to predict from")]
    NoFixes,
    #[error("{0}")]
    Predict(#[from] PredictError),
}

/// `burst` or `burst+SECONDS`: seconds after the highest fix.
pub fn parse_from(spec: &str) -> Result<f64, ReplayError> {
    let s = spec.trim();
    let bad = || ReplayError::BadFrom(spec.to_string());
    match s.strip_prefix("burst") {
        Some("") => Ok(0.0),
        Some(rest) => {
            let secs: f64 = rest
                .strip_prefix('+')
                .ok_or_else(bad)?
                .trim()
                .parse()
                .map_err(|_| bad())?;
            if secs.is_finite() && secs >= 0.0 {
                Ok(secs)
            } else {
                Err(bad())
            }
        }
        None => Err(bad()),
    }
}

/// Where the ground height of a prediction came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GroundSource {
    /// The plan's target.
    Target,
    /// The landing area's elevation, given.
    LandingArea,
    /// The launch site's altitude: the ground is assumed as high as where it left.
    Launch,
}

impl GroundSource {
    pub fn describe(self) -> &'static str {
        match self {
            Self::Target => "the target's elevation",
            Self::LandingArea => "the landing area's elevation",
            Self::Launch => "the launch altitude",
        }
    }
}

/// The ground a prediction ends on.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Ground {
    pub alt_m: f64,
    pub source: GroundSource,
}

impl Ground {
    /// The given elevation (of `source`), else the launch altitude of `fixes`.
    pub fn given_or_launch(given: Option<(f64, GroundSource)>, fixes: &[Fix]) -> Option<Self> {
        match given {
            Some((alt_m, source)) => Some(Self { alt_m, source }),
            None => launch_alt_m(fixes).map(|alt_m| Self {
                alt_m,
                source: GroundSource::Launch,
            }),
        }
    }
}

/// What a prediction assumes where the flight has not shown it yet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assumptions {
    /// The descent law believed before the descent is seen (the plan's rate).
    pub descent: DescentPrior,
    /// Where the ground is; `None`: the launch altitude.
    pub ground: Option<(f64, GroundSource)>,
}

/// A landing predicted from the fixes known so far.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DescentPrediction {
    /// The last known fix, where the prediction starts.
    pub from: State,
    /// The highest known fix.
    pub burst: State,
    pub landing: GeoPoint,
    /// The law the rest of the descent follows, fitted to the descent so far.
    pub fit: DescentFit,
    pub prior: DescentPrior,
    pub ground: Ground,
    pub wind_levels: usize,
    pub trajectory: Trajectory,
}

fn state(f: &Fix) -> State {
    State {
        t_s: f.t_s,
        lat_deg: f.lat_deg,
        lon_deg: f.lon_deg,
        alt_m: f.alt_m,
    }
}

/// The winds a prediction from `known` flies in: measured on the ascent up to the highest
/// fix, blended with `forecast` (see [`MeasuredOverForecast`]), and corrected below the
/// descent so far by how its measured winds differed from those.
pub fn known_winds<'a>(
    known: &[Fix],
    forecast: Option<&'a dyn WindField>,
) -> MeasuredOverForecast<'a> {
    let top = highest_index(known).unwrap_or(0);
    MeasuredOverForecast::new(
        measured_ascent_winds(
            &known[..known.len().min(top + 1)],
            WIND_BIN_M,
            WIND_MIN_SPAN_S,
        ),
        forecast,
    )
    .corrected_by_descent(&measured_descent_winds(known, WIND_BIN_M, WIND_MIN_SPAN_S))
}

/// Predicts where a descending payload lands from the fixes known so far (launch to now):
/// winds from the ascent up to the highest fix (over `forecast` when there is one), the
/// descent law fitted to the fixes since the highest one and pulled toward the prior in
/// `assume` (the prior alone before any descent: a payload still rising is predicted as
/// released now), down to the ground. This is the live prediction and the log's.
pub fn predict_descent(
    known: &[Fix],
    assume: &Assumptions,
    forecast: Option<&dyn WindField>,
) -> Result<DescentPrediction, ReplayError> {
    let bi = highest_index(known).ok_or(ReplayError::NoFixes)?;
    let ground = Ground::given_or_launch(assume.ground, known).ok_or(ReplayError::NoFixes)?;
    let f = known[known.len() - 1];
    let fit = fit_descent_law(&known[bi..], &assume.descent);
    let winds = known_winds(known, forecast);
    let stages = [Stage::parachute(fit.law, ground.alt_m)];
    let start = state(&f);
    let trajectory = if start.alt_m > ground.alt_m {
        predict(start, &stages, &winds)?
    } else {
        Trajectory { stages: Vec::new() }
    };
    let end = trajectory.landing().unwrap_or(start);
    Ok(DescentPrediction {
        from: start,
        burst: state(&known[bi]),
        landing: GeoPoint {
            lat_deg: end.lat_deg,
            lon_deg: end.lon_deg,
            alt_m: end.alt_m,
        },
        fit,
        prior: assume.descent,
        ground,
        wind_levels: winds.len(),
        trajectory,
    })
}

/// Mean vertical speed over the last [`CLIMB_SPAN_S`] of `fixes`, m/s (up positive).
pub fn vertical_speed_mps(fixes: &[Fix]) -> Option<f64> {
    let last = fixes.last()?;
    let first = fixes
        .iter()
        .rev()
        .find(|f| last.t_s - f.t_s >= CLIMB_SPAN_S)?;
    Some((last.alt_m - first.alt_m) / (last.t_s - first.t_s))
}

/// Predicts the rest of a flight still rising: on at `climb_mps` to `burst_alt_m`, then
/// down by the prior descent law of `assume` to the ground, in the known winds.
pub fn predict_ascending(
    known: &[Fix],
    climb_mps: f64,
    burst_alt_m: f64,
    assume: &Assumptions,
    forecast: Option<&dyn WindField>,
) -> Result<Trajectory, ReplayError> {
    let f = *known.last().ok_or(ReplayError::NoFixes)?;
    let ground = Ground::given_or_launch(assume.ground, known).ok_or(ReplayError::NoFixes)?;
    let winds = known_winds(known, forecast);
    let stages = [
        Stage::ascent(climb_mps, burst_alt_m.max(f.alt_m + 1.0)),
        Stage::parachute(assume.descent.law, ground.alt_m),
    ];
    Ok(predict(state(&f), &stages, &winds)?)
}

/// What was predicted and how far off it was.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LogPrediction {
    pub seconds_after_burst: f64,
    pub predicted: DescentPrediction,
    pub recorded_landing: GeoPoint,
    pub miss_m: f64,
}

/// Predicts the landing of `track` from `seconds_after_burst` after its highest fix,
/// knowing only the fixes up to then (the first fix at or after that moment: in a
/// telemetry gap, the first one after it), and `forecast` (time 0 at the track's first
/// fix) when there is one. The miss is measured to the log's last fix.
pub fn predict_from_log(
    track: &Track,
    seconds_after_burst: f64,
    assume: &Assumptions,
    forecast: Option<&dyn WindField>,
) -> Result<LogPrediction, ReplayError> {
    let fixes = &track.fixes;
    let bi = track.burst_index().ok_or(ReplayError::NoFixes)?;
    let b = fixes[bi];
    let last = fixes[fixes.len() - 1];
    let fi = fixes[bi..]
        .iter()
        .position(|f| f.t_s >= b.t_s + seconds_after_burst)
        .map(|i| bi + i)
        .filter(|&i| i < fixes.len() - 1)
        .ok_or(ReplayError::TooLate(last.t_s - b.t_s))?;
    let p = predict_descent(&fixes[..=fi], assume, forecast)?;
    let a = p.landing;
    Ok(LogPrediction {
        seconds_after_burst: p.from.t_s - b.t_s,
        miss_m: ground_distance_m(a.lat_deg, a.lon_deg, last.lat_deg, last.lon_deg),
        predicted: p,
        recorded_landing: GeoPoint {
            lat_deg: last.lat_deg,
            lon_deg: last.lon_deg,
            alt_m: last.alt_m,
        },
    })
}

/// One row of an accuracy sweep: the moment asked for and what came of it.
#[derive(Debug, Clone)]
pub struct SweepRow {
    pub requested_s: f64,
    pub result: Result<LogPrediction, ReplayError>,
}

/// Predicts `track` from each of `seconds` after burst ([`SWEEP_SECONDS`] for the report).
pub fn sweep(
    track: &Track,
    seconds: &[f64],
    assume: &Assumptions,
    forecast: Option<&dyn WindField>,
) -> Vec<SweepRow> {
    seconds
        .iter()
        .map(|&s| SweepRow {
            requested_s: s,
            result: predict_from_log(track, s, assume, forecast),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_accepts_burst_and_burst_plus_seconds() {
        assert_eq!(parse_from("burst").unwrap(), 0.0);
        assert_eq!(parse_from("burst+600").unwrap(), 600.0);
        assert!(parse_from("launch+5").is_err());
        assert!(parse_from("burst-5").is_err());
    }
}
