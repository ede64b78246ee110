//! Planner subcommands: `homeward atmosphere`, `homeward predict` (a scenario, or the
//! rest of a recorded flight with `--log`) and `homeward plan`. Thin glue: files are read
//! here, everything else is `homeward_planner`.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use anyhow::{bail, Context};
use clap::Subcommand;
use homeward_planner::geo::wrap_lon_deg;
use homeward_planner::mission::{plan_scenario, predict_scenario, Plan, Prediction};
use homeward_planner::output::{plan_geojson, prediction_geojson, trajectory_features, utc_string};
use homeward_planner::predict::descent_fit::DescentPrior;
use homeward_planner::replay::{
    parse_from, predict_from_log, sweep, Assumptions, GroundSource, LogPrediction, SWEEP_SECONDS,
};
use homeward_planner::scenario::Scenario;
use homeward_planner::track::parse_nmea;
use homeward_planner::waypoints::Objective;
use homeward_planner::wind::WindField;
use serde_json::json;

#[derive(Debug, Subcommand)]
pub enum PlannerCommand {
    /// Print the US Standard Atmosphere 1976 at one or more geometric altitudes.
    Atmosphere {
        /// Geometric altitudes above mean sea level, metres.
        #[arg(required = true, allow_negative_numbers = true)]
        alt_m: Vec<f64>,
        /// Print one JSON document instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Predict a flight: a scenario file (ascent, burst, free fall, canopy, landing), or
    /// with --log the rest of a recorded flight from a moment after burst.
    Predict {
        /// Scenario TOML (see planner/scenarios/example.toml).
        #[arg(required_unless_present = "log", conflicts_with = "log")]
        scenario: Option<PathBuf>,
        /// A recorded flight (NMEA log): predict its landing from --from using only the
        /// winds measured on its own ascent, and report the miss from the real landing.
        #[arg(long)]
        log: Option<PathBuf>,
        /// `burst` or `burst+SECONDS`: where in the log to predict from.
        #[arg(long, requires = "log", default_value = "burst")]
        from: String,
        /// With --log: the miss from burst+0, 120, 300, 600, 900, 1200 and 1500 s, as a
        /// table (--json: an array), instead of one prediction.
        #[arg(long, requires = "log", conflicts_with = "from")]
        sweep: bool,
        /// The plan's sea-level descent rate, m/s: the descent law before the descent is
        /// seen, and the prior the fit to the descent so far is pulled toward.
        #[arg(long, requires = "log")]
        descent_rate: Option<f64>,
        /// Elevation of the landing area, m above mean sea level (default: the launch
        /// altitude).
        #[arg(long, requires = "log", allow_negative_numbers = true)]
        ground_alt: Option<f64>,
        /// With --log: a GFS GRIB2 forecast covering the flight's launch (dated by the
        /// log's RMC sentences); the ascent's winds are blended with it by their age and
        /// distance, and it alone is used above the highest fix.
        #[arg(long, requires = "log")]
        wind: Option<PathBuf>,
        /// Print one GeoJSON FeatureCollection instead of a summary.
        #[arg(long)]
        json: bool,
    },
    /// Plan a guided descent from a scenario: feasible regions (forward, backward,
    /// corridor, landing; nominal and robust), waypoints and the nominal guided path.
    Plan {
        /// Scenario TOML (see planner/scenarios/example.toml).
        scenario: PathBuf,
        /// Also write the mission (lat_deg,lon_deg,alt_m per line) as CSV to this file.
        #[arg(long)]
        mission_csv: Option<PathBuf>,
        /// Print one GeoJSON FeatureCollection instead of a summary.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(cmd: PlannerCommand) -> anyhow::Result<()> {
    match cmd {
        PlannerCommand::Atmosphere { alt_m, json } => atmosphere(&alt_m, json),
        PlannerCommand::Predict {
            scenario: Some(path),
            json,
            ..
        } => predict(&path, json),
        PlannerCommand::Predict {
            log: Some(log),
            from,
            sweep,
            descent_rate,
            ground_alt,
            wind,
            json,
            ..
        } => predict_log(
            &log,
            (!sweep).then_some(from.as_str()),
            LogAssumptions {
                descent_rate,
                ground_alt,
                wind,
            },
            json,
        ),
        PlannerCommand::Predict { .. } => bail!("give a scenario file or --log FLIGHT.nmea"),
        PlannerCommand::Plan {
            scenario,
            mission_csv,
            json,
        } => plan(&scenario, mission_csv.as_deref(), json),
    }
}

/// Reads a scenario and the airframe file it names (relative to the scenario's folder).
pub(crate) fn read_scenario(path: &Path) -> anyhow::Result<Scenario> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut scenario = Scenario::from_str(&text).with_context(|| format!("{}", path.display()))?;
    if let Some(airframe) = scenario.airframe_file() {
        let p = path.parent().unwrap_or(Path::new(".")).join(airframe);
        let text = std::fs::read_to_string(&p)
            .with_context(|| format!("reading airframe {}", p.display()))?;
        scenario
            .load_airframe(&text)
            .with_context(|| format!("airframe {}", p.display()))?;
    }
    Ok(scenario)
}

/// Reads a scenario, its airframe and the wind file it names (relative to its folder).
fn load(path: &Path) -> anyhow::Result<(Scenario, Box<dyn WindField>)> {
    let scenario = read_scenario(path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let file = match scenario.wind_file() {
        Some((wind_path, _)) => {
            let p = dir.join(wind_path);
            Some(std::fs::read(&p).with_context(|| format!("reading wind file {}", p.display()))?)
        }
        None => None,
    };
    let wind = scenario
        .wind_field(file.as_deref())
        .with_context(|| format!("{}", path.display()))?;
    Ok((scenario, wind))
}

fn predict(path: &Path, json: bool) -> anyhow::Result<()> {
    let (scenario, wind) = load(path)?;
    let p = predict_scenario(&scenario, wind.as_ref())?;
    if json {
        println!("{}", prediction_geojson(&p));
    } else {
        print_prediction(&scenario, &p);
    }
    Ok(())
}

fn fmt_state(s: &homeward_planner::predict::State) -> String {
    format!(
        "{:.5}, {:.5} at {} m, t+{:.0} s",
        s.lat_deg,
        wrap_lon_deg(s.lon_deg),
        metres(s.alt_m),
        s.t_s
    )
}

/// A state with its UTC time when the launch time is known.
fn fmt_state_at(s: &homeward_planner::predict::State, launch_unix_s: Option<i64>) -> String {
    match launch_unix_s.and_then(|l| utc_string(l as f64 + s.t_s)) {
        Some(t) => format!("{} ({t})", fmt_state(s)),
        None => fmt_state(s),
    }
}

fn print_prediction(s: &Scenario, p: &Prediction) {
    if !s.name.is_empty() {
        println!("{}", s.name);
    }
    println!(
        "ascent      {:.2} m/s to {:.0} m",
        p.ascent_rate_mps, p.burst_alt_m
    );
    let t = p.launch_unix_s;
    if let Some(l) = t.and_then(|l| utc_string(l as f64)) {
        println!("launch      {l}");
    }
    println!("burst       {}", fmt_state_at(&p.burst, t));
    if let Some(d) = p.deployment.filter(|_| p.has_deployment()) {
        println!("deployment  {}", fmt_state_at(&d, t));
        if let Some(c) = p.stability_ceiling_m.filter(|c| d.alt_m > c + 1.0) {
            println!(
                "warning     deployment above the canopy's stability ceiling ({c:.0} m): \
                 its glide diverges up there; deploy lower or leave deploy_alt_m = \"auto\""
            );
        }
    }
    println!("landing     {}", fmt_state_at(&p.landing, t));
    if let Some(m) = p.miss_m {
        println!("miss        {} m from the target", metres(m));
    }
}

fn plan(path: &Path, mission_csv: Option<&Path>, json: bool) -> anyhow::Result<()> {
    let (scenario, wind) = load(path)?;
    let plan = plan_scenario(&scenario, wind.as_ref())?;
    if let Some(out) = mission_csv {
        let mut csv = String::from("lat_deg,lon_deg,alt_m\n");
        for m in plan.mission() {
            csv.push_str(&format!(
                "{:.7},{:.7},{:.1}\n",
                m.lat_deg, m.lon_deg, m.alt_m
            ));
        }
        std::fs::write(out, csv).with_context(|| format!("writing {}", out.display()))?;
    }
    if json {
        println!("{}", plan_geojson(&plan, scenario.plan.region_every));
    } else {
        print_plan(&scenario, &plan);
    }
    Ok(())
}

fn print_plan(s: &Scenario, plan: &Plan) {
    print_prediction(s, &plan.prediction);
    let landing = plan.regions.landing(true);
    println!(
        "regions     {} stages, {} scenarios; robust landing region {:.1} km²",
        plan.regions.boundary_alts_m.len() - 1,
        plan.regions.scenario_count,
        landing.area_m2() / 1e6
    );
    println!(
        "waypoints   {}, {} waypoints, {:.0} s flying of {:.0} s descent",
        match plan.waypoints.objective {
            Objective::LeastTime => "least time",
            Objective::Flexibility => "flexibility",
        },
        plan.waypoints.waypoints.len(),
        plan.waypoints.total_flying_time_s(),
        plan.waypoints
            .legs
            .iter()
            .map(|l| l.descent_time_s)
            .sum::<f64>()
    );
    println!("mission     lat_deg     lon_deg     alt_m");
    for m in plan.mission() {
        println!(
            "         {:>10.5}  {:>10.5}  {:>8}",
            m.lat_deg,
            wrap_lon_deg(m.lon_deg),
            metres(m.alt_m)
        );
    }
    println!(
        "guided      lands {} m from the target",
        metres(plan.guided_miss_m)
    );
}

/// Reads an NMEA log, reporting the lines it skipped.
fn read_log(path: &Path) -> anyhow::Result<homeward_planner::track::Track> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let track = parse_nmea(&text).with_context(|| format!("{}", path.display()))?;
    for e in track.skipped.iter().take(5) {
        eprintln!("{}: skipped {e}", path.display());
    }
    if track.skipped.len() > 5 {
        eprintln!(
            "{}: skipped {} more lines",
            path.display(),
            track.skipped.len() - 5
        );
    }
    Ok(track)
}

/// What `predict --log` is told beyond the log.
struct LogAssumptions {
    descent_rate: Option<f64>,
    ground_alt: Option<f64>,
    wind: Option<PathBuf>,
}

/// A GFS file with time 0 at the log's first fix, which must fall in its forecast hours.
fn log_forecast(
    path: &Path,
    track: &homeward_planner::track::Track,
) -> anyhow::Result<homeward_planner::wind::gfs::GfsWind> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let gfs = homeward_planner::wind::gfs::GfsWind::from_grib2(&bytes)
        .with_context(|| format!("{}", path.display()))?;
    let Some(start) = track.start_unix_s else {
        bail!("--wind needs the flight's date, and the log has no RMC sentence with one");
    };
    gfs.hours_after_run_of(start.round() as i64)
        .with_context(|| format!("{}", path.display()))?;
    Ok(gfs.with_time_origin_unix_s(start.round() as i64))
}

