//! Every input of the planning panel, in SI units, and what they become for the planner:
//! a `Scenario` to run in the browser, and the same scenario as TOML for the server.

use homeward_planner::geo::GeoPoint;
use homeward_planner::predict::balloon::{BalloonSpec, Gas};
use homeward_planner::region::Uncertainty;
use homeward_planner::scenario::{
    Ascent, DeployAlt, FreeFallSpec, ParachuteSpec, ParafoilSpec, PlanSpec, Scenario, WindFormat,
    WindSpec,
};
use homeward_planner::sim::airframe::DEFAULT_AIRFRAME;
use homeward_wire::PlanDefaults;

/// The planner's example winds (planner/scenarios/example.toml) in the table text form,
/// so the panel opens on a scenario whose target is reachable.
pub const DEFAULT_WIND_TABLE: &str = "\
# Directions are where the wind blows FROM (meteorological).
alt_unit = m
speed_unit = mps
step = 2000
base = 0
speed = 4 8 12 16 20 26 32 28 20 12 8 6 6 8 10 12
direction = 250 260 270 275 280 280 285 280 275 270 260 250 100 90 90 80
";

/// Every prediction input the planning panel shows, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanInputs {
    pub launch_lat_deg: f64,
    pub launch_lon_deg: f64,
    pub launch_alt_m: f64,
    /// Launch time, Unix ms (labels predicted times; the wind sources here are steady).
    pub launch_time_ms: i64,
    pub ascent_rate_mps: f64,
    pub burst_alt_m: f64,
    /// Cut the balloon down here if it has not burst (the vehicle's CUT_ALT_M), m.
    pub cut_alt_m: Option<f64>,
    /// Balloon physics instead of the constant rate and burst altitude above.
    pub balloon: Option<BalloonSpec>,
    pub mass_kg: f64,
    pub drag_coefficient: f64,
    pub area_m2: f64,
    /// The parafoil's airframe (a shipped name): its trim gives the planner's speeds and
    /// the Monte Carlo flies it.
    pub airframe: String,
    /// `None`: automatic (thesis App. B).
    pub deploy_alt_m: Option<f64>,
    /// The default airframe's stability ceiling as the server computed it (this build of
    /// the planner has no 6-DOF model): the automatic deployment stays below it.
    pub stability_ceiling_m: Option<f64>,
    pub capture_radius_m: f64,
    pub final_approach_agl_m: f64,
    /// Sea-level rate of the round parachute drawn for comparison.
    pub parachute_rate_mps: f64,
    pub target_lat_deg: f64,
    pub target_lon_deg: f64,
    pub target_alt_m: f64,
    pub uncertainty: Uncertainty,
    pub stage_m: f64,
    pub wind_format: WindFormat,
    pub wind_text: String,
    /// Waypoints moved by hand on the map: (index in the mission, lat, lon). The guided
    /// path is flown through them; moving the target or the launch clears them.
    pub waypoint_moves: Vec<(usize, f64, f64)>,
}

impl Default for PlanInputs {
    /// The planner's example scenario (Deer Trail, Colorado).
    fn default() -> Self {
        Self {
            launch_lat_deg: 39.6082,
            launch_lon_deg: -104.0414,
            launch_alt_m: 1592.0,
            launch_time_ms: 0,
            ascent_rate_mps: 5.0,
            burst_alt_m: 28_000.0,
            cut_alt_m: None,
            balloon: None,
            mass_kg: 5.0,
            drag_coefficient: 0.8,
            area_m2: 0.0465,
            airframe: DEFAULT_AIRFRAME.to_string(),
            deploy_alt_m: None,
            stability_ceiling_m: None,
            capture_radius_m: 15.24,
            final_approach_agl_m: 304.8,
            parachute_rate_mps: 5.0,
            target_lat_deg: 39.5450,
            target_lon_deg: -103.1630,
            target_alt_m: 1500.0,
            uncertainty: Uncertainty {
                wind_speed_mps: 1.5,
                wind_direction_deg: 10.0,
                start_m: 300.0,
                airspeed_shortfall_mps: 1.0,
                margin_m: 100.0,
            },
            stage_m: 100.0,
            wind_format: WindFormat::Table,
            wind_text: DEFAULT_WIND_TABLE.to_string(),
            waypoint_moves: Vec::new(),
        }
    }
}

