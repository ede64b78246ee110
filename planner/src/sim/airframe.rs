//! Airframe description read from a documented TOML file: mass, inertia, reference
//! geometry and one of two aerodynamic models (thesis-style tables vs angle of attack,
//! or textbook stability derivatives). Parsed from `&str`: the planner does no I/O.

use serde::Deserialize;
use thiserror::Error;

/// The thesis parafoil (App. E, rebuilt), shipped as the default airframe: the file
/// `planner/airframes/thesis-parafoil.toml` without its comments (build.rs), which say
/// where every value comes from.
pub const THESIS_PARAFOIL_TOML: &str =
    include_str!(concat!(env!("OUT_DIR"), "/thesis-parafoil.toml"));
/// Nelson's Navion general-aviation airplane, used to validate the integrator (comments
/// stripped likewise).
pub const NAVION_TOML: &str = include_str!(concat!(env!("OUT_DIR"), "/navion.toml"));
/// The airframe a scenario flies when it names none.
pub const DEFAULT_AIRFRAME: &str = "thesis-parafoil";

/// The shipped airframes as JSON (build.rs converts the TOML): what the program reads
/// them from, so that the console's size-budgeted wasm, which has a JSON parser anyway,
/// carries no TOML parser (about 60 KB).
const THESIS_PARAFOIL_JSON: &str = include_str!(concat!(env!("OUT_DIR"), "/thesis-parafoil.json"));
const NAVION_JSON: &str = include_str!(concat!(env!("OUT_DIR"), "/navion.json"));

/// A shipped parafoil by its name (`planner/airframes/NAME.toml`): what a scenario's
/// `[parafoil] airframe` may name (the Navion is an airplane, it has no glide).
pub fn shipped(name: &str) -> Option<Airframe> {
    match name {
        "thesis-parafoil" => Some(Airframe::thesis_parafoil()),
        _ => None,
    }
}

/// Whether `name` is a shipped parafoil ([`shipped`]), without parsing it.
pub fn is_shipped(name: &str) -> bool {
    name == "thesis-parafoil"
}

#[derive(Debug, Error, PartialEq)]
pub enum AirframeError {
    #[error("airframe TOML line {line}: {message}")]
    Syntax { line: usize, message: String },
    #[error("airframe field `{field}`: {expected}")]
    Invalid {
        field: &'static str,
        expected: String,
    },
}

/// A parsed, validated airframe.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Airframe {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub mass: MassProperties,
    pub geometry: Geometry,
    pub aero: AeroModel,
    #[serde(default)]
    pub controls: ControlLimits,
    /// Constant body-x thrust, N (0 for a glider); the airplane's trim thrust.
    #[serde(default)]
    pub thrust_n: f64,
    /// Reference trim condition (airplane); gliders are trimmed by [`super::trim`].
    pub trim: Option<TrimCondition>,
    /// Canopy shape for the optional apparent-mass terms.
    pub apparent_mass: Option<CanopyShape>,
    /// Drag of the packed payload in free fall, before deployment.
    #[serde(default)]
    pub packed: PackedDrag,
}

/// Free-fall drag of the packed vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackedDrag {
    /// Drag coefficient × reference area, m².
    pub cd_area_m2: f64,
}

