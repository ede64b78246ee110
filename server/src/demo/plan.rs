//! The demo's default plan: the server holds the demo's forecast ([`DemoWind`]), plans the
//! flight with it as the console would (the same planner, the same vehicle definition the
//! demo physics flies), and — unless someone uploaded a plan first — sends the mission and
//! its parameters through the normal upload while the vehicle waits on the pad. The flight
//! then happens in [`TrueWind`], which differs from the forecast.

use std::time::Duration;

use anyhow::Context;
use homeward_planner::geo::{GeoPoint, LocalFrame, Ne};
use homeward_planner::mission::{plan_scenario, predict_scenario, VehiclePlan};
use homeward_planner::scenario::{Ascent, DeployAlt, ParafoilSpec, Scenario, WindSpec};
use homeward_planner::sim::airframe::DEFAULT_AIRFRAME;
use homeward_planner::wind::{Wind, WindField};
use homeward_wire::Phase;

use super::flight::{
    DemoWind, ASCENT_RATE_MPS, BURST_ALT_M, DEMO_CUT_ALT_M, DEMO_DEPLOY_ALT_M, FREE_FALL,
    LAUNCH_ALT_M, LAUNCH_LAT_DEG, LAUNCH_LON_DEG, PAD_SPEED_MAX,
};
use crate::api::AppState;

/// The target: this far downwind (east) of the forecast deployment point, m — inside what
/// the canopy can reach from 4 km in the demo's winds, with height to spare.
const TARGET_EAST_OF_DEPLOYMENT_M: f64 = 1500.0;

/// The forecast's error, as the demo's weather really is: a wind differing from the
/// forecast by about 1 m/s, turning with height (a realistic short-range forecast error).
#[derive(Debug, Clone, Copy, Default)]
pub struct TrueWind;

/// Amplitude of the forecast error, m/s.
const WIND_ERROR_MPS: f64 = 1.0;

