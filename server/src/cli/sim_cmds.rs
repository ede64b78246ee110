//! Simulation subcommands: `homeward simulate` (6-DOF time history as CSV) and
//! `homeward montecarlo` (closed-loop landing dispersion, from a preset or a recorded
//! flight's winds). Thin glue: files in and out
//! here, all the physics in `homeward_planner::sim`.

use anyhow::{bail, Context};
use clap::{Subcommand, ValueEnum};
use homeward_planner::sim::airframe::{NAVION_TOML, THESIS_PARAFOIL_TOML};
use homeward_planner::sim::autopilot::FixFeed;
use homeward_planner::sim::kinematic::KinematicParams;
use homeward_planner::sim::montecarlo::{run_planned, ReleasePlan};
use homeward_planner::sim::recorded::{recorded_ensemble, RecordedFlight};
use homeward_planner::sim::scenario::{ModelKind, SimFinalMode, SimScenario, SimUncertainty};
use homeward_planner::sim::stability::stability_ceiling_m;
use homeward_planner::sim::time_history::{
    simulate_csv, ControlPulse, InitialCondition, SimulateRequest,
};
use homeward_planner::sim::{Airframe, SixDofOptions};
use homeward_planner::wind::{ConstantWind, Wind};
use std::path::{Path, PathBuf};

