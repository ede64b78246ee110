//! Monte Carlo landing scatter in the browser: the planner's simulator flies the
//! firmware's own guidance through perturbed copies of the panel's winds (wind speed and
//! direction errors, airspeed error), from the plan's deployment altitude to the target.
//! Sequential here (no threads in wasm); the server's job is the reference.

use std::sync::Arc;

use homeward_planner::geo::{LocalFrame, Ne};
use homeward_planner::scenario::WindFormat;
use homeward_planner::sim::montecarlo::run_ensemble;
use homeward_planner::sim::scenario::SimScenario;
use homeward_planner::wind::WindProfile;

use crate::plan_inputs::PlanInputs;

/// The panel's winds as an altitude profile (what the simulator shares between runs).
fn profile(format: WindFormat, text: &str) -> Result<WindProfile, String> {
    use homeward_planner::wind;
    match format {
        WindFormat::Table => wind::table::parse(text)
            .map(|t| t.to_profile())
            .map_err(|e| e.to_string()),
        WindFormat::Wyoming => wind::sounding::parse_wyoming(text).map_err(|e| e.to_string()),
        WindFormat::Csv => wind::csv::parse_csv(text).map_err(|e| e.to_string()),
        WindFormat::Nmea => homeward_planner::track::parse_nmea(text)
            .map(|t| {
                wind::ascent::winds_from_ascent(
                    &t.fixes,
                    homeward_planner::replay::WIND_BIN_M,
                    homeward_planner::replay::WIND_MIN_SPAN_S,
                )
            })
            .map_err(|e| e.to_string()),
        WindFormat::Gfs => Err("GFS winds need the server (no GRIB in the console)".into()),
    }
}

/// What an ensemble gave: landing points (lat, lon), the median miss, and the airframe
/// the simulator flew (the summary names it).
#[derive(Debug, Clone, PartialEq)]
pub struct Scatter {
    pub points: Vec<(f64, f64)>,
    pub cep50_m: f64,
    pub airframe: String,
}

/// The landing scatter of `runs` simulated descents from `deploy_alt_m` to the panel's
/// target.
pub fn landing_scatter(
    inputs: &PlanInputs,
    deploy_alt_m: f64,
    runs: usize,
    seed: u64,
) -> Result<Scatter, String> {
    let wind = profile(inputs.wind_format, &inputs.wind_text)?;
    let mut s = SimScenario::thesis();
    // The panel's airframe, whose trim the plan flew.
    s.airframe = inputs.parafoil().airframe().map_err(|e| e.to_string())?;
    s.frame = LocalFrame::new(inputs.target_lat_deg, inputs.target_lon_deg);
    s.ground_alt_m = inputs.target_alt_m;
    s.deploy_alt_m = deploy_alt_m;
    s.wind = Arc::new(wind);
    let e = run_ensemble(&s, runs, seed).map_err(|e| e.to_string())?;
    let points = e
        .results
        .iter()
        .map(|r| {
            s.frame.to_geo(Ne {
                north_m: r.land_north_m,
                east_m: r.land_east_m,
            })
        })
        .collect();
    Ok(Scatter {
        points,
        cep50_m: e.summary.cep50_m,
        airframe: s.airframe.name.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_run_lands_somewhere_near_the_target() {
        let inputs = PlanInputs::default();
        let Scatter {
            points,
            cep50_m,
            airframe,
        } = landing_scatter(&inputs, 3000.0, 8, 42).unwrap();
        assert_eq!(points.len(), 8);
        assert!(!airframe.is_empty());
        // Guided from 3 km a few km from the target: every landing within 20 km of it.
        for (lat, lon) in points {
            let d = homeward_planner::geo::ground_distance_m(
                lat,
                lon,
                inputs.target_lat_deg,
                inputs.target_lon_deg,
            );
            assert!(d < 20_000.0, "landed {d} m away");
        }
        assert!(cep50_m.is_finite());
    }

    #[test]
    fn the_same_seed_gives_the_same_scatter() {
        let inputs = PlanInputs::default();
        let a = landing_scatter(&inputs, 3000.0, 3, 7).unwrap();
        let b = landing_scatter(&inputs, 3000.0, 3, 7).unwrap();
        assert_eq!(a, b);
    }
}
