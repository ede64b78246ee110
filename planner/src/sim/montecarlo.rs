//! Monte Carlo landing dispersion: N closed-loop descents, each with its own seeded
//! draw of the scenario's errors and GPS noise, run in parallel when the `parallel`
//! feature is on; the results are identical either way.

use super::airframe::Airframe;
use super::autopilot::{AutopilotSetupError, FirmwareAutopilot, SitlAutopilot};
use super::descent::Descent;
use super::free_fall::FreeFallBody;
use super::gps::GpsFix;
use super::kinematic::{Kinematic, KinematicParams};
use super::perturbed_wind::PerturbedWind;
use super::random::{in_disc, normal_pair, run_rng, uniform};
use super::scenario::{ModelKind, SimFinalMode, SimScenario};
use super::sitl::fly;
use super::six_dof::{SixDof, SixDofOptions};
use super::trim::{glide_trim, GlideTrim, TrimError};
use super::vec3::Vec3;
use super::wind_error::{forecast_error_profile, DrydenGusts, RunWind};
use crate::atmosphere::density_clamped_kg_m3;
use crate::geo::{LocalFrame, Ne};
use crate::wind::{WindField, WindProfile};
use homeward_firmware::autopilot::{Autopilot, Outputs};
use homeward_firmware::params::{Param, ParamError};
use serde::Serialize;
use serde_json::{json, Value};

/// One descent's draws and outcome (positions north/east of the target, m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunResult {
    pub run: u64,
    pub wind_speed_bias_mps: f64,
    pub wind_turn_deg: f64,
    pub airspeed_error_mps: f64,
    /// Sink rate as a multiple of the trim's (kinematic model).
    pub sink_factor: f64,
    /// Where the run was released (north, east of the target).
    pub release_north_m: f64,
    pub release_east_m: f64,
    /// Where the firmware's deploy relay opened the canopy (altitude NaN if it never did).
    pub deploy_north_m: f64,
    pub deploy_east_m: f64,
    pub deploy_alt_m: f64,
    pub land_north_m: f64,
    pub land_east_m: f64,
    pub miss_m: f64,
    pub flight_time_s: f64,
    pub landed: bool,
}

/// Miss-distance statistics about the target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    pub runs: usize,
    pub seed: u64,
    pub cep50_m: f64,
    pub cep95_m: f64,
    pub max_miss_m: f64,
    pub mean_miss_m: f64,
    /// Runs that reached the ground before the time limit.
    pub landed: usize,
}

#[derive(Debug, Clone)]
pub struct Ensemble {
    pub results: Vec<RunResult>,
    pub summary: Summary,
}

/// Fly `runs` descents of `scenario` from `seed`, each given the scenario's own plan.
pub fn run_ensemble(scenario: &SimScenario, runs: usize, seed: u64) -> Result<Ensemble, SimError> {
    let kin = KinematicParams::identify(&scenario.airframe)?;
    let plan = ReleasePlan::new(scenario, &kin);
    run_planned(scenario, &kin, &plan, runs, seed)
}