impl WindField for TrueWind {
    fn wind_at(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind {
        let w = DemoWind.wind_at(t_s, lat_deg, lon_deg, alt_m);
        let turn = alt_m / 3000.0;
        Wind {
            east_mps: w.east_mps + WIND_ERROR_MPS * turn.cos(),
            north_mps: w.north_mps + WIND_ERROR_MPS * turn.sin(),
        }
    }
}

/// Step of the forecast table offered to the console, m.
const FORECAST_STEP_M: f64 = 500.0;
/// Top of that table, m.
const FORECAST_TOP_M: f64 = 20_000.0;

/// The demo's forecast as the planner's table text (direction the wind blows from), for the
/// console's planning panel.
pub fn forecast_offer() -> homeward_wire::WindOffer {
    let (mut speed, mut direction) = (Vec::new(), Vec::new());
    let mut z = 0.0;
    while z < FORECAST_TOP_M {
        // A table step holds its middle's wind.
        let mid = z + FORECAST_STEP_M / 2.0;
        let w = DemoWind.wind_at(0.0, LAUNCH_LAT_DEG, LAUNCH_LON_DEG, mid);
        speed.push(format!("{:.2}", w.east_mps.hypot(w.north_mps)));
        let from = (-w.east_mps)
            .atan2(-w.north_mps)
            .to_degrees()
            .rem_euclid(360.0);
        direction.push(format!("{from:.1}"));
        z += FORECAST_STEP_M;
    }
    homeward_wire::WindOffer {
        label: "the demo flight's forecast (server)".into(),
        format: "table".into(),
        text: format!(
            "# The demo flight's forecast: directions are where the wind blows FROM.\n\
             alt_unit = m\nspeed_unit = mps\nstep = {FORECAST_STEP_M}\nbase = 0\n\
             speed = {}\ndirection = {}\n",
            speed.join(" "),
            direction.join(" ")
        ),
    }
}

/// The demo's parafoil: the thesis airframe by name, which the planner trims for its canopy
/// and the demo physics flies ([`super::flight::DemoFlight::new`] takes its airframe from here).
pub fn demo_parafoil() -> ParafoilSpec {
    ParafoilSpec {
        capture_radius_m: homeward_firmware::params::Param::CaptureM
            .def()
            .default
            .into(),
        final_approach_agl_m: homeward_firmware::params::Param::FinalAglM
            .def()
            .default
            .into(),
        ..ParafoilSpec::of_airframe(
            DEFAULT_AIRFRAME,
            DeployAlt::Metres(f64::from(DEMO_DEPLOY_ALT_M)),
        )
    }
}

/// The demo flight as a planner scenario, its target downwind of the forecast deployment.
pub fn demo_scenario() -> anyhow::Result<Scenario> {
    let launch = GeoPoint {
        lat_deg: LAUNCH_LAT_DEG,
        lon_deg: LAUNCH_LON_DEG,
        alt_m: LAUNCH_ALT_M,
    };
    let mut s = Scenario {
        name: "demo".into(),
        launch,
        ascent: Ascent {
            rate_mps: Some(ASCENT_RATE_MPS),
            burst_alt_m: Some(BURST_ALT_M),
            balloon: None,
            cut_alt_m: Some(f64::from(DEMO_CUT_ALT_M)),
        },
        free_fall: Some(FREE_FALL),
        parafoil: Some(demo_parafoil()),
        parachute: None,
        // Provisional: the deployment does not depend on it.
        target: Some(launch),
        // The winds are the demo's forecast, handed to the planner directly.
        wind: WindSpec::Constant {
            speed_mps: 0.0,
            direction_deg: 0.0,
        },
        uncertainty: Default::default(),
        plan: Default::default(),
    };
    let p = predict_scenario(&s, &DemoWind).context("predicting the demo flight")?;
    let d = p.deployment.context("the demo flight has no deployment")?;
    let frame = LocalFrame::new(d.lat_deg, d.lon_deg);
    let (lat_deg, lon_deg) = frame.to_geo(Ne {
        north_m: 0.0,
        east_m: TARGET_EAST_OF_DEPLOYMENT_M,
    });
    s.target = Some(GeoPoint {
        lat_deg,
        lon_deg,
        alt_m: LAUNCH_ALT_M,
    });
    Ok(s)
}

/// The demo's flight for the console's planning panel to open on (its wind is offered
/// apart, labelled: [`forecast_offer`]).
pub fn plan_offer() -> Option<homeward_wire::PlanDefaults> {
    let s = demo_scenario()
        .map_err(|e| tracing::warn!("demo: no scenario to offer: {e:#}"))
        .ok()?;
    plan_defaults(&s)
}

/// A scenario (constant ascent, free fall, parafoil, target) as the console's inputs.
pub fn plan_defaults(s: &Scenario) -> Option<homeward_wire::PlanDefaults> {
    let (f, p, t) = (s.free_fall?, s.parafoil.as_ref()?, s.target?);
    let u = &s.uncertainty;
    Some(homeward_wire::PlanDefaults {
        launch_lat_deg: s.launch.lat_deg,
        launch_lon_deg: s.launch.lon_deg,
        launch_alt_m: s.launch.alt_m,
        ascent_rate_mps: s.ascent.rate_mps?,
        burst_alt_m: s.ascent.burst_alt_m?,
        cut_alt_m: s.ascent.cut_alt_m,
        mass_kg: f.mass_kg,
        drag_coefficient: f.drag_coefficient,
        area_m2: f.area_m2,
        airframe: p.airframe.clone(),
        deploy_alt_m: match p.deploy_alt_m {
            DeployAlt::Metres(m) => Some(m),
            DeployAlt::Word(_) => None,
        },
        capture_radius_m: p.capture_radius_m,
        final_approach_agl_m: p.final_approach_agl_m,
        target_lat_deg: t.lat_deg,
        target_lon_deg: t.lon_deg,
        target_alt_m: t.alt_m,
        wind_speed_error_mps: u.wind_speed_mps,
        wind_direction_error_deg: u.wind_direction_deg,
        start_error_m: u.start_m,
        airspeed_shortfall_mps: u.airspeed_shortfall_mps,
        margin_m: u.margin_m,
    })
}

/// The demo's plan, made with its forecast.
pub fn demo_plan() -> anyhow::Result<VehiclePlan> {
    let s = demo_scenario()?;
    let plan = plan_scenario(&s, &DemoWind).context("planning the demo flight")?;
    Ok(plan.vehicle(&s))
}

/// Waits for the demo vehicle to report PRELAUNCH, gives the user half the pad time `pad_s`
/// (scaled to the demo's speed) to upload a plan of their own, and otherwise uploads the
/// demo's plan through the normal upload.
pub async fn run(app: AppState, speed: f64, pad_s: f64) {
    // Planning takes a moment of CPU: off the async workers.
    let plan = match tokio::task::spawn_blocking(demo_plan).await {
        Ok(Ok(p)) => crate::mission::request_for(&p),
        Ok(Err(e)) => {
            tracing::warn!("demo: no plan to upload: {e:#}");
            return;
        }
        Err(e) => {
            tracing::warn!("demo: no plan to upload: {e:#}");
            return;
        }
    };
    let flight = loop {
        let on_pad = app
            .autopilot
            .latest_status
            .get()
            .is_some_and(|s| s.phase == Phase::PRELAUNCH);
        if let (true, Some(id)) = (on_pad, app.flight.get().await) {
            break id;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    // Half the minimum pad time: the user's chance to upload first.
    let pad_speed = speed.clamp(1.0, PAD_SPEED_MAX);
    tokio::time::sleep(Duration::from_secs_f64(0.5 * pad_s / pad_speed)).await;
    for _ in 0..3 {
        match app.store.flight_targets().await {
            Ok(t) if t.contains_key(&flight) => {
                tracing::info!(flight, "demo: a plan was uploaded, the demo's is not sent");
                return;
            }
            _ => {}
        }
        match crate::api::send_mission(&app, flight, plan.clone()).await {
            Ok(r) => {
                tracing::info!(flight, message = %r.message, "demo: plan uploaded");
                return;
            }
            Err(e) => {
                tracing::warn!(flight, error = %e.message, "demo: plan upload failed");
                tokio::time::sleep(Duration::from_secs(1)).await;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_offered_forecast_table_is_the_demo_wind() {
        let offer = forecast_offer();
        let table = homeward_planner::scenario::parse_wind_file(
            homeward_planner::scenario::WindFormat::Table,
            offer.text.as_bytes(),
            None,
        )
        .unwrap();
        for z in [1_750.0, 6_250.0, 11_250.0] {
            let (a, b) = (
                table.wind_at(0.0, LAUNCH_LAT_DEG, LAUNCH_LON_DEG, z),
                DemoWind.wind_at(0.0, LAUNCH_LAT_DEG, LAUNCH_LON_DEG, z),
            );
            assert!(
                (a.east_mps - b.east_mps).abs() < 0.05 && (a.north_mps - b.north_mps).abs() < 0.05,
                "{z} m: table {a:?}, demo {b:?}"
            );
        }
    }

    #[test]
    fn the_offered_plan_is_the_demo_scenario() {
        let s = demo_scenario().unwrap();
        let d = plan_offer().unwrap();
        let t = s.target.unwrap();
        assert_eq!((d.target_lat_deg, d.target_lon_deg), (t.lat_deg, t.lon_deg));
        assert_eq!(d.burst_alt_m, BURST_ALT_M);
        assert_eq!(d.cut_alt_m, Some(f64::from(DEMO_CUT_ALT_M)));
        assert_eq!(d.deploy_alt_m, Some(f64::from(DEMO_DEPLOY_ALT_M)));
        assert_eq!(d.airframe, s.parafoil.unwrap().airframe);
        assert_eq!(d.mass_kg, FREE_FALL.mass_kg);
        assert_eq!(d.start_error_m, s.uncertainty.start_m);
    }

    #[test]
    fn the_demo_plan_deploys_at_4_km_cuts_at_12_km_and_hands_terminal_guidance_the_target() {
        let p = demo_plan().unwrap();
        let param = |n: &str| p.params.iter().find(|(m, _)| *m == n).map(|(_, v)| *v);
        assert_eq!(param("DEPLOY_ALT_M"), Some(f64::from(DEMO_DEPLOY_ALT_M)));
        assert_eq!(param("CUT_ALT_M"), Some(f64::from(DEMO_CUT_ALT_M)));
        assert_eq!(param("GUIDE_MODE"), Some(1.0));
        // The route ends on the target itself, which terminal guidance homes on.
        let last = p.waypoints.last().unwrap();
        assert_eq!(
            (last.lat_deg, last.lon_deg, last.alt_m),
            (p.target.lat_deg, p.target.lon_deg, p.target.alt_m)
        );
        assert!(p.waypoints.len() > 1, "stages above terminal guidance");
        assert_eq!(p.target.alt_m, LAUNCH_ALT_M);
    }
}