#[derive(Debug, Subcommand)]
pub enum SimCommand {
    /// Fly an airframe open-loop in the 6-DOF model and write its time history as CSV
    /// (t, position, Euler angles, u v w, p q r, airspeed, alpha, beta, controls).
    Simulate {
        /// Airframe TOML file, or a shipped one by name: thesis-parafoil, navion.
        airframe: String,
        /// Start altitude, m MSL (airframes with a [trim] section start at theirs).
        #[arg(long, default_value_t = 1000.0)]
        alt_m: f64,
        #[arg(long, default_value_t = 0.0)]
        heading_deg: f64,
        /// Start wings-level at this airspeed instead of trimmed.
        #[arg(long)]
        speed_mps: Option<f64>,
        /// Control pulse CHANNEL:VALUE:START_S:END_S (channels da, de, dr), added to the
        /// trim controls; repeatable. The thesis's check is `de:0.1:1:2`.
        #[arg(long = "input")]
        inputs: Vec<ControlPulse>,
        #[arg(long, default_value_t = 60.0)]
        duration_s: f64,
        /// Fixed RK4 step.
        #[arg(long, default_value_t = 0.01)]
        step_s: f64,
        /// Write every n-th step.
        #[arg(long, default_value_t = 10)]
        every: usize,
        /// Include the canopy's apparent mass (off by default, as in the thesis).
        #[arg(long)]
        apparent_mass: bool,
        /// Constant wind, m/s toward the east / north.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        wind_east_mps: f64,
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        wind_north_mps: f64,
        /// Output file (default: standard output).
        #[arg(long, short)]
        output: Option<PathBuf>,
    },
    /// Fly N closed-loop descents with the firmware's autopilot in the loop and report the
    /// landing scatter.
    ///
    /// The firmware sees the release, deploys at its own DEPLOY_ALT_M and steers; the
    /// simulator supplies GPS fixes and flies the servo pulse. Presets:
    ///
    /// realistic (default): a full flight from burst. Cut down at CUT_ALT_M (30,480 m) over
    /// a sea-level target, packed free fall, deployment at DEPLOY_ALT_M (15,240 m), guided
    /// descent along a route planned in an idealised mid-latitude forecast (30 m/s jet at
    /// 11 km). Per run: forecast wind error varying with height (each component a
    /// Gauss-Markov profile in altitude, 2.5 m/s σ, 1.5 km correlation length: spectrum
    /// ∝ 1/(1+(kL)²)); release point 2 km σ per axis; airspeed and sink rate 5 % σ each;
    /// MIL-F-8785C light Dryden turbulence (W20 15 kt near the ground, 1 m/s σ aloft);
    /// GPS at 1 Hz, 0.2 s latency, 3 m σ Gauss-Markov position noise, altitude frozen
    /// above 23.7 km as the EM-406A did (NMEA through the firmware's validation while
    /// packed).
    ///
    /// thesis: the thesis parafoil released 500 m above a 3,000 m deployment into the
    /// thesis's worked wind table with its uncertainty set (wind ±5 mph, ±10°, release
    /// point within 10 miles, airspeed −5…0 mph), same GPS without the freeze.
    ///
    /// --log FLIGHT.nmea --target LAT,LON: plans the guided descent in the winds measured
    /// on the recorded ascent, releases at the recorded burst and flies every run in the
    /// winds measured on the recorded descent, with the realistic per-run draws except the
    /// forecast and release errors.
    #[command(verbatim_doc_comment)]
    Montecarlo {
        #[arg(long, default_value_t = 1000)]
        runs: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, value_enum, default_value_t = Model::Kinematic)]
        model: Model,
        #[arg(long, value_enum, default_value_t = Preset::Realistic)]
        preset: Preset,
        /// Recorded flight (NMEA) whose ascent winds plan and descent winds fly the runs.
        #[arg(long, requires = "target")]
        log: Option<PathBuf>,
        /// Target for --log, LAT,LON in degrees.
        #[arg(long, value_parser = parse_lat_lon, requires = "log")]
        target: Option<(f64, f64)>,
        /// Airframe TOML file or shipped name (default thesis-parafoil).
        #[arg(long)]
        airframe: Option<String>,
        /// Deployment altitude, m MSL (DEPLOY_ALT_M); the release stays at the preset's
        /// burst altitude (realistic) or 500 m above the deployment (thesis).
        #[arg(long)]
        deploy_alt_m: Option<f64>,
        /// Radius of the release-point error disc, m (uniform, the thesis's form).
        #[arg(long)]
        deploy_error_m: Option<f64>,
        /// Release-point error, σ per axis, m (normal).
        #[arg(long)]
        release_error_m: Option<f64>,
        /// ± wind speed error, m/s.
        #[arg(long)]
        wind_speed_error_mps: Option<f64>,
        /// ± wind direction error, degrees.
        #[arg(long)]
        wind_dir_error_deg: Option<f64>,
        /// Height-varying forecast error, σ per component, m/s.
        #[arg(long)]
        wind_profile_error_mps: Option<f64>,
        /// Airspeed error range, m/s (e.g. --airspeed-error-min-mps -2.2).
        #[arg(long, allow_negative_numbers = true)]
        airspeed_error_min_mps: Option<f64>,
        #[arg(long, allow_negative_numbers = true)]
        airspeed_error_max_mps: Option<f64>,
        /// No drawn errors at all (GPS noise stays): the guidance's own miss.
        #[arg(long)]
        no_errors: bool,
        /// Below FINAL_AGL_M: the firmware's final mode, or keep seeking the target.
        #[arg(long = "final", value_enum, default_value_t = Final::Firmware)]
        final_approach: Final,
        /// Forecast wind as CSV (the planner's wind CSV: alt_m/alt_ft plus speed and
        /// direction-from, or u/v components) instead of the preset's.
        #[arg(long)]
        wind_csv: Option<PathBuf>,
        /// Feed the firmware NMEA bytes through its parser and fix validation for the whole
        /// flight (slower). The realistic preset does so until the canopy opens, where its
        /// altitude freeze happens; the thesis preset hands fixes over directly.
        #[arg(long)]
        nmea: bool,
        /// Print the summary as JSON (runs, cep50_m, cep95_m, max_miss_m, …).
        #[arg(long)]
        json: bool,
        /// Also write target and landing points as GeoJSON here.
        #[arg(long)]
        geojson: Option<PathBuf>,
    },
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Preset {
    Realistic,
    Thesis,
}

