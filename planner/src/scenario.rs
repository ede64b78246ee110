//! Scenario files: a mission described in TOML (launch, ascent, free fall, canopy,
//! target, winds, uncertainty, planning options). `planner/scenarios/example.toml` is
//! the commented reference. Parsing is pure: a wind file named by the scenario is read
//! by the caller and handed in as bytes.

use std::sync::OnceLock;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::atmosphere::{MAX_GEOMETRIC_ALT_M, MIN_GEOMETRIC_ALT_M};
use crate::canopy::CanopyPerformance;
use crate::geo::GeoPoint;
use crate::line_error::LineError;
use crate::predict::balloon::{BalloonError, BalloonSpec};
use crate::region::Uncertainty;
use crate::sim::airframe::{is_shipped, shipped, Airframe, AirframeError, DEFAULT_AIRFRAME};
use crate::sim::trim::{canopy_performance, TrimError};
use crate::waypoints::WaypointOptions;
use crate::wind::table::WindTable;
use crate::wind::{ConstantWind, Wind, WindField};

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default)]
    pub name: String,
    pub launch: GeoPoint,
    pub ascent: Ascent,
    pub free_fall: Option<FreeFallSpec>,
    pub parafoil: Option<ParafoilSpec>,
    pub parachute: Option<ParachuteSpec>,
    pub target: Option<GeoPoint>,
    pub wind: WindSpec,
    #[serde(default)]
    pub uncertainty: Uncertainty,
    #[serde(default)]
    pub plan: PlanSpec,
}

/// Either a constant rate to a burst altitude or balloon physics.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Ascent {
    pub rate_mps: Option<f64>,
    pub burst_alt_m: Option<f64>,
    pub balloon: Option<BalloonSpec>,
    /// Cut down here (m MSL) if the balloon has not burst by then: the release is the lower
    /// of the two, and the vehicle's CUT_ALT_M is set to it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cut_alt_m: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FreeFallSpec {
    pub mass_kg: f64,
    pub drag_coefficient: f64,
    pub area_m2: f64,
}

/// Deployment altitude: `"auto"` (thesis App. B) or metres.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum DeployAlt {
    Metres(f64),
    Word(String),
}

/// The parafoil: the airframe it is, and how the flight uses it. Its speeds are identified
/// from the airframe's glide trim ([`crate::sim::trim::canopy_performance`]), so the planner
/// flies what the simulator, the demo and the console fly.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParafoilSpec {
    /// A shipped airframe's name (`thesis-parafoil`, the default) or the path of an airframe
    /// TOML relative to the scenario, read by the caller ([`Scenario::airframe_file`]).
    #[serde(default = "default_airframe")]
    pub airframe: String,
    /// Explicit override of the trim's sea-level airspeed and sink (both or neither): the
    /// planner then flies these numbers while the simulator still flies the airframe.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub airspeed_mps: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sink_mps: Option<f64>,
    #[serde(default = "yes")]
    pub density_scaled: bool,
    pub deploy_alt_m: DeployAlt,
    /// Spiral inside this radius of the target, m (thesis: 50 ft).
    #[serde(default = "default_capture_m")]
    pub capture_radius_m: f64,
    /// Final-approach spiral below this height above the target, m (thesis: 1000 ft).
    #[serde(default = "default_final_m")]
    pub final_approach_agl_m: f64,
    /// The canopy's stability ceiling, m MSL, when known (from drops, or computed by the
    /// server for the console, whose wasm build leaves the 6-DOF out); else computed from the
    /// airframe (`sim::stability`). The automatic deployment stays below it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stability_ceiling_m: Option<f64>,
    /// The airframe file once the caller loaded it ([`Scenario::load_airframe`]), parsed.
    #[serde(skip)]
    pub loaded_airframe: Option<std::sync::Arc<Airframe>>,
}

impl ParafoilSpec {
    /// A parafoil of the named shipped airframe (or loaded file) with its trim's speeds.
    pub fn of_airframe(name: &str, deploy_alt_m: DeployAlt) -> Self {
        Self {
            airframe: name.to_string(),
            airspeed_mps: None,
            sink_mps: None,
            density_scaled: true,
            deploy_alt_m,
            capture_radius_m: default_capture_m(),
            final_approach_agl_m: default_final_m(),
            stability_ceiling_m: None,
            loaded_airframe: None,
        }
    }