/// `from`: one prediction from there; `None`: the sweep.
fn predict_log(
    path: &Path,
    from: Option<&str>,
    given: LogAssumptions,
    json: bool,
) -> anyhow::Result<()> {
    let LogAssumptions {
        descent_rate,
        ground_alt,
        wind,
    } = given;
    if let Some(r) = descent_rate {
        if !(r.is_finite() && r > 0.0) {
            bail!("--descent-rate must be a positive number of m/s, found {r}");
        }
    }
    if let Some(g) = ground_alt {
        if !(-500.0..=9000.0).contains(&g) {
            bail!("--ground-alt must be an elevation from −500 to 9,000 m, found {g}");
        }
    }
    let track = read_log(path)?;
    let gfs = wind.map(|w| log_forecast(&w, &track)).transpose()?;
    let forecast = gfs.as_ref().map(|g| g as &dyn WindField);
    let assume = Assumptions {
        descent: DescentPrior::from_plan(descent_rate),
        ground: ground_alt.map(|g| (g, GroundSource::LandingArea)),
    };
    let Some(from) = from else {
        let rows = sweep(&track, &SWEEP_SECONDS, &assume, forecast);
        if json {
            let out: Vec<serde_json::Value> = rows
                .iter()
                .map(|r| match &r.result {
                    Ok(p) => json!({
                        "requested_s": r.requested_s,
                        "seconds_after_burst": p.seconds_after_burst,
                        "from_alt_m": p.predicted.from.alt_m,
                        "sea_level_rate_mps": p.predicted.fit.law.sea_level_rate_mps,
                        "k": p.predicted.fit.law.k,
                        "ground_alt_m": p.predicted.ground.alt_m,
                        "ground_source": p.predicted.ground.source,
                        "miss_m": p.miss_m,
                    }),
                    Err(e) => json!({ "requested_s": r.requested_s, "error": e.to_string() }),
                })
                .collect();
            println!("{}", serde_json::Value::Array(out));
        } else {
            println!(
                "{:<12} {:>8} {:>9} {:>6} {:>8}",
                "from", "alt_m", "v0_mps", "k", "miss_m"
            );
            for r in &rows {
                let name = format!("burst+{:.0}", r.requested_s);
                match &r.result {
                    Ok(p) => println!(
                        "{name:<12} {:>8.0} {:>9.2} {:>6.3} {:>8}",
                        p.predicted.from.alt_m,
                        p.predicted.fit.law.sea_level_rate_mps,
                        p.predicted.fit.law.k,
                        metres(p.miss_m)
                    ),
                    Err(e) => println!("{name:<12} {e}"),
                }
            }
            if let Some(p) = rows.iter().find_map(|r| r.result.as_ref().ok()) {
                println!(
                    "ground      {} m ({})",
                    metres(p.predicted.ground.alt_m),
                    p.predicted.ground.source.describe()
                );
            }
        }
        return Ok(());
    };
    let after_s = parse_from(from)?;
    let p = predict_from_log(&track, after_s, &assume, forecast)?;
    if json {
        println!("{}", log_geojson(&p));
    } else {
        let d = &p.predicted;
        println!(
            "from        {} ({:.0} s after burst)",
            fmt_state(&d.from),
            p.seconds_after_burst
        );
        println!(
            "descent     {:.2} m/s at sea level × (ρ0/ρ)^{:.3}, {}",
            d.fit.law.sea_level_rate_mps,
            d.fit.law.k,
            if d.fit.samples == 0 {
                "the prior: no descent seen yet".to_string()
            } else {
                format!(
                    "fitted to {} windows over {:.2} of ln(ρ0/ρ) (prior's share of k {:.0} %)",
                    d.fit.samples,
                    d.fit.density_span_ln,
                    100.0 * d.fit.prior_share_k
                )
            }
        );
        println!(
            "prior       {:.2} m/s at sea level ({}), k {:.2}",
            d.prior.law.sea_level_rate_mps,
            if d.prior.planned { "given" } else { "default" },
            d.prior.law.k
        );
        println!(
            "winds       {} ascent levels{}",
            d.wind_levels,
            if forecast.is_some() {
                ", blended with the forecast"
            } else {
                ""
            }
        );
        println!(
            "ground      {} m ({})",
            metres(d.ground.alt_m),
            d.ground.source.describe()
        );
        let (a, b) = (d.landing, p.recorded_landing);
        println!(
            "predicted   {:.5}, {:.5}",
            a.lat_deg,
            wrap_lon_deg(a.lon_deg)
        );
        println!(
            "recorded    {:.5}, {:.5}",
            b.lat_deg,
            wrap_lon_deg(b.lon_deg)
        );
        println!("miss        {} m", metres(p.miss_m));
    }
    Ok(())
}

