//! A closed-loop descent scenario and its uncertainty set. Two presets: `realistic` (the
//! default of `homeward montecarlo`: a full flight from burst with the errors a team
//! really has) and `thesis` (the thesis's parafoil deployed at 3,000 m into its worked
//! wind table, with its robustness errors, Ch. 3.3.2–3.3.4).

use super::airframe::Airframe;
use super::autopilot::FixFeed;
use super::free_fall::FreeFallBody;
use super::gps::{GpsFault, GpsModel};
use super::kinematic::KinematicParams;
use super::sitl::SitlConfig;
use super::wind_error::Turbulence;
use crate::atmosphere::density_clamped_kg_m3;
use crate::geo::LocalFrame;
use crate::units::{AltUnit, SpeedUnit, MPS_PER_MPH, M_PER_FT};
use crate::wind::table::WindTable;
use crate::wind::{Wind, WindField, WindProfile};
use homeward_firmware::params::{Param, Params};
use std::sync::Arc;

/// Which vehicle model flies the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// Point mass with first-order turn response: fast, for ensembles.
    Kinematic,
    /// The full rigid-body model.
    SixDof,
}

/// What each run draws. The thesis's errors are bounds with uniform draws (it gives
/// bounds, not distributions); the others are σ of normal draws or processes, 0 = off.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SimUncertainty {
    /// Bias added to every wind vector's speed: ± this, m/s (thesis).
    pub wind_speed_mps: f64,
    /// Rotation of the whole profile: ± this, degrees (thesis).
    pub wind_dir_deg: f64,
    /// Release-point error: the real release point (and so the deployment point) lies
    /// uniformly inside a disc of this radius about the planned one, m (thesis).
    pub deploy_radius_m: f64,
    /// Equivalent-airspeed error range, m/s (thesis).
    pub airspeed_min_mps: f64,
    pub airspeed_max_mps: f64,
    /// Forecast error varying with height: σ per horizontal component, m/s, of a
    /// Gauss–Markov profile with correlation length `wind_profile_length_m`
    /// ([`super::wind_error`]).
    pub wind_profile_sigma_mps: f64,
    pub wind_profile_length_m: f64,
    /// Release-point error, σ per horizontal axis, m (a burst-point prediction's scatter).
    pub release_sigma_m: f64,
    /// Airspeed and sink-rate errors, σ as fractions of the trim values (canopy rigging,
    /// wing loading). The 6-DOF model flies the airspeed error as a mass change, which
    /// keeps the glide angle: it has no separate sink error.
    pub airspeed_sigma_frac: f64,
    pub sink_sigma_frac: f64,
    /// Dryden turbulence, if any.
    pub turbulence: Option<Turbulence>,
}

impl SimUncertainty {
    /// The thesis's set: wind speed ±5 mph (3.3.2), direction ±10° (Step 5), start
    /// point ±10 miles (3.3.3, applied there to the 10,000 ft start of its worked
    /// case, as here), airspeed −5…0 mph (3.3.4 flies −3 and −5 mph).
    pub fn thesis() -> Self {
        Self {
            wind_speed_mps: 5.0 * MPS_PER_MPH,
            wind_dir_deg: 10.0,
            deploy_radius_m: 10.0 * 1609.344,
            airspeed_min_mps: -5.0 * MPS_PER_MPH,
            airspeed_max_mps: 0.0,
            ..Self::none()
        }
    }

    /// What a team flying from a forecast really meets (sources in the comments):
    /// - forecast wind error 2.5 m/s σ per component, correlated over 1.5 km of height
    ///   (6–24 h global-model forecasts verify at 3–5 m/s vector RMS in the troposphere);
    /// - release (burst) point 2 km σ per axis (burst-altitude and ascent-rate scatter of
    ///   a latex balloon carried through the ascent winds);
    /// - airspeed 5 % and sink rate 5 % σ;
    /// - MIL-F-8785C light turbulence.
    ///
    /// GPS noise, rate and the EM-406A freeze are the scenario's receiver model.
    pub fn realistic() -> Self {
        Self {
            wind_profile_sigma_mps: 2.5,
            wind_profile_length_m: 1500.0,
            release_sigma_m: 2000.0,
            airspeed_sigma_frac: 0.05,
            sink_sigma_frac: 0.05,
            turbulence: Some(Turbulence::light()),
            ..Self::none()
        }
    }