/// Fly `runs` descents of `scenario`, each given `plan`.
pub fn run_planned(
    scenario: &SimScenario,
    kin: &KinematicParams,
    plan: &ReleasePlan,
    runs: usize,
    seed: u64,
) -> Result<Ensemble, SimError> {
    let one = |i: usize| fly_one(scenario, kin, plan, seed, i as u64);
    #[cfg(feature = "parallel")]
    let results: Vec<RunResult> = {
        use rayon::prelude::*;
        (0..runs)
            .into_par_iter()
            .map(one)
            .collect::<Result<_, _>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let results: Vec<RunResult> = (0..runs).map(one).collect::<Result<_, _>>()?;
    let summary = summarize(&results, seed);
    Ok(Ensemble { results, summary })
}

/// What every run of an ensemble is planned to do: release point and route.
#[derive(Debug, Clone, PartialEq)]
pub struct ReleasePlan {
    pub release_north_m: f64,
    pub release_east_m: f64,
    /// `(north_m, east_m, alt_m)` waypoints, the target last.
    pub route: Vec<(f64, f64, f64)>,
}

impl ReleasePlan {
    pub fn new(scenario: &SimScenario, kin: &KinematicParams) -> Self {
        let (n, e) = scenario.planned_release(kin);
        ReleasePlan {
            release_north_m: n,
            release_east_m: e,
            route: scenario.planned_route(kin),
        }
    }
}

/// Salt of the second generator of a run, which draws the errors beyond the thesis's (so
/// the thesis preset's draws and GPS noise stay what they were).
const MORE_ERRORS_SEED: u64 = 0x6d6f_7265_6572_7273;

/// One run: draw the errors, release the packed vehicle, and fly the closed loop with
/// the firmware deciding when to deploy and how to steer.
pub fn fly_one(
    scenario: &SimScenario,
    kin: &KinematicParams,
    plan: &ReleasePlan,
    seed: u64,
    run: u64,
) -> Result<RunResult, SimError> {
    fly_one_traced(scenario, kin, plan, seed, run, &mut |_, _, _| {})
}

/// The firmware as one run flies it, shown after every GPS fix it takes.
pub type FixTrace<'a> = dyn FnMut(f64, &GpsFix, &Autopilot) + 'a;

/// [`fly_one`], calling `trace` after each fix (to see why a run missed).
pub fn fly_one_traced(
    scenario: &SimScenario,
    kin: &KinematicParams,
    plan: &ReleasePlan,
    seed: u64,
    run: u64,
    trace: &mut FixTrace<'_>,
) -> Result<RunResult, SimError> {
    let u = &scenario.uncertainty;
    let mut rng = run_rng(seed, run);
    let speed_bias = uniform(&mut rng, -u.wind_speed_mps, u.wind_speed_mps);
    let turn = uniform(&mut rng, -u.wind_dir_deg, u.wind_dir_deg);
    let (dn, de) = in_disc(&mut rng, u.deploy_radius_m);
    let airspeed_err = uniform(&mut rng, u.airspeed_min_mps, u.airspeed_max_mps);
    let mut more = run_rng(seed ^ MORE_ERRORS_SEED, run);
    let (rn, re) = normal_pair(&mut more);
    let (an, sn) = normal_pair(&mut more);
    let airspeed_err = airspeed_err + u.airspeed_sigma_frac * kin.airspeed_sl_mps * an;
    let sink_factor = (1.0 + u.sink_sigma_frac * sn).max(0.1);
    let release = Vec3::new(
        plan.release_north_m + dn + u.release_sigma_m * rn,
        plan.release_east_m + de + u.release_sigma_m * re,
        scenario.deploy_alt_m + scenario.release_above_m,
    );
    let top_m = release.z + 100.0;
    let (truth, error): (&(dyn WindField + Send + Sync), WindProfile) = match &scenario.truth_wind {
        Some(t) => (&**t, WindProfile::default()),
        None => (
            &*scenario.wind,
            forecast_error_profile(
                &mut more,
                u.wind_profile_sigma_mps,
                u.wind_profile_length_m,
                scenario.ground_alt_m,
                top_m,
            ),
        ),
    };
    let eas = kin.airspeed_sl_mps + airspeed_err;
    let wind = RunWind::new(
        PerturbedWind::new(truth, speed_bias, turn),
        error,
        u.turbulence.map(|t| {
            DrydenGusts::new(
                t,
                scenario.ground_alt_m,
                eas,
                run_rng(seed ^ !MORE_ERRORS_SEED, run),
            )
        }),
    );
    let mut params = scenario.params.clone();
    params.set(Param::DeployAltM, scenario.deploy_alt_m as f32)?;
    if scenario.final_approach == SimFinalMode::Seek {
        params.set(Param::FinalAglM, 0.0)?;
    }
    let mut autopilot = Traced {
        inner: FirmwareAutopilot::released(
            scenario.frame,
            &plan.route,
            params,
            scenario.feed,
            0.0,
        )?,
        trace,
    };
    // The canopy opens facing the first waypoint.
    let first = plan.route.first().copied().unwrap_or((0.0, 0.0, 0.0));
    let heading = (first.1 - release.y).atan2(first.0 - release.x);
    let fall = |step_s: f64| FreeFallBody {
        t_s: 0.0,
        pos: release,
        sink_mps: 0.0,
        mass_kg: scenario.airframe.mass.mass_kg,
        cd_area_m2: scenario.airframe.packed.cd_area_m2,
        step_s,
        vel_ned: Vec3::ZERO,
    };
    let cfg = &scenario.sitl;
    let (touchdown, deployed_at) = match scenario.model {
        ModelKind::Kinematic => {
            let open = |pos: Vec3, t_s: f64| {
                let mut m = Kinematic::new(*kin, scenario.frame, pos, heading);
                m.airspeed_offset_mps = airspeed_err;
                m.sink_factor = sink_factor;
                m.t_s = t_s;
                m
            };
            let mut d = Descent::packed(fall(kin.step_s), scenario.frame, open);
            let td = fly(&mut d, &mut autopilot, &wind, cfg, &mut rng, |_, _| {});
            (td, d.deployed_at)
        }
        ModelKind::SixDof => {
            let canopy = CanopyStart::new(scenario, kin, airspeed_err)?;
            let open = |pos: Vec3, t_s: f64| canopy.open(pos, t_s, heading, &wind);
            let mut d =
                Descent::packed(fall(SixDofOptions::default().step_s), scenario.frame, open);
            let td = fly(&mut d, &mut autopilot, &wind, cfg, &mut rng, |_, _| {});
            (td, d.deployed_at)
        }
    };
    let deployed = deployed_at.unwrap_or(release);
    Ok(RunResult {
        run,
        wind_speed_bias_mps: speed_bias,
        wind_turn_deg: turn,
        airspeed_error_mps: airspeed_err,
        sink_factor,
        release_north_m: release.x,
        release_east_m: release.y,
        deploy_north_m: deployed.x,
        deploy_east_m: deployed.y,
        deploy_alt_m: deployed_at.map_or(f64::NAN, |p| p.z),
        land_north_m: touchdown.north_m,
        land_east_m: touchdown.east_m,
        miss_m: touchdown.north_m.hypot(touchdown.east_m),
        flight_time_s: touchdown.time_s,
        landed: touchdown.landed,
    })
}

/// The firmware autopilot with a look after each fix.
struct Traced<'a, 'b> {
    inner: FirmwareAutopilot,
    trace: &'a mut FixTrace<'b>,
}

impl SitlAutopilot for Traced<'_, '_> {
    fn on_fix(&mut self, t_s: f64, fix: &GpsFix) {
        self.inner.on_fix(t_s, fix);
        (self.trace)(t_s, fix, &self.inner.firmware);
    }

    fn outputs(&mut self, t_s: f64) -> Outputs {
        self.inner.outputs(t_s)
    }
}

/// Why an ensemble could not be flown.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    #[error(transparent)]
    Trim(#[from] TrimError),
    #[error(transparent)]
    SitlAutopilot(#[from] AutopilotSetupError),
    #[error("firmware parameter: {0}")]
    Param(#[from] ParamError),
    #[error(transparent)]
    Recorded(#[from] super::recorded::RecordedError),
}

/// A 6-DOF canopy ready to open anywhere: the glide trim of the run's airframe (the
/// airspeed error made physical as a payload mass change, V ∝ √m by eq. 2.8, with the
/// inertias scaled alike).
pub struct CanopyStart {
    airframe: Airframe,
    trim: GlideTrim,
    frame: LocalFrame,
}

impl CanopyStart {
    pub fn new(
        scenario: &SimScenario,
        kin: &KinematicParams,
        airspeed_err_mps: f64,
    ) -> Result<Self, TrimError> {
        let mut af = scenario.airframe.clone();
        let scale = ((kin.airspeed_sl_mps + airspeed_err_mps) / kin.airspeed_sl_mps).max(0.1);
        // The hanging payload carries most of the inertia too: scale it with the mass.
        let k = scale * scale;
        let m = &mut af.mass;
        m.mass_kg *= k;
        m.ixx_kg_m2 *= k;
        m.iyy_kg_m2 *= k;
        m.izz_kg_m2 *= k;
        m.ixz_kg_m2 *= k;
        let trim = glide_trim(&af, 0.0)?;
        Ok(Self {
            airframe: af,
            trim,
            frame: scenario.frame,
        })
    }

    /// Steady glide at `pos` (altitude MSL in z), moving with the wind there.
    pub fn open<W: WindField + ?Sized>(
        &self,
        pos: Vec3,
        t_s: f64,
        heading_rad: f64,
        wind: &W,
    ) -> SixDof {
        // α and γ of the glide do not depend on altitude; the airspeed scales as 1/√ρ.
        let mut trim = self.trim;
        trim.airspeed_mps *= (density_clamped_kg_m3(0.0) / density_clamped_kg_m3(pos.z)).sqrt();
        let mut state = trim.state(pos.z, heading_rad);
        state.pos_ned_m = Vec3::new(pos.x, pos.y, -pos.z);
        let (lat, lon) = self.frame.to_geo(Ne {
            north_m: pos.x,
            east_m: pos.y,
        });
        let w = wind.wind_at(t_s, lat, lon, pos.z);
        state.vel_body_mps = state.vel_body_mps
            + state
                .attitude
                .rotate_inverse(Vec3::new(w.north_mps, w.east_mps, 0.0));
        let mut sim = SixDof::new(
            self.airframe.clone(),
            SixDofOptions::default(),
            self.frame,
            state,
        );
        sim.t_s = t_s;
        sim
    }
}

/// CEP50/CEP95 as nearest-rank percentiles of the miss distance.
pub fn summarize(results: &[RunResult], seed: u64) -> Summary {
    let mut miss: Vec<f64> = results.iter().map(|r| r.miss_m).collect();
    miss.sort_by(f64::total_cmp);
    let n = miss.len();
    let pct = |p: f64| {
        if n == 0 {
            0.0
        } else {
            miss[((p * n as f64).ceil() as usize).clamp(1, n) - 1]
        }
    };
    Summary {
        runs: n,
        seed,
        cep50_m: pct(0.5),
        cep95_m: pct(0.95),
        max_miss_m: miss.last().copied().unwrap_or(0.0),
        mean_miss_m: if n == 0 {
            0.0
        } else {
            miss.iter().sum::<f64>() / n as f64
        },
        landed: results.iter().filter(|r| r.landed).count(),
    }
}

impl Ensemble {
    /// The summary plus what was flown, as JSON.
    pub fn summary_json(&self, scenario: &SimScenario) -> Value {
        let u = &scenario.uncertainty;
        let mut v = serde_json::to_value(self.summary).unwrap_or(Value::Null);
        if let Value::Object(map) = &mut v {
            map.insert(
                "scenario".into(),
                json!({
                    "airframe": scenario.airframe.name,
                    "model": match scenario.model { ModelKind::Kinematic => "kinematic", ModelKind::SixDof => "six-dof" },
                    "deploy_alt_m": scenario.deploy_alt_m,
                    "ground_alt_m": scenario.ground_alt_m,
                    "target": { "lat_deg": scenario.frame.origin_lat_deg, "lon_deg": scenario.frame.origin_lon_deg },
                    "uncertainty": u,
                    "truth": if scenario.truth_wind.is_some() { "measured" } else { "forecast with drawn errors" },
                }),
            );
        }
        v
    }

    /// Target and landing points as a GeoJSON FeatureCollection ([lon, lat]).
    pub fn geojson(&self, scenario: &SimScenario) -> Value {
        let f = &scenario.frame;
        let mut features = vec![json!({
            "type": "Feature",
            "geometry": { "type": "Point", "coordinates": [f.origin_lon_deg, f.origin_lat_deg] },
            "properties": { "role": "target" },
        })];
        for r in &self.results {
            let (lat, lon) = f.to_geo(Ne {
                north_m: r.land_north_m,
                east_m: r.land_east_m,
            });
            features.push(json!({
                "type": "Feature",
                "geometry": { "type": "Point", "coordinates": [lon, lat] },
                "properties": { "role": "landing", "run": r.run, "miss_m": r.miss_m, "landed": r.landed },
            }));
        }
        json!({ "type": "FeatureCollection", "features": features })
    }
}