impl Default for PackedDrag {
    /// The thesis's free-fall example (Ch. 1): Cd 0.8 on 0.5 ft².
    fn default() -> Self {
        Self {
            cd_area_m2: 0.8 * 0.5 * 0.3048 * 0.3048,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassProperties {
    pub mass_kg: f64,
    pub ixx_kg_m2: f64,
    pub iyy_kg_m2: f64,
    pub izz_kg_m2: f64,
    #[serde(default)]
    pub ixz_kg_m2: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    pub area_m2: f64,
    pub chord_m: f64,
    pub span_m: f64,
    /// Where the moments are referred to, m (informational: the tables already are).
    #[serde(default)]
    pub moment_ref_m: [f64; 3],
}

/// Control travel; commands are clamped to these before they reach the aerodynamics.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlLimits {
    /// |δa| limit: a fraction of full asymmetric deflection (parafoil) or radians (aileron).
    pub da_max: f64,
    pub de_max: f64,
    pub dr_max: f64,
}

impl Default for ControlLimits {
    fn default() -> Self {
        Self {
            da_max: 1.0,
            de_max: 1.0,
            dr_max: 1.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrimCondition {
    pub speed_mps: f64,
    pub alt_m: f64,
    #[serde(default)]
    pub alpha_deg: f64,
    #[serde(default)]
    pub pitch_deg: f64,
    #[serde(default)]
    pub de_rad: f64,
}

/// Canopy proportions for the Lissaman–Brown apparent-mass estimate.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CanopyShape {
    /// Canopy thickness / chord.
    pub thickness_ratio: f64,
    /// Arc height / span (0 for a flat canopy).
    #[serde(default)]
    pub arc_ratio: f64,
    /// Where the added mass acts: the canopy's centre from the CG, body axes (x
    /// forward, y right, z down), m.
    #[serde(default)]
    pub offset_m: [f64; 3],
}

/// The two ways an airframe's aerodynamics are given.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum AeroModel {
    Tables(AeroTables),
    Derivatives(StabilityDerivatives),
}

/// Body-axis coefficients tabulated against angle of attack (thesis App. E, AVL-style):
/// rates are nondimensional (q̂ = q c/2V, p̂ = p b/2V, r̂ = r b/2V), β in radians,
/// control `da` in the units of `controls.da_max`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct AeroTables {
    pub alpha_deg: Vec<f64>,
    pub CX: Vec<f64>,
    pub CZ: Vec<f64>,
    pub Cm: Vec<f64>,
    pub CX_q: Vec<f64>,
    pub CZ_q: Vec<f64>,
    pub Cm_q: Vec<f64>,
    pub CY_beta: Vec<f64>,
    pub CY_p: Vec<f64>,
    pub CY_r: Vec<f64>,
    pub Cl_beta: Vec<f64>,
    pub Cl_p: Vec<f64>,
    pub Cl_r: Vec<f64>,
    pub Cn_beta: Vec<f64>,
    pub Cn_p: Vec<f64>,
    pub Cn_r: Vec<f64>,
    pub CY_da: f64,
    pub Cl_da: f64,
    pub Cn_da: f64,
    /// Parasite drag added in wind axes (lines, payload, canopy profile), through the CG.
    #[serde(default)]
    pub CD_extra: f64,
}

/// Standard nondimensional stability derivatives (per radian; rates as in
/// [`AeroTables`], α̇̂ = α̇ c/2V), about the trim reference of body = stability axes.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
#[allow(non_snake_case)]
pub struct StabilityDerivatives {
    pub CL0: f64,
    pub CL_alpha: f64,
    pub CL_alpha_dot: f64,
    pub CL_q: f64,
    pub CL_de: f64,
    pub CD0: f64,
    pub CD_alpha: f64,
    /// Induced-drag factor k in CD += k·(CL − CL0)²; 0 for the linear textbook model.
    pub CD_k: f64,
    pub Cm0: f64,
    pub Cm_alpha: f64,
    pub Cm_alpha_dot: f64,
    pub Cm_q: f64,
    pub Cm_de: f64,
    pub CY_beta: f64,
    pub CY_p: f64,
    pub CY_r: f64,
    pub CY_da: f64,
    pub CY_dr: f64,
    pub Cl_beta: f64,
    pub Cl_p: f64,
    pub Cl_r: f64,
    pub Cl_da: f64,
    pub Cl_dr: f64,
    pub Cn_beta: f64,
    pub Cn_p: f64,
    pub Cn_r: f64,
    pub Cn_da: f64,
    pub Cn_dr: f64,
}

impl Airframe {
    /// Parse and validate an airframe file's text.
    pub fn from_toml_str(text: &str) -> Result<Airframe, AirframeError> {
        let airframe: Airframe = toml::from_str(text).map_err(|e| AirframeError::Syntax {
            line: e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
                .unwrap_or(0),
            message: e.message().to_string(),
        })?;
        airframe.validate()?;
        Ok(airframe)
    }

    /// The default airframe: the thesis parafoil.
    pub fn thesis_parafoil() -> Airframe {
        Airframe::from_shipped_json(THESIS_PARAFOIL_JSON)
    }

    /// Nelson's Navion, for integrator validation.
    pub fn navion() -> Airframe {
        Airframe::from_shipped_json(NAVION_JSON)
    }

    /// A shipped file's JSON form. The files are pinned by tests (the JSON reads as the
    /// TOML does); failing to parse one is a build defect.
    fn from_shipped_json(text: &str) -> Airframe {
        let airframe: Airframe = serde_json::from_str(text).expect("a shipped airframe");
        airframe.validate().expect("a valid shipped airframe");
        airframe
    }

    fn validate(&self) -> Result<(), AirframeError> {
        positive("mass.mass_kg", self.mass.mass_kg)?;
        positive("mass.ixx_kg_m2", self.mass.ixx_kg_m2)?;
        positive("mass.iyy_kg_m2", self.mass.iyy_kg_m2)?;
        positive("mass.izz_kg_m2", self.mass.izz_kg_m2)?;
        if self.mass.ixx_kg_m2 * self.mass.izz_kg_m2 <= self.mass.ixz_kg_m2.powi(2) {
            return Err(invalid("mass.ixz_kg_m2", "Ixx·Izz − Ixz² > 0"));
        }
        positive("geometry.area_m2", self.geometry.area_m2)?;
        positive("geometry.chord_m", self.geometry.chord_m)?;
        positive("geometry.span_m", self.geometry.span_m)?;
        positive("controls.da_max", self.controls.da_max)?;
        positive("packed.cd_area_m2", self.packed.cd_area_m2)?;
        if let AeroModel::Tables(t) = &self.aero {
            t.validate()?;
        }
        if let Some(trim) = &self.trim {
            positive("trim.speed_mps", trim.speed_mps)?;
        }
        Ok(())
    }
}

impl AeroTables {
    fn validate(&self) -> Result<(), AirframeError> {
        let n = self.alpha_deg.len();
        if n < 2 || self.alpha_deg.windows(2).any(|w| w[1] <= w[0]) {
            return Err(invalid(
                "aero.alpha_deg",
                "at least two strictly increasing angles",
            ));
        }
        let columns: [(&'static str, &Vec<f64>); 15] = [
            ("aero.CX", &self.CX),
            ("aero.CZ", &self.CZ),
            ("aero.Cm", &self.Cm),
            ("aero.CX_q", &self.CX_q),
            ("aero.CZ_q", &self.CZ_q),
            ("aero.Cm_q", &self.Cm_q),
            ("aero.CY_beta", &self.CY_beta),
            ("aero.CY_p", &self.CY_p),
            ("aero.CY_r", &self.CY_r),
            ("aero.Cl_beta", &self.Cl_beta),
            ("aero.Cl_p", &self.Cl_p),
            ("aero.Cl_r", &self.Cl_r),
            ("aero.Cn_beta", &self.Cn_beta),
            ("aero.Cn_p", &self.Cn_p),
            ("aero.Cn_r", &self.Cn_r),
        ];
        for (field, col) in columns {
            if col.len() != n {
                return Err(invalid(
                    field,
                    &format!(
                        "{n} values, one per aero.alpha_deg entry (got {})",
                        col.len()
                    ),
                ));
            }
        }
        Ok(())
    }
}

fn positive(field: &'static str, v: f64) -> Result<(), AirframeError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, &format!("a positive number (got {v})")))
    }
}

fn invalid(field: &'static str, expected: &str) -> AirframeError {
    AirframeError::Invalid {
        field,
        expected: expected.to_string(),
    }
}