/// Whole metres, never "-0".
fn metres(v: f64) -> String {
    let r = v.round();
    format!("{:.0}", if r == 0.0 { 0.0 } else { r })
}

fn log_geojson(p: &LogPrediction) -> serde_json::Value {
    let point = |kind: &str, lat: f64, lon: f64, alt: f64| {
        json!({
            "type": "Feature",
            "geometry": { "type": "Point", "coordinates": [lon, lat, alt] },
            "properties": { "kind": kind },
        })
    };
    let d = &p.predicted;
    let mut features = trajectory_features(&d.trajectory, "trajectory");
    features.push(point("from", d.from.lat_deg, d.from.lon_deg, d.from.alt_m));
    features.push(point(
        "burst",
        d.burst.lat_deg,
        d.burst.lon_deg,
        d.burst.alt_m,
    ));
    let (a, b) = (d.landing, p.recorded_landing);
    features.push(point("predicted_landing", a.lat_deg, a.lon_deg, a.alt_m));
    features.push(point("recorded_landing", b.lat_deg, b.lon_deg, b.alt_m));
    json!({
        "type": "FeatureCollection",
        "features": features,
        "properties": {
            "predicted_landing": a,
            "recorded_landing": b,
            "miss_m": p.miss_m,
            "seconds_after_burst": p.seconds_after_burst,
            "descent_rate_mps": d.fit.law.sea_level_rate_mps,
            "descent_k": d.fit.law.k,
            "descent_fit": d.fit,
            "descent_prior": d.prior,
            "ground_alt_m": d.ground.alt_m,
            "ground_source": d.ground.source,
            "wind_levels": d.wind_levels,
        },
    })
}