/// A 1200 g latex balloon on helium lifting the example's 5 kg payload: what the panel
/// offers when balloon physics is switched on.
pub const DEFAULT_BALLOON: BalloonSpec = BalloonSpec {
    balloon_mass_kg: 1.2,
    burst_diameter_m: 8.63,
    drag_coefficient: 0.3,
    gas: Gas::Helium,
    payload_mass_kg: 5.0,
    free_lift_kg: 1.5,
};

impl PlanInputs {
    /// The scenario the planner runs (parafoil variant).
    pub fn scenario(&self) -> Scenario {
        Scenario {
            name: "console".into(),
            launch: GeoPoint {
                lat_deg: self.launch_lat_deg,
                lon_deg: self.launch_lon_deg,
                alt_m: self.launch_alt_m,
            },
            ascent: match self.balloon {
                Some(b) => Ascent {
                    rate_mps: None,
                    burst_alt_m: None,
                    balloon: Some(b),
                    cut_alt_m: self.cut_alt_m,
                },
                None => Ascent {
                    rate_mps: Some(self.ascent_rate_mps),
                    burst_alt_m: Some(self.burst_alt_m),
                    balloon: None,
                    cut_alt_m: self.cut_alt_m,
                },
            },
            free_fall: Some(FreeFallSpec {
                mass_kg: self.mass_kg,
                drag_coefficient: self.drag_coefficient,
                area_m2: self.area_m2,
            }),
            parafoil: Some(self.parafoil()),
            parachute: None,
            target: Some(GeoPoint {
                lat_deg: self.target_lat_deg,
                lon_deg: self.target_lon_deg,
                alt_m: self.target_alt_m,
            }),
            wind: WindSpec::File {
                path: "console".into(),
                format: self.wind_format,
                hours_after_run: None,
                launch_time: None,
            },
            uncertainty: self.uncertainty,
            plan: PlanSpec {
                stage_m: self.stage_m,
                ..PlanSpec::default()
            },
        }
    }

    /// These inputs set to the server's flight (the demo's): everything but the winds,
    /// which come with their own label, and the launch time.
    pub fn with_defaults(&self, d: &PlanDefaults) -> PlanInputs {
        PlanInputs {
            launch_lat_deg: d.launch_lat_deg,
            launch_lon_deg: d.launch_lon_deg,
            launch_alt_m: d.launch_alt_m,
            ascent_rate_mps: d.ascent_rate_mps,
            burst_alt_m: d.burst_alt_m,
            cut_alt_m: d.cut_alt_m,
            balloon: None,
            mass_kg: d.mass_kg,
            drag_coefficient: d.drag_coefficient,
            area_m2: d.area_m2,
            airframe: d.airframe.clone(),
            deploy_alt_m: d.deploy_alt_m,
            capture_radius_m: d.capture_radius_m,
            final_approach_agl_m: d.final_approach_agl_m,
            target_lat_deg: d.target_lat_deg,
            target_lon_deg: d.target_lon_deg,
            target_alt_m: d.target_alt_m,
            uncertainty: Uncertainty {
                wind_speed_mps: d.wind_speed_error_mps,
                wind_direction_deg: d.wind_direction_error_deg,
                start_m: d.start_error_m,
                airspeed_shortfall_mps: d.airspeed_shortfall_mps,
                margin_m: d.margin_m,
            },
            waypoint_moves: Vec::new(),
            ..self.clone()
        }
    }

    /// The parafoil as the planner takes it.
    pub fn parafoil(&self) -> ParafoilSpec {
        ParafoilSpec {
            capture_radius_m: self.capture_radius_m,
            final_approach_agl_m: self.final_approach_agl_m,
            stability_ceiling_m: self
                .stability_ceiling_m
                .filter(|_| self.airframe == DEFAULT_AIRFRAME),
            ..ParafoilSpec::of_airframe(
                &self.airframe,
                match self.deploy_alt_m {
                    Some(m) => DeployAlt::Metres(m),
                    None => DeployAlt::Word("auto".into()),
                },
            )
        }
    }

    /// The scenario as the planner's TOML (planner/scenarios/example.toml), with the wind
    /// as a file the caller sends alongside: what the server's `/api/plan` takes, so the
    /// server can re-plan exactly what the browser planned.
    pub fn scenario_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(&self.scenario())
    }

    /// The same flight under a round parachute opened at `deploy_alt_m`: the unguided
    /// landing the parafoil is compared with.
    pub fn unguided_scenario(&self, deploy_alt_m: f64) -> Scenario {
        let mut s = self.scenario();
        s.parafoil = None;
        s.parachute = Some(ParachuteSpec {
            descent_rate_mps: self.parachute_rate_mps,
            deploy_alt_m: Some(deploy_alt_m),
        });
        s
    }
}