    /// The per-run errors a recorded flight's measured winds leave: everything but the
    /// forecast and release errors (the flight's own burst and winds stand in for them).
    pub fn realistic_in_measured_winds() -> Self {
        Self {
            wind_profile_sigma_mps: 0.0,
            release_sigma_m: 0.0,
            ..Self::realistic()
        }
    }

    pub fn none() -> Self {
        Self {
            wind_speed_mps: 0.0,
            wind_dir_deg: 0.0,
            deploy_radius_m: 0.0,
            airspeed_min_mps: 0.0,
            airspeed_max_mps: 0.0,
            wind_profile_sigma_mps: 0.0,
            wind_profile_length_m: 1500.0,
            release_sigma_m: 0.0,
            airspeed_sigma_frac: 0.0,
            sink_sigma_frac: 0.0,
            turbulence: None,
        }
    }
}

/// A forecast wind shared by the threads of an ensemble.
pub type SharedWind = Arc<dyn WindField + Send + Sync>;

/// Everything one ensemble of descents shares.
#[derive(Clone)]
pub struct SimScenario {
    pub airframe: Airframe,
    /// The target is the frame origin.
    pub frame: LocalFrame,
    /// Ground (and target) altitude MSL.
    pub ground_alt_m: f64,
    pub deploy_alt_m: f64,
    /// The forecast (any wind field: the thesis profile, a sounding, GFS): the route is
    /// planned in it, and without `truth_wind` each run flies it with its drawn errors
    /// ([`super::wind_error::RunWind`]).
    pub wind: SharedWind,
    /// The winds the runs really fly (a recorded flight's measured descent), with only the
    /// gusts drawn on top; `None`: the forecast with its errors.
    pub truth_wind: Option<SharedWind>,
    /// Height of the route's stages: one waypoint per stage boundary.
    pub stage_m: f64,
    pub uncertainty: SimUncertainty,
    pub sitl: SitlConfig,
    pub model: ModelKind,
    /// The firmware's parameter table as flown (DEPLOY_ALT_M is set from
    /// `deploy_alt_m`, FINAL_AGL_M to 0 when `final_approach` is `Seek`).
    pub params: Params,
    pub final_approach: SimFinalMode,
    /// The run starts at release this far above the deployment altitude: the firmware
    /// sees the fall, and its own deploy relay opens the canopy.
    pub release_above_m: f64,
    pub feed: FixFeed,
}

/// What the firmware does below FINAL_AGL_M above the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimFinalMode {
    /// As its parameters say (by default the thesis's spiral mode, App. B.1/C: maximum
    /// turn down to the ground, which the wind carries by about wind × FINAL_AGL_M / sink
    /// rate).
    Firmware,
    /// FINAL_AGL_M = 0: keep steering to the target down to the ground.
    Seek,
}

impl SimScenario {
    /// The thesis preset: thesis parafoil, deployment at 3,000 m MSL over ground
    /// at sea level, target at 40° N 88° W (the origin only matters to winds that vary
    /// with position), thesis wind profile and uncertainty, default GPS and servo,
    /// firmware default parameters, the thesis's final spiral, release 500 m above the
    /// deployment, fixes fed straight to the firmware's step, kinematic model.
    pub fn thesis() -> Self {
        Self {
            airframe: Airframe::thesis_parafoil(),
            frame: LocalFrame::new(40.0, -88.0),
            ground_alt_m: 0.0,
            deploy_alt_m: 3000.0,
            wind: Arc::new(thesis_wind_table().to_profile()),
            stage_m: 1000.0 * M_PER_FT,
            uncertainty: SimUncertainty::thesis(),
            sitl: SitlConfig::default(),
            model: ModelKind::Kinematic,
            params: Params::defaults(),
            final_approach: SimFinalMode::Firmware,
            release_above_m: 500.0,
            feed: FixFeed::Direct,
            truth_wind: None,
        }
    }