fn parse_lat_lon(s: &str) -> Result<(f64, f64), String> {
    let (lat, lon) = s
        .split_once(',')
        .ok_or_else(|| format!("expected LAT,LON, found {s:?}"))?;
    let num = |v: &str| {
        v.trim()
            .parse::<f64>()
            .map_err(|_| format!("expected a number of degrees, found {v:?}"))
    };
    let (lat, lon) = (num(lat)?, num(lon)?);
    if !(-90.0..=90.0).contains(&lat) || !(-180.0..=180.0).contains(&lon) {
        return Err(format!("{lat},{lon} is not a latitude,longitude"));
    }
    Ok((lat, lon))
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Model {
    Kinematic,
    SixDof,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Final {
    /// Whatever the firmware's parameters choose (the thesis spiral by default).
    Firmware,
    Seek,
}

pub fn run(cmd: SimCommand) -> anyhow::Result<()> {
    match cmd {
        SimCommand::Simulate {
            airframe,
            alt_m,
            heading_deg,
            speed_mps,
            inputs,
            duration_s,
            step_s,
            every,
            apparent_mass,
            wind_east_mps,
            wind_north_mps,
            output,
        } => {
            if !(step_s > 0.0 && duration_s >= 0.0) {
                bail!("--step-s must be > 0 and --duration-s ≥ 0");
            }
            let af = load_airframe(&airframe)?;
            if apparent_mass && af.apparent_mass.is_none() {
                bail!(
                    "{airframe}: --apparent-mass needs an [apparent_mass] section in the airframe"
                );
            }
            let initial = match speed_mps {
                Some(speed_mps) => InitialCondition::Level {
                    alt_m,
                    heading_deg,
                    speed_mps,
                },
                None => InitialCondition::Trim { alt_m, heading_deg },
            };
            let req = SimulateRequest {
                initial,
                pulses: inputs,
                duration_s,
                options: SixDofOptions {
                    step_s,
                    apparent_mass,
                    ..SixDofOptions::default()
                },
                every,
            };
            let wind = ConstantWind(Wind {
                east_mps: wind_east_mps,
                north_mps: wind_north_mps,
            });
            let csv = simulate_csv(&af, &req, &wind)
                .with_context(|| format!("{airframe}: no initial condition"))?;
            write_out(output.as_deref(), &csv)
        }
        SimCommand::Montecarlo {
            runs,
            seed,
            model,
            preset,
            log,
            target,
            airframe,
            deploy_alt_m,
            deploy_error_m,
            release_error_m,
            wind_speed_error_mps,
            wind_dir_error_deg,
            wind_profile_error_mps,
            airspeed_error_min_mps,
            airspeed_error_max_mps,
            no_errors,
            final_approach,
            wind_csv,
            nmea,
            json,
            geojson,
        } => {
            let mut s = match preset {
                Preset::Realistic => SimScenario::realistic(),
                Preset::Thesis => SimScenario::thesis(),
            };
            if let Some(a) = &airframe {
                s.airframe = load_airframe(a)?;
            }
            s.model = match model {
                Model::Kinematic => ModelKind::Kinematic,
                Model::SixDof => ModelKind::SixDof,
            };
            s.final_approach = match final_approach {
                Final::Firmware => SimFinalMode::Firmware,
                Final::Seek => SimFinalMode::Seek,
            };
            if nmea {
                s.feed = FixFeed::Nmea;
            }
            if let Some(path) = &wind_csv {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading wind {}", path.display()))?;
                let profile = homeward_planner::wind::csv::parse_csv(&text)
                    .with_context(|| format!("wind {}", path.display()))?;
                s.wind = std::sync::Arc::new(profile);
            }
            if let Some(d) = deploy_alt_m {
                let release_alt_m = s.deploy_alt_m + s.release_above_m;
                s.deploy_alt_m = d;
                if matches!(preset, Preset::Realistic) {
                    s.release_above_m = release_alt_m - d;
                }
            }
            let (s, plan) = match (&log, target) {
                (Some(path), Some(target)) => {
                    let text = std::fs::read_to_string(path)
                        .with_context(|| format!("reading {}", path.display()))?;
                    let track = homeward_planner::track::parse_nmea(&text)
                        .with_context(|| format!("{}", path.display()))?;
                    let flight = RecordedFlight::from_track(&track)
                        .with_context(|| format!("{}", path.display()))?;
                    let p = recorded_ensemble(&flight, target, s)
                        .with_context(|| format!("{}", path.display()))?;
                    (p.scenario, Some(p.route))
                }
                _ => (s, None),
            };
            let mut s = s;
            let u = &mut s.uncertainty;
            if no_errors {
                *u = SimUncertainty::none();
            }
            u.deploy_radius_m = deploy_error_m.unwrap_or(u.deploy_radius_m);
            u.release_sigma_m = release_error_m.unwrap_or(u.release_sigma_m);
            u.wind_speed_mps = wind_speed_error_mps.unwrap_or(u.wind_speed_mps);
            u.wind_dir_deg = wind_dir_error_deg.unwrap_or(u.wind_dir_deg);
            u.wind_profile_sigma_mps = wind_profile_error_mps.unwrap_or(u.wind_profile_sigma_mps);
            u.airspeed_min_mps = airspeed_error_min_mps.unwrap_or(u.airspeed_min_mps);
            u.airspeed_max_mps = airspeed_error_max_mps.unwrap_or(u.airspeed_max_mps);
            if u.airspeed_min_mps > u.airspeed_max_mps || s.deploy_alt_m <= s.ground_alt_m {
                bail!("airspeed error range is empty, or the deployment is not above the ground");
            }
            if s.model == ModelKind::SixDof {
                let ceiling = stability_ceiling_m(&s.airframe).context("the canopy's trim")?;
                if let Some(c) = ceiling.filter(|c| s.deploy_alt_m > *c) {
                    eprintln!(
                        "note: deployment at {:.0} m is above the canopy's stability ceiling \
                         ({c:.0} m): its hands-off glide diverges there, and runs that depart \
                         land far off (--deploy-alt-m {c:.0} stays below it)",
                        s.deploy_alt_m
                    );
                }
            }
            let kin = KinematicParams::identify(&s.airframe).context("identifying the airframe")?;
            let plan = plan.unwrap_or_else(|| ReleasePlan::new(&s, &kin));
            let ensemble =
                run_planned(&s, &kin, &plan, runs, seed).context("setting up the ensemble")?;
            if let Some(path) = &geojson {
                let text = serde_json::to_string(&ensemble.geojson(&s))?;
                std::fs::write(path, text)
                    .with_context(|| format!("writing {}", path.display()))?;
            }
            let sm = &ensemble.summary;
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&ensemble.summary_json(&s))?
                );
            } else {
                println!(
                    "{} descents of {} from {:.0} m (seed {}): CEP50 {:.0} m, CEP95 {:.0} m, max miss {:.0} m, mean {:.0} m; {} landed",
                    sm.runs, s.airframe.name, s.deploy_alt_m, sm.seed, sm.cep50_m, sm.cep95_m, sm.max_miss_m, sm.mean_miss_m, sm.landed
                );
            }
            Ok(())
        }
    }
}

/// A path to an airframe TOML, or the name of a shipped one.
fn load_airframe(arg: &str) -> anyhow::Result<Airframe> {
    let text = match arg {
        "thesis-parafoil" if !Path::new(arg).exists() => THESIS_PARAFOIL_TOML.to_string(),
        "navion" if !Path::new(arg).exists() => NAVION_TOML.to_string(),
        path => {
            std::fs::read_to_string(path).with_context(|| format!("reading airframe {path}"))?
        }
    };
    Airframe::from_toml_str(&text).with_context(|| format!("airframe {arg}"))
}

fn write_out(path: Option<&Path>, text: &str) -> anyhow::Result<()> {
    match path {
        Some(p) => std::fs::write(p, text).with_context(|| format!("writing {}", p.display())),
        None => {
            use std::io::Write;
            std::io::stdout()
                .lock()
                .write_all(text.as_bytes())
                .context("writing to stdout")
        }
    }
}