/// Parses the name of a wind format as the panel's selector spells it.
pub fn wind_format(name: &str) -> Option<WindFormat> {
    Some(match name {
        "table" => WindFormat::Table,
        "wyoming" => WindFormat::Wyoming,
        "csv" => WindFormat::Csv,
        "nmea" => WindFormat::Nmea,
        _ => return None,
    })
}

/// Guesses an uploaded wind file's format from its content (Wyoming's column header,
/// NMEA sentences, the table's `key = value` lines), else from its name; CSV otherwise.
pub fn wind_format_for_file(name: &str, text: &str) -> WindFormat {
    let lower = name.to_ascii_lowercase();
    let first = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("");
    if text.contains("PRES") && text.contains("HGHT") || lower.contains("wyoming") {
        WindFormat::Wyoming
    } else if text.contains("$GPGGA") || text.contains("$GNGGA") || lower.ends_with(".nmea") {
        WindFormat::Nmea
    } else if first.contains('=') {
        WindFormat::Table
    } else {
        WindFormat::Csv
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uploaded_wind_files_are_recognised_by_their_content() {
        let wyoming = "Sounding\n   PRES   HGHT   TEMP\n";
        assert_eq!(wind_format_for_file("x.txt", wyoming), WindFormat::Wyoming);
        assert_eq!(
            wind_format_for_file("flight.txt", "$GPGGA,1,2*00\n"),
            WindFormat::Nmea
        );
        assert_eq!(
            wind_format_for_file("w.txt", DEFAULT_WIND_TABLE),
            WindFormat::Table
        );
        assert_eq!(
            wind_format_for_file("w.csv", "alt_m,speed_mps,direction_deg\n0,3,270\n"),
            WindFormat::Csv
        );
    }

    #[test]
    fn the_servers_flight_sets_every_input_but_the_winds() {
        let d = PlanDefaults {
            launch_lat_deg: 39.62,
            launch_lon_deg: -104.04,
            launch_alt_m: 1580.0,
            ascent_rate_mps: 5.0,
            burst_alt_m: 14_000.0,
            cut_alt_m: Some(12_000.0),
            mass_kg: 5.44,
            drag_coefficient: 0.8,
            area_m2: 0.046,
            airframe: "thesis-parafoil".into(),
            deploy_alt_m: Some(4_000.0),
            capture_radius_m: 15.24,
            final_approach_agl_m: 304.8,
            target_lat_deg: 39.7,
            target_lon_deg: -103.5,
            target_alt_m: 1580.0,
            wind_speed_error_mps: 2.0,
            wind_direction_error_deg: 10.0,
            start_error_m: 16_000.0,
            airspeed_shortfall_mps: 2.0,
            margin_m: 500.0,
        };
        let mine = PlanInputs {
            wind_text: "alt_unit = m\n".into(),
            ..PlanInputs::default()
        };
        let s = mine.with_defaults(&d).scenario();
        assert_eq!(mine.with_defaults(&d).wind_text, mine.wind_text);
        assert_eq!(s.ascent.cut_alt_m, Some(12_000.0));
        assert_eq!(s.ascent.burst_alt_m, Some(14_000.0));
        let p = s.parafoil.unwrap();
        assert_eq!(p.deploy_alt_m, DeployAlt::Metres(4_000.0));
        assert_eq!(p.airframe, "thesis-parafoil");
        assert_eq!(s.target.unwrap().lat_deg, 39.7);
        assert_eq!(s.uncertainty.start_m, 16_000.0);
        assert_eq!(s.free_fall.unwrap().mass_kg, 5.44);
    }

    #[test]
    fn the_scenario_toml_reads_back_as_the_same_scenario() {
        let mut inputs = PlanInputs {
            deploy_alt_m: Some(4200.5),
            ..PlanInputs::default()
        };
        let back: Scenario = inputs.scenario_toml().unwrap().parse().unwrap();
        assert_eq!(back, inputs.scenario());
        inputs.balloon = Some(DEFAULT_BALLOON);
        inputs.deploy_alt_m = None;
        inputs.wind_format = WindFormat::Wyoming;
        let back: Scenario = inputs.scenario_toml().unwrap().parse().unwrap();
        assert_eq!(back, inputs.scenario());
    }
}