    /// The realistic default: a full flight from burst. The thesis parafoil is cut down at
    /// the firmware's CUT_ALT_M (30,480 m) over a sea-level target at 40° N 88° W, falls
    /// packed, and the firmware's own deploy relay opens it at its DEPLOY_ALT_M
    /// (15,240 m; above this canopy's stability ceiling, see [`super::stability`], where
    /// the 6-DOF model loses about a third of the runs); it then flies a route planned
    /// in [`mid_latitude_wind`] (500 m stages)
    /// with the errors of [`SimUncertainty::realistic`] and a 1 Hz GPS (3 m σ, 0.2 s
    /// latency) whose altitude freezes above 23.7 km as the EM-406A's did, fed through the
    /// firmware's NMEA parser and validation until the canopy opens. Kinematic model,
    /// firmware default parameters and final approach.
    pub fn realistic() -> Self {
        let params = Params::defaults();
        let deploy_alt_m = f64::from(params.get(Param::DeployAltM));
        let release_alt_m = f64::from(params.get(Param::CutAltM));
        let sitl = SitlConfig {
            gps: GpsModel {
                fault: GpsFault::AltitudeFreezeAbove { alt_m: 23_700.0 },
                ..GpsModel::default()
            },
            ..SitlConfig::default()
        };
        Self {
            deploy_alt_m,
            release_above_m: release_alt_m - deploy_alt_m,
            wind: Arc::new(mid_latitude_wind()),
            stage_m: 500.0,
            uncertainty: SimUncertainty::realistic(),
            sitl,
            params,
            feed: FixFeed::NmeaWhilePacked,
            ..Self::thesis()
        }
    }

    /// The planned deployment point (north, east of the target): upwind by the drift a
    /// parafoil that holds its place in the air accumulates in the forecast wind, so the
    /// target sits at the centre of what it can reach, the most robust choice (thesis
    /// Step 6).
    pub fn planned_deployment(&self, kin: &KinematicParams) -> (f64, f64) {
        let (n, e, _) = self.drift_between(kin, self.deploy_alt_m, self.ground_alt_m);
        (-n, -e)
    }

    /// The planned release point: above the planned deployment, upwind by the free-fall
    /// drift between the two altitudes.
    pub fn planned_release(&self, kin: &KinematicParams) -> (f64, f64) {
        let (n, e) = self.planned_deployment(kin);
        let mut fall = FreeFallBody {
            t_s: 0.0,
            pos: super::vec3::Vec3::new(0.0, 0.0, self.deploy_alt_m + self.release_above_m),
            sink_mps: 0.0,
            mass_kg: self.airframe.mass.mass_kg,
            cd_area_m2: self.airframe.packed.cd_area_m2,
            step_s: 0.05,
            vel_ned: super::vec3::Vec3::ZERO,
        };
        let frame: LocalFrame = self.frame;
        while fall.pos.z > self.deploy_alt_m {
            fall.step(&*self.wind, &frame);
        }
        (n - fall.pos.x, e - fall.pos.y)
    }

    /// The route flown from the planned deployment; see [`Self::route_from`].
    pub fn planned_route(&self, kin: &KinematicParams) -> Vec<(f64, f64, f64)> {
        self.route_from(kin, self.planned_deployment(kin))
    }