    /// The airframe this parafoil is: a shipped one by name, or the loaded file.
    pub fn airframe(&self) -> Result<Airframe, ScenarioError> {
        match &self.loaded_airframe {
            Some(a) => Ok((**a).clone()),
            None => shipped(&self.airframe)
                .ok_or_else(|| ScenarioError::AirframeNotLoaded(self.airframe.clone())),
        }
    }

    /// The planner's canopy: the airframe's trim (the shipped default's computed once), or
    /// the explicit override.
    pub fn canopy(&self) -> Result<CanopyPerformance, ScenarioError> {
        let c = match (self.airspeed_mps, self.sink_mps) {
            (Some(airspeed_mps), Some(sink_mps)) => CanopyPerformance {
                airspeed_mps,
                sink_mps,
                density_scaled: true,
            },
            _ if self.loaded_airframe.is_none() && self.airframe == DEFAULT_AIRFRAME => {
                static DEFAULT: OnceLock<Result<CanopyPerformance, TrimError>> = OnceLock::new();
                DEFAULT
                    .get_or_init(|| canopy_performance(&Airframe::thesis_parafoil()))
                    .clone()?
            }
            _ => canopy_performance(&self.airframe()?)?,
        };
        Ok(CanopyPerformance {
            density_scaled: self.density_scaled,
            ..c
        })
    }

    /// The stability ceiling: the given one, else the airframe's (`sim::stability`, the
    /// shipped default's computed once); `None` with explicit speeds (no airframe is flown),
    /// when it has none, or without the `stability` feature.
    pub fn stability_ceiling_m(&self) -> Result<Option<f64>, ScenarioError> {
        if self.stability_ceiling_m.is_some() || self.airspeed_mps.is_some() {
            return Ok(self.stability_ceiling_m);
        }
        self.computed_ceiling_m()
    }

    #[cfg(feature = "stability")]
    fn computed_ceiling_m(&self) -> Result<Option<f64>, ScenarioError> {
        use crate::sim::stability::{default_ceiling_m, stability_ceiling_m};
        if self.loaded_airframe.is_none() && self.airframe == DEFAULT_AIRFRAME {
            return Ok(default_ceiling_m()?);
        }
        Ok(stability_ceiling_m(&self.airframe()?)?)
    }

    #[cfg(not(feature = "stability"))]
    fn computed_ceiling_m(&self) -> Result<Option<f64>, ScenarioError> {
        Ok(None)
    }
}