fn atmosphere(alts_m: &[f64], json: bool) -> anyhow::Result<()> {
    use homeward_planner::atmosphere::at_geometric;
    let mut rows = Vec::new();
    for &alt_m in alts_m {
        let air = at_geometric(alt_m)?;
        rows.push(serde_json::json!({
            "alt_m": alt_m,
            "temperature_k": air.temperature_k,
            "pressure_pa": air.pressure_pa,
            "density_kg_m3": air.density_kg_m3,
            "speed_of_sound_mps": air.speed_of_sound_mps,
        }));
    }
    if json {
        println!("{}", serde_json::Value::Array(rows));
    } else {
        println!(
            "{:>10} {:>10} {:>12} {:>12} {:>10}",
            "alt_m", "T_K", "p_Pa", "rho_kg_m3", "a_mps"
        );
        for r in rows {
            println!(
                "{:>10.1} {:>10.3} {:>12.4} {:>12.6} {:>10.3}",
                r["alt_m"].as_f64().unwrap_or_default(),
                r["temperature_k"].as_f64().unwrap_or_default(),
                r["pressure_pa"].as_f64().unwrap_or_default(),
                r["density_kg_m3"].as_f64().unwrap_or_default(),
                r["speed_of_sound_mps"].as_f64().unwrap_or_default()
            );
        }
    }
    Ok(())
}