    /// The route from a deployment at `start` (north, east): one waypoint per stage
    /// boundary (every `stage_m` above the ground) below the deployment, where the air
    /// mass the parafoil was deployed into will be when it sinks through that boundary,
    /// shifted toward the target in proportion to the time flown, ending at the target.
    /// From the planned deployment the shift is nil: riding with the air keeps the target
    /// in the middle of the reachable set all the way down, instead of arriving over it
    /// high up and being blown off by the strong layers aloft. From anywhere else the
    /// shift is a constant still-air velocity that closes the gap. `(north_m, east_m, alt_m)`.
    pub fn route_from(&self, kin: &KinematicParams, start: (f64, f64)) -> Vec<(f64, f64, f64)> {
        let base = self.ground_alt_m;
        let dz = self.stage_m;
        let mut stages = Vec::new();
        let (mut n, mut e, mut t) = (start.0, start.1, 0.0);
        let mut z = self.deploy_alt_m;
        loop {
            // The next layer boundary strictly below z, but not below the ground.
            let below = base + (((z - base) / dz) * (1.0 - 1e-12) - 1e-9).floor() * dz;
            let next = below.max(base);
            let (dn, de, dt) = self.drift_between(kin, z, next);
            n += dn;
            e += de;
            t += dt;
            stages.push((n, e, t, next));
            if next <= base || next >= z {
                break;
            }
            z = next;
        }
        // The air mass ends at (n, e) after t: the still-air flight must make up the rest.
        let (gap_n, gap_e, total_t) = (-n, -e, t.max(1e-9));
        // Under terminal guidance the stages end where it takes over, as in `Plan::mission`.
        let terminal = self.params.get(Param::GuideMode) >= 0.5;
        let floor = base
            + if terminal {
                crate::mission::TERMINAL_AGL_M
            } else {
                0.0
            };
        let mut route: Vec<(f64, f64, f64)> = stages
            .iter()
            .filter(|s| s.3 > base && s.3 >= floor)
            .map(|&(n, e, t, alt)| (n + gap_n * t / total_t, e + gap_e * t / total_t, alt))
            .collect();
        route.push((0.0, 0.0, base));
        route
    }

    /// Wind drift (north, east) and time while sinking at the trim rate from `top_m` to
    /// `bottom_m`.
    fn drift_between(&self, kin: &KinematicParams, top_m: f64, bottom_m: f64) -> (f64, f64, f64) {
        let dz: f64 = 10.0;
        let (mut n, mut e, mut t) = (0.0, 0.0, 0.0);
        let mut z = top_m;
        while z > bottom_m {
            let h = dz.min(z - bottom_m);
            let zm = z - 0.5 * h;
            let tas = kin.airspeed_sl_mps * (1.225 / density_clamped_kg_m3(zm)).sqrt();
            let dt = h / (tas * kin.glide_angle_rad.sin());
            let w = self.wind.wind_at(
                0.0,
                self.frame.origin_lat_deg,
                self.frame.origin_lon_deg,
                zm,
            );
            n += w.north_mps * dt;
            e += w.east_mps * dt;
            t += dt;
            z -= h;
        }
        (n, e, t)
    }
}

/// An idealised mid-latitude westerly profile from the ground to 32 km, the realistic
/// default's forecast: the west wind rises from 3 m/s at the ground to a 30 m/s jet at
/// 11 km (e-folding half-width 4 km) and turns easterly above 20 km (the summer
/// stratospheric easterlies, −5 m/s by 30 km); a southerly component of 2 m/s at the
/// ground veers out within 3 km, with 3 m/s more in the jet. A shape, not a fit: the
/// recorded flights (`--log`) bring real winds.
pub fn mid_latitude_wind() -> WindProfile {
    let levels = (0..=64)
        .map(|i| {
            let z = i as f64 * 500.0;
            let jet = (-((z - 11_000.0) / 4_000.0).powi(2)).exp();
            let east = 3.0 + 27.0 * jet - 8.0 * ((z - 20_000.0) / 10_000.0).clamp(0.0, 1.0);
            let north = 2.0 * (-z / 3_000.0).exp() + 3.0 * jet;
            (
                z,
                Wind {
                    east_mps: east,
                    north_mps: north,
                },
            )
        })
        .collect();
    WindProfile::new(levels)
}

/// The thesis's worked wind table (Ch. 3.3; DOMAIN.md): 1000 ft steps from the ground up,
/// [8,15,20,25,40,60,55,45,30,18] mph from [280,290,270,300,300,330,270,280,270,300]°. The
/// simulator flies it as the planner does: `wind::table`'s profile, interpolated between
/// step middles.
pub fn thesis_wind_table() -> WindTable {
    WindTable {
        alt_unit: AltUnit::Ft,
        speed_unit: SpeedUnit::Mph,
        step: 1000.0,
        base: 0.0,
        speed: vec![8.0, 15.0, 20.0, 25.0, 40.0, 60.0, 55.0, 45.0, 30.0, 18.0],
        direction: vec![
            280.0, 290.0, 270.0, 300.0, 300.0, 330.0, 270.0, 280.0, 270.0, 300.0,
        ],
    }
}