fn default_airframe() -> String {
    DEFAULT_AIRFRAME.to_string()
}
fn yes() -> bool {
    true
}
fn default_capture_m() -> f64 {
    15.24
}
fn default_final_m() -> f64 {
    304.8
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParachuteSpec {
    pub descent_rate_mps: f64,
    /// Open the parachute here instead of at burst (needs `[free_fall]`).
    pub deploy_alt_m: Option<f64>,
}

/// Where the winds come from.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "source", rename_all = "lowercase", deny_unknown_fields)]
pub enum WindSpec {
    /// The thesis's table, inline (keys as in [`WindTable`]); not written back out.
    #[serde(skip_serializing)]
    Table(WindTable),
    /// One wind everywhere: `speed_mps`, `direction_deg` (blowing from).
    Constant { speed_mps: f64, direction_deg: f64 },
    /// A file, read by the caller: `path` (relative to the scenario) and `format`.
    /// A GFS file needs the launch: `launch_time` (RFC 3339 UTC, e.g.
    /// "2026-05-29T13:00:00Z"), or `hours_after_run` after the model run's reference time.
    File {
        path: String,
        format: WindFormat,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        hours_after_run: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        launch_time: Option<String>,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WindFormat {
    Table,
    Wyoming,
    Csv,
    /// Winds measured on the ascent of a recorded flight (NMEA log).
    Nmea,
    Gfs,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanSpec {
    /// Height of each region stage, m.
    pub stage_m: f64,
    /// Export every this many stage boundaries as GeoJSON (the landing always).
    pub region_every: usize,
    #[serde(flatten)]
    pub waypoints: WaypointOptions,
}

impl Default for PlanSpec {
    fn default() -> Self {
        Self {
            stage_m: 100.0,
            region_every: 5,
            waypoints: WaypointOptions::default(),
        }
    }
}

/// What is wrong with a scenario that parsed: each names its table and field.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InvalidScenario {
    #[error("{field} must be {expected}, found {value}")]
    OutOfRange {
        field: &'static str,
        expected: &'static str,
        value: f64,
    },
    #[error("[ascent] needs rate_mps > 0 and burst_alt_m above the launch, or a [ascent.balloon] table, not both")]
    AscentForm,
    #[error(
        "[wind] launch_time must be an RFC 3339 time such as \"2026-05-29T13:00:00Z\", found {0:?}"
    )]
    LaunchTime(String),
    #[error("[wind] give launch_time or hours_after_run, not both")]
    LaunchTwice,
    #[error("give exactly one of [parafoil] or [parachute]")]
    DescentForm,
    #[error("[parafoil] airspeed_mps and sink_mps override the airframe's trim together: give both or neither (the airframe key names the vehicle)")]
    CanopyOverride,
    #[error("[parafoil] deploy_alt_m must be \"auto\" or metres, found {0:?}")]
    DeployWord(String),
    #[error("{table} needs {needs}")]
    Needs {
        table: &'static str,
        needs: &'static str,
    },
    #[error("[wind] {0}")]
    WindTable(#[from] crate::wind::table::TableError),
    #[error("{0}")]
    Balloon(#[from] BalloonError),
}

#[derive(Debug, Error)]
pub enum ScenarioError {
    #[error("scenario {0}")]
    Syntax(LineError),
    #[error("scenario: {0}")]
    Invalid(#[from] InvalidScenario),
    #[error("wind file {0} was not provided")]
    WindFileNotProvided(String),
    #[error("wind file: {0}")]
    WindFile(LineError),
    #[cfg(feature = "grib")]
    #[error("wind file: {0}")]
    Gfs(#[from] crate::wind::gfs::GfsError),
    #[error("[wind] a gfs file needs the launch: launch_time = \"2026-05-29T13:00:00Z\" (UTC) or hours_after_run")]
    NoLaunchTime,
    #[error("this build has no GRIB support (feature `grib`)")]
    NoGrib,
    #[error("deployment at {deploy_alt_m:.0} m leaves no controlled descent above the final approach at {aim_alt_m:.0} m")]
    NoControlledDescent { deploy_alt_m: f64, aim_alt_m: f64 },
    #[error("planning needs a [parafoil] and a [target]")]
    NotPlannable,
    #[error("[parafoil] airframe {0:?} is not a shipped airframe (thesis-parafoil) and its file was not read")]
    AirframeNotLoaded(String),
    #[error("[parafoil] airframe: {0}")]
    Airframe(AirframeError),
    #[error("[parafoil] airframe: {0}")]
    Trim(#[from] TrimError),
    #[error("the prediction has no deployment to plan from")]
    NoDeployment,
    #[error("{0}")]
    Predict(#[from] crate::predict::PredictError),
    #[error("{0}")]
    Deploy(#[from] crate::deploy::DeployError),
    #[error("{0}")]
    Waypoints(#[from] crate::waypoints::WaypointError),
}

impl std::str::FromStr for Scenario {
    type Err = ScenarioError;

    /// Parses and checks a scenario; syntax errors name their line.
    fn from_str(text: &str) -> Result<Self, ScenarioError> {
        let s: Scenario = toml::from_str(text).map_err(|e| {
            let line = e.span().map_or(1, |sp| {
                text[..sp.start.min(text.len())].matches('\n').count() + 1
            });
            ScenarioError::Syntax(LineError::new(line, e.message().trim().to_string()))
        })?;
        s.validate()?;
        Ok(s)
    }
}

/// A field that must be a finite number satisfying `ok` (NaN fails every check).
fn check(
    field: &'static str,
    value: f64,
    expected: &'static str,
    ok: impl Fn(f64) -> bool,
) -> Result<(), InvalidScenario> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(InvalidScenario::OutOfRange {
            field,
            expected,
            value,
        })
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), InvalidScenario> {
    check(field, value, "a positive number", |v| v > 0.0)
}

fn not_negative(field: &'static str, value: f64) -> Result<(), InvalidScenario> {
    check(field, value, "a number ≥ 0", |v| v >= 0.0)
}

fn altitude(field: &'static str, value: f64) -> Result<(), InvalidScenario> {
    check(field, value, "an altitude from −5,000 to 86,000 m", |v| {
        (MIN_GEOMETRIC_ALT_M..=MAX_GEOMETRIC_ALT_M).contains(&v)
    })
}

/// A point's latitude, longitude and altitude: in range and finite.
fn point(
    p: &GeoPoint,
    names: (&'static str, &'static str, &'static str),
) -> Result<(), InvalidScenario> {
    check(names.0, p.lat_deg, "a latitude from −90 to 90°", |v| {
        (-90.0..=90.0).contains(&v)
    })?;
    check(
        names.1,
        p.lon_deg,
        "a longitude from −180 to 360°",
        |v| (-180.0..=360.0).contains(&v),
    )?;
    altitude(names.2, p.alt_m)
}

impl Scenario {
    /// Checks what serde cannot: every number finite and in its range, and the tables
    /// that go together given together. Each error names the field.
    pub fn validate(&self) -> Result<(), InvalidScenario> {
        point(
            &self.launch,
            ("[launch] lat_deg", "[launch] lon_deg", "[launch] alt_m"),
        )?;
        let a = &self.ascent;
        match (a.rate_mps, a.burst_alt_m, &a.balloon) {
            (Some(r), Some(b), None) => {
                positive("[ascent] rate_mps", r)?;
                altitude("[ascent] burst_alt_m", b)?;
                if b <= self.launch.alt_m {
                    return Err(InvalidScenario::AscentForm);
                }
            }
            (None, None, Some(b)) => {
                b.estimate()?;
            }
            _ => return Err(InvalidScenario::AscentForm),
        }
        if let Some(c) = a.cut_alt_m {
            altitude("[ascent] cut_alt_m", c)?;
        }
        if let Some(f) = &self.free_fall {
            positive("[free_fall] mass_kg", f.mass_kg)?;
            positive("[free_fall] drag_coefficient", f.drag_coefficient)?;
            positive("[free_fall] area_m2", f.area_m2)?;
        }
        if self.parafoil.is_some() == self.parachute.is_some() {
            return Err(InvalidScenario::DescentForm);
        }
        if let Some(p) = &self.parafoil {
            match (p.airspeed_mps, p.sink_mps) {
                (Some(a), Some(s)) => {
                    positive("[parafoil] airspeed_mps", a)?;
                    positive("[parafoil] sink_mps", s)?;
                }
                (None, None) => {}
                _ => return Err(InvalidScenario::CanopyOverride),
            }
            not_negative("[parafoil] capture_radius_m", p.capture_radius_m)?;
            not_negative("[parafoil] final_approach_agl_m", p.final_approach_agl_m)?;
            if let Some(c) = p.stability_ceiling_m {
                altitude("[parafoil] stability_ceiling_m", c)?;
            }
            match &p.deploy_alt_m {
                DeployAlt::Metres(m) => altitude("[parafoil] deploy_alt_m", *m)?,
                DeployAlt::Word(w) if w != "auto" => {
                    return Err(InvalidScenario::DeployWord(w.clone()))
                }
                DeployAlt::Word(_) => {}
            }
            if self.free_fall.is_none() {
                return Err(InvalidScenario::Needs {
                    table: "[parafoil]",
                    needs: "[free_fall] for the fall from burst to deployment",
                });
            }
            if self.target.is_none() {
                return Err(InvalidScenario::Needs {
                    table: "[parafoil]",
                    needs: "a [target] to steer to",
                });
            }
        }
        if let Some(p) = &self.parachute {
            positive("[parachute] descent_rate_mps", p.descent_rate_mps)?;
            if let Some(d) = p.deploy_alt_m {
                altitude("[parachute] deploy_alt_m", d)?;
                if self.free_fall.is_none() {
                    return Err(InvalidScenario::Needs {
                        table: "[parachute] deploy_alt_m",
                        needs: "[free_fall]",
                    });
                }
            }
        }
        if let Some(t) = &self.target {
            point(
                t,
                ("[target] lat_deg", "[target] lon_deg", "[target] alt_m"),
            )?;
        }
        match &self.wind {
            WindSpec::Table(t) => t.validate()?,
            WindSpec::Constant {
                speed_mps,
                direction_deg,
            } => {
                not_negative("[wind] speed_mps", *speed_mps)?;
                check(
                    "[wind] direction_deg",
                    *direction_deg,
                    "a finite number",
                    |_| true,
                )?;
            }
            WindSpec::File {
                hours_after_run,
                launch_time,
                ..
            } => {
                if let Some(h) = hours_after_run {
                    not_negative("[wind] hours_after_run", *h)?;
                }
                if let Some(t) = launch_time {
                    parse_launch_time(t)?;
                    if hours_after_run.is_some() {
                        return Err(InvalidScenario::LaunchTwice);
                    }
                }
            }
        }
        let u = &self.uncertainty;
        not_negative("[uncertainty] wind_speed_mps", u.wind_speed_mps)?;
        not_negative("[uncertainty] wind_direction_deg", u.wind_direction_deg)?;
        not_negative("[uncertainty] start_m", u.start_m)?;
        not_negative(
            "[uncertainty] airspeed_shortfall_mps",
            u.airspeed_shortfall_mps,
        )?;
        not_negative("[uncertainty] margin_m", u.margin_m)?;
        positive("[plan] stage_m", self.plan.stage_m)?;
        Ok(())
    }

    /// The wind file the caller must read, if the scenario names one.
    pub fn wind_file(&self) -> Option<(&str, WindFormat)> {
        match &self.wind {
            WindSpec::File { path, format, .. } => Some((path.as_str(), *format)),
            _ => None,
        }
    }

    /// Builds the wind field; `file` holds the bytes of [`Scenario::wind_file`].
    pub fn wind_field(&self, file: Option<&[u8]>) -> Result<Box<dyn WindField>, ScenarioError> {
        match &self.wind {
            WindSpec::Table(t) => Ok(Box::new(t.to_profile())),
            WindSpec::Constant {
                speed_mps,
                direction_deg,
            } => Ok(Box::new(ConstantWind(Wind::from_speed_and_direction_from(
                *speed_mps,
                *direction_deg,
            )))),
            WindSpec::File {
                format,
                path,
                hours_after_run,
                ..
            } => {
                let bytes = file.ok_or_else(|| ScenarioError::WindFileNotProvided(path.clone()))?;
                match (format, self.launch_unix_s()) {
                    #[cfg(feature = "grib")]
                    (WindFormat::Gfs, launch) => gfs_for_launch(bytes, launch, *hours_after_run),
                    _ => parse_wind_file(*format, bytes, *hours_after_run),
                }
            }
        }
    }

    /// The parafoil's canopy, when there is one and its airframe is known.
    pub fn canopy(&self) -> Option<CanopyPerformance> {
        self.parafoil.as_ref().and_then(|p| p.canopy().ok())
    }

    /// The airframe file the caller must read (a path relative to the scenario), if the
    /// parafoil names one that is neither shipped nor loaded yet.
    pub fn airframe_file(&self) -> Option<&str> {
        self.parafoil
            .as_ref()
            .filter(|p| p.loaded_airframe.is_none() && !is_shipped(&p.airframe))
            .map(|p| p.airframe.as_str())
    }

    /// Gives the parafoil the text of its airframe file ([`Scenario::airframe_file`]),
    /// checked: it parses and trims.
    pub fn load_airframe(&mut self, text: &str) -> Result<(), ScenarioError> {
        let p = self.parafoil.as_mut().ok_or(ScenarioError::NotPlannable)?;
        let airframe = Airframe::from_toml_str(text).map_err(ScenarioError::Airframe)?;
        canopy_performance(&airframe)?;
        p.loaded_airframe = Some(airframe.into());
        Ok(())
    }

    /// The launch time, Unix seconds, when `[wind] launch_time` gives it.
    pub fn launch_unix_s(&self) -> Option<i64> {
        match &self.wind {
            WindSpec::File {
                launch_time: Some(t),
                ..
            } => parse_launch_time(t).ok(),
            _ => None,
        }
    }

    /// Ground altitude at the landing: the target's, else the launch site's.
    pub fn ground_alt_m(&self) -> f64 {
        self.target.map_or(self.launch.alt_m, |t| t.alt_m)
    }
}

/// An RFC 3339 time (any offset) as Unix seconds.
pub fn parse_launch_time(text: &str) -> Result<i64, InvalidScenario> {
    chrono::DateTime::parse_from_rfc3339(text.trim())
        .map(|t| t.timestamp())
        .map_err(|_| InvalidScenario::LaunchTime(text.to_string()))
}

/// A GFS file with time 0 at the launch: `launch_unix_s`, else `hours_after_run`; either
/// must fall within the file's forecast hours, and one of them must be given (the file's
/// first hour is no launch time).
#[cfg(feature = "grib")]
fn gfs_for_launch(
    bytes: &[u8],
    launch_unix_s: Option<i64>,
    hours_after_run: Option<f64>,
) -> Result<Box<dyn WindField>, ScenarioError> {
    let g = crate::wind::gfs::GfsWind::from_grib2(bytes)?;
    let hours = match (launch_unix_s, hours_after_run) {
        (Some(t), _) => g.hours_after_run_of(t)?,
        (None, Some(h)) => g.check_hours_after_run(h)?,
        (None, None) => return Err(ScenarioError::NoLaunchTime),
    };
    let origin = g.run_unix_s() + (hours * 3600.0).round() as i64;
    Ok(Box::new(g.with_time_origin_unix_s(origin)))
}

/// Reads a wind file in the given format; `hours_after_run` places the launch in a GFS
/// forecast (default: the file's first forecast hour; a scenario must say, see
/// [`WindSpec::File`]).
pub fn parse_wind_file(
    format: WindFormat,
    bytes: &[u8],
    hours_after_run: Option<f64>,
) -> Result<Box<dyn WindField>, ScenarioError> {
    let text = || String::from_utf8_lossy(bytes).into_owned();
    Ok(match format {
        WindFormat::Table => Box::new(
            crate::wind::table::parse(&text())
                .map_err(ScenarioError::WindFile)?
                .to_profile(),
        ),
        WindFormat::Wyoming => Box::new(
            crate::wind::sounding::parse_wyoming(&text()).map_err(ScenarioError::WindFile)?,
        ),
        WindFormat::Csv => {
            Box::new(crate::wind::csv::parse_csv(&text()).map_err(ScenarioError::WindFile)?)
        }
        WindFormat::Nmea => {
            let track = crate::track::parse_nmea(&text()).map_err(ScenarioError::WindFile)?;
            Box::new(crate::wind::ascent::winds_from_ascent(
                &track.fixes,
                crate::replay::WIND_BIN_M,
                crate::replay::WIND_MIN_SPAN_S,
            ))
        }
        #[cfg(feature = "grib")]
        WindFormat::Gfs => {
            let g = crate::wind::gfs::GfsWind::from_grib2(bytes)?;
            let hours = hours_after_run
                .unwrap_or_else(|| g.forecast_hours().first().copied().unwrap_or(0.0));
            let origin = g.run_unix_s() + (hours * 3600.0).round() as i64;
            Box::new(g.with_time_origin_unix_s(origin))
        }
        #[cfg(not(feature = "grib"))]
        WindFormat::Gfs => {
            let _ = hours_after_run;
            return Err(ScenarioError::NoGrib);
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::str::FromStr;

    const EXAMPLE: &str = include_str!("../scenarios/example.toml");

    #[test]
    fn the_example_parses_with_its_table_wind_and_thesis_sized_uncertainty_set() {
        let s = Scenario::from_str(EXAMPLE).unwrap();
        assert!(matches!(s.wind, WindSpec::Table(_)));
        assert_eq!(s.uncertainty.scenario_count(), 162);
        assert_eq!(s.plan.waypoints.stages_per_waypoint, 3);
        assert_eq!(
            s.parafoil.as_ref().unwrap().deploy_alt_m,
            DeployAlt::Word("auto".into())
        );
    }

    #[test]
    fn an_unknown_wind_key_is_rejected() {
        let text = EXAMPLE.replace("step = 2000.0", "step = 2000.0\nstepp = 1000.0");
        let e = Scenario::from_str(&text).unwrap_err();
        assert!(e.to_string().contains("stepp"), "{e}");
        let text = format!(
            "{}[wind]\nsource = \"file\"\npath = \"w.grib2\"\nformat = \"gfs\"\nlaunch_tme = \"2026-05-29T13:00:00Z\"\n\n{}",
            &EXAMPLE[..EXAMPLE.find("[wind]").unwrap()],
            &EXAMPLE[EXAMPLE.find("# What the robust").unwrap()..]
        );
        let e = Scenario::from_str(&text).unwrap_err();
        assert!(e.to_string().contains("launch_tme"), "{e}");
    }

    #[test]
    fn a_launch_time_is_read_as_utc_and_a_bad_one_named() {
        let wind = |extra: &str| {
            format!(
                "{}[wind]\nsource = \"file\"\npath = \"w.grib2\"\nformat = \"gfs\"\n{extra}\n\n{}",
                &EXAMPLE[..EXAMPLE.find("[wind]").unwrap()],
                &EXAMPLE[EXAMPLE.find("# What the robust").unwrap()..]
            )
        };
        let s = Scenario::from_str(&wind("launch_time = \"2026-05-29T13:00:00Z\"")).unwrap();
        assert_eq!(s.launch_unix_s(), Some(1_780_059_600));
        let s = Scenario::from_str(&wind("launch_time = \"2026-05-29T15:00:00+02:00\"")).unwrap();
        assert_eq!(s.launch_unix_s(), Some(1_780_059_600));
        let e = Scenario::from_str(&wind("launch_time = \"29/05/2026 13:00\"")).unwrap_err();
        assert!(e.to_string().contains("launch_time"), "{e}");
        let e = Scenario::from_str(&wind(
            "launch_time = \"2026-05-29T13:00:00Z\"\nhours_after_run = 3.0",
        ))
        .unwrap_err();
        assert!(e.to_string().contains("not both"), "{e}");
    }

    #[test]
    fn an_unknown_planning_key_is_rejected() {
        let text = EXAMPLE.replace("states_per_stage = 40", "states_per_stag = 40");
        assert!(Scenario::from_str(&text).is_err());
    }

    #[test]
    fn a_deployment_altitude_word_other_than_auto_is_rejected() {
        let text = EXAMPLE.replace("deploy_alt_m = \"auto\"", "deploy_alt_m = \"high\"");
        assert!(matches!(
            Scenario::from_str(&text),
            Err(ScenarioError::Invalid(_))
        ));
        let text = EXAMPLE.replace("deploy_alt_m = \"auto\"", "deploy_alt_m = 3500.0");
        assert_eq!(
            Scenario::from_str(&text)
                .unwrap()
                .parafoil
                .unwrap()
                .deploy_alt_m,
            DeployAlt::Metres(3500.0)
        );
    }

    #[test]
    fn a_wind_file_is_handed_back_to_the_caller_to_read() {
        let text = EXAMPLE.replace(
            "source = \"table\"",
            "source = \"file\"\npath = \"camborne.txt\"\nformat = \"wyoming\"\n[ignored_table]",
        );
        // The table keys now sit in an unknown table: rejected, naming it.
        assert!(Scenario::from_str(&text).is_err());
        let start = EXAMPLE.find("[wind]").unwrap();
        let end = EXAMPLE.find("# What the robust").unwrap();
        let text = format!(
            "{}[wind]\nsource = \"file\"\npath = \"camborne.txt\"\nformat = \"wyoming\"\n\n{}",
            &EXAMPLE[..start],
            &EXAMPLE[end..]
        );
        let s = Scenario::from_str(&text).unwrap();
        assert_eq!(s.wind_file(), Some(("camborne.txt", WindFormat::Wyoming)));
        assert!(s.wind_field(None).is_err());
        let bad = s.wind_field(Some(b"   PRES   HGHT   DRCT   SKNT\n    hPa      m    deg   knot\n 1000.0     xx    270     10\n")).err().unwrap();
        assert!(bad.to_string().contains("line 3"), "{bad}");
    }
}
