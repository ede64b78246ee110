//! Comparing the browser's plan with the server's (`POST /api/plan`, the reference): the
//! same planner on the same scenario should agree to rounding.

use homeward_planner::geo::ground_distance_m;
use serde_json::Value;

use crate::plan::PlanView;

/// How the server's plan differs from the browser's.
#[derive(Debug, Clone, PartialEq)]
pub struct ServerCheck {
    pub server_items: usize,
    pub browser_items: usize,
    /// |server − browser| deployment altitude, m.
    pub deploy_diff_m: f64,
    /// Largest distance between corresponding mission items, m.
    pub max_offset_m: f64,
}

impl ServerCheck {
    /// Agreement to a metre and the same mission length.
    pub fn agrees(&self) -> bool {
        self.server_items == self.browser_items
            && self.deploy_diff_m < 1.0
            && self.max_offset_m < 1.0
    }
}

/// Compares a plan GeoJSON from the server (its `properties.deploy_alt_m` and
/// `properties.mission`) with the browser's plan; `None` if the answer lacks them.
pub fn compare(view: &PlanView, server: &Value) -> Option<ServerCheck> {
    let props = &server["properties"];
    let deploy = props["deploy_alt_m"].as_f64()?;
    let mission = props["mission"].as_array()?;
    let items: Vec<(f64, f64)> = mission
        .iter()
        .filter_map(|m| Some((m["lat_deg"].as_f64()?, m["lon_deg"].as_f64()?)))
        .collect();
    let max_offset_m = items
        .iter()
        .zip(&view.waypoints)
        .map(|(s, b)| ground_distance_m(s.0, s.1, b.lat_deg, b.lon_deg))
        .fold(0.0, f64::max);
    Some(ServerCheck {
        server_items: items.len(),
        browser_items: view.waypoints.len(),
        deploy_diff_m: (deploy - view.deploy_alt_m?).abs(),
        max_offset_m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::compute;
    use crate::plan_inputs::PlanInputs;
    use homeward_planner::mission::plan_scenario;
    use homeward_planner::output::plan_geojson;
    use homeward_planner::scenario::{parse_wind_file, Scenario};

    /// What the server answers: the planner run on the scenario TOML the console sends.
    fn server_answer(inputs: &PlanInputs) -> Value {
        let scenario: Scenario = inputs.scenario_toml().parse().unwrap();
        let wind = parse_wind_file(inputs.wind_format, inputs.wind_text.as_bytes(), None).unwrap();
        plan_geojson(&plan_scenario(&scenario, wind.as_ref()).unwrap(), 10)
    }

    #[test]
    fn the_server_planning_the_sent_scenario_agrees_with_the_browser() {
        let inputs = PlanInputs::default();
        let check = compare(&compute(&inputs), &server_answer(&inputs)).unwrap();
        assert!(check.agrees(), "{check:?}");
    }

    #[test]
    fn a_plan_for_another_target_is_reported_as_different() {
        let inputs = PlanInputs::default();
        let other = PlanInputs {
            target_lat_deg: 39.56,
            ..PlanInputs::default()
        };
        let check = compare(&compute(&inputs), &server_answer(&other)).unwrap();
        assert!(!check.agrees());
        assert!(check.max_offset_m > 100.0, "{check:?}");
    }
}
