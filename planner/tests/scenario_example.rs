//! The example scenario in planner/scenarios: parses, predicts and plans.

use homeward_planner::mission::{plan_scenario, predict_scenario};
use std::str::FromStr;

use homeward_planner::scenario::{InvalidScenario, Scenario, ScenarioError};

fn example() -> Scenario {
    let text = include_str!("../scenarios/example.toml");
    Scenario::from_str(text).unwrap()
}

#[test]
fn example_prediction_bursts_deploys_where_the_wind_drops_below_airspeed_and_lands() {
    let s = example();
    let wind = s.wind_field(None).unwrap();
    let p = predict_scenario(&s, wind.as_ref()).unwrap();
    println!(
        "deploy {:.0} m, burst {:?}, landing {:?}, miss {:?}",
        p.deploy_alt_m, p.burst, p.landing, p.miss_m
    );
    assert!((p.burst.alt_m - 28_000.0).abs() < 1e-3);
    let d = p.deployment.unwrap();
    assert!((d.alt_m - p.deploy_alt_m).abs() < 1e-3);
    // The thesis parafoil's trim flies 12.1 m/s at sea level, growing as 1/√ρ aloft (19 m/s
    // at 8.5 km): the table's wind overtakes it between the 8 km (16 m/s) and 10 km (20 m/s)
    // levels. Its hands-off glide diverges lower still, above its stability ceiling, and
    // the automatic deployment takes the lower of the two.
    let ceiling = p
        .stability_ceiling_m
        .expect("the thesis parafoil has a ceiling");
    assert!(ceiling < 8_000.0, "{ceiling}");
    assert!(
        (p.deploy_alt_m - ceiling).abs() < 1e-6,
        "{}",
        p.deploy_alt_m
    );
    assert!((p.landing.alt_m - 1_500.0).abs() < 1e-3);
    // Homing on the upwind aim point, the spiral drifts onto the target.
    assert!(p.miss_m.unwrap() < 60.0, "{:?}", p.miss_m);
    let names: Vec<_> = p.trajectory.stages.iter().map(|s| s.stage.name()).collect();
    assert_eq!(names, ["ascent", "free_fall", "parafoil", "final_approach"]);
}

#[test]
fn example_plan_reaches_the_target_through_its_waypoints() {
    let s = example();
    let wind = s.wind_field(None).unwrap();
    let plan = plan_scenario(&s, wind.as_ref()).unwrap();
    assert_eq!(plan.regions.scenario_count, 162);
    assert!(plan.waypoints.waypoints.len() >= 3);
    println!(
        "guided miss {:.1} m with {} waypoints",
        plan.guided_miss_m,
        plan.waypoints.waypoints.len()
    );
    // Flying the waypoints in the same winds, the spiral from the aim point drifts onto
    // the target: the miss is the capture circle plus a step's drift, not the ~400 m
    // the low-level wind would carry a spiral started over the target.
    assert!(plan.guided_miss_m < 60.0, "{}", plan.guided_miss_m);
    let m = plan.mission();
    let t = s.target.unwrap();
    assert_eq!(
        *m.last().unwrap(),
        homeward_planner::waypoints::MissionItem {
            lat_deg: t.lat_deg,
            lon_deg: t.lon_deg,
            alt_m: t.alt_m
        }
    );
}

#[test]
fn a_misspelt_key_is_reported_on_its_line() {
    let text = include_str!("../scenarios/example.toml").replace(
        "airframe = \"thesis-parafoil\"",
        "airfram = \"thesis-parafoil\"",
    );
    let line = text
        .lines()
        .position(|l| l.starts_with("airfram "))
        .unwrap()
        + 1;
    match Scenario::from_str(&text) {
        Err(ScenarioError::Syntax(e)) => assert_eq!(e.line, line, "{e}"),
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

#[test]
fn both_parafoil_and_parachute_is_rejected() {
    let text = format!(
        "{}\n[parachute]\ndescent_rate_mps = 5.0\n",
        include_str!("../scenarios/example.toml")
    );
    assert!(matches!(
        Scenario::from_str(&text),
        Err(ScenarioError::Invalid(_))
    ));
}

#[test]
fn a_balloon_ascent_bursts_where_the_burst_calculator_says() {
    // The balloon of the burst-calculator hand check (1.2 kg, 8.63 m, He, 1 kg payload,
    // 1.5 kg free lift): 5.351 m/s to 32,836 m above the launch.
    let text = include_str!("../scenarios/example.toml").replace(
        "rate_mps = 5.0\nburst_alt_m = 28000.0\n",
        "[ascent.balloon]\nballoon_mass_kg = 1.2\nburst_diameter_m = 8.63\ngas = \"helium\"\npayload_mass_kg = 1.0\nfree_lift_kg = 1.5\n",
    );
    let s = Scenario::from_str(&text).unwrap();
    let wind = s.wind_field(None).unwrap();
    let p = predict_scenario(&s, wind.as_ref()).unwrap();
    assert!((p.ascent_rate_mps - 5.35089).abs() < 1e-4);
    assert!(
        (p.burst.alt_m - (1_592.0 + 32_836.0)).abs() < 1.0,
        "{}",
        p.burst.alt_m
    );
    assert!((p.burst.t_s - 32_836.0 / 5.35089).abs() < 1.0);
}

#[test]
fn deploying_at_the_final_approach_height_cannot_be_planned() {
    let text = include_str!("../scenarios/example.toml")
        .replace("deploy_alt_m = \"auto\"", "deploy_alt_m = 1800.0");
    let s = Scenario::from_str(&text).unwrap();
    let wind = s.wind_field(None).unwrap();
    assert!(matches!(
        plan_scenario(&s, wind.as_ref()),
        Err(ScenarioError::NoControlledDescent { .. })
    ));
}

/// The example with one line replaced.
fn example_with(from: &str, to: &str) -> String {
    let text = include_str!("../scenarios/example.toml");
    assert!(text.contains(from), "{from:?} is not in the example");
    text.replacen(from, to, 1)
}

#[test]
fn out_of_range_and_non_finite_inputs_are_rejected_naming_the_field() {
    for (from, to, field) in [
        ("\narea_m2 = ", "\narea_m2 = 0.0 #", "[free_fall] area_m2"),
        (
            "\ndrag_coefficient = ",
            "\ndrag_coefficient = 0.0 #",
            "[free_fall] drag_coefficient",
        ),
        ("\nmass_kg = ", "\nmass_kg = nan #", "[free_fall] mass_kg"),
        ("\nlat_deg = ", "\nlat_deg = 91.0 #", "[launch] lat_deg"),
        ("\nlat_deg = ", "\nlat_deg = nan #", "[launch] lat_deg"),
        ("\nlon_deg = ", "\nlon_deg = inf #", "[launch] lon_deg"),
        ("\nrate_mps = ", "\nrate_mps = nan #", "[ascent] rate_mps"),
        (
            "\nairframe = ",
            "\nairspeed_mps = 9.0\nsink_mps = -1.0\nairframe = ",
            "[parafoil] sink_mps",
        ),
        ("\nstage_m = ", "\nstage_m = nan #", "[plan] stage_m"),
    ] {
        let text = example_with(from, to);
        match Scenario::from_str(&text) {
            Err(ScenarioError::Invalid(InvalidScenario::OutOfRange { field: f, .. })) => {
                assert_eq!(f, field, "{to}")
            }
            other => panic!("{to}: expected an out-of-range {field}, got {other:?}"),
        }
    }
}

#[test]
fn the_vehicle_gets_the_stages_above_terminal_guidance_the_target_and_the_plans_parameters() {
    use homeward_planner::mission::TERMINAL_AGL_M;
    let mut s = example();
    s.ascent.cut_alt_m = Some(20_000.0);
    let wind = s.wind_field(None).unwrap();
    let plan = plan_scenario(&s, wind.as_ref()).unwrap();
    // A cut-down below the burst is the release.
    assert!((plan.prediction.burst.alt_m - 20_000.0).abs() < 1e-3);
    let v = plan.vehicle(&s);
    let target = s.target.unwrap();
    // The hand-over: the planner's stages down to TERMINAL_AGL_M above the target, then the
    // target itself (terminal guidance homes on the route's last point), which is also home.
    let (last, stages) = v.waypoints.split_last().unwrap();
    assert_eq!(
        (last.lat_deg, last.lon_deg, last.alt_m),
        (target.lat_deg, target.lon_deg, target.alt_m)
    );
    assert!(stages
        .iter()
        .all(|w| w.alt_m >= target.alt_m + TERMINAL_AGL_M));
    let planned = plan.waypoints.mission();
    assert!(planned.starts_with(stages));
    // Left out: the stages below it and the planner's final-approach aim (its last point).
    assert!(!stages.is_empty());
    assert!(planned[stages.len()..planned.len() - 1]
        .iter()
        .all(|w| w.alt_m < target.alt_m + TERMINAL_AGL_M));
    assert_eq!(v.target, target);
    let p = s.parafoil.as_ref().unwrap();
    assert_eq!(
        v.params,
        [
            ("DEPLOY_ALT_M", plan.prediction.deploy_alt_m),
            ("CAPTURE_M", p.capture_radius_m),
            ("FINAL_AGL_M", p.final_approach_agl_m),
            ("GUIDE_MODE", 1.0),
            ("CUT_ALT_M", 20_000.0),
        ]
    );
    // Without a cut-down the vehicle keeps its own CUT_ALT_M.
    s.ascent.cut_alt_m = None;
    let plan = plan_scenario(&s, wind.as_ref()).unwrap();
    assert!(plan
        .vehicle(&s)
        .params
        .iter()
        .all(|(n, _)| *n != "CUT_ALT_M"));
}

/// One vehicle: the example names the thesis airframe, and the planner's canopy is that
/// airframe's glide trim (eq. 2.8/2.9), not numbers typed beside it.
#[test]
fn the_parafoil_flies_its_airframes_trim_unless_overridden() {
    use homeward_planner::sim::trim::glide_trim;
    use homeward_planner::sim::Airframe;
    let s = example();
    let p = s.parafoil.as_ref().unwrap();
    assert_eq!(p.airframe, "thesis-parafoil");
    let c = s.canopy().unwrap();
    let trim = glide_trim(&Airframe::thesis_parafoil(), 0.0).unwrap();
    assert!((c.airspeed_mps - trim.airspeed_mps * trim.gamma_rad.cos()).abs() < 1e-9);
    assert!((c.sink_mps - trim.sink_mps()).abs() < 1e-9);
    println!(
        "thesis parafoil trim: {:.2} m/s along the glide, {:.2} m/s horizontal, sink {:.2} m/s, L/D {:.2}",
        trim.airspeed_mps,
        c.airspeed_mps,
        c.sink_mps,
        c.airspeed_mps / c.sink_mps
    );
    // An explicit override is both numbers, and the planner flies them.
    let text = example_with(
        "\nairframe = ",
        "\nairspeed_mps = 9.0\nsink_mps = 3.0\nairframe = ",
    );
    let o = Scenario::from_str(&text).unwrap().canopy().unwrap();
    assert_eq!((o.airspeed_mps, o.sink_mps), (9.0, 3.0));
    let text = example_with("\nairframe = ", "\nsink_mps = 3.0\nairframe = ");
    let e = Scenario::from_str(&text).unwrap_err();
    assert!(e.to_string().contains("both or neither"), "{e}");
}

#[test]
fn an_airframe_file_is_read_by_the_caller_and_its_trim_flown() {
    let text = example_with(
        "airframe = \"thesis-parafoil\"",
        "airframe = \"heavier.toml\"",
    );
    let mut s = Scenario::from_str(&text).unwrap();
    assert_eq!(s.airframe_file(), Some("heavier.toml"));
    assert!(s.canopy().is_none(), "no canopy before the file is read");
    let e = s.parafoil.as_ref().unwrap().canopy().unwrap_err();
    assert!(e.to_string().contains("heavier.toml"), "{e}");
    assert!(s.load_airframe("name = \"x\"\n").is_err());
    // The thesis parafoil at twice the mass: √2 faster at the same glide angle.
    let heavier = homeward_planner::sim::airframe::THESIS_PARAFOIL_TOML
        .replace("mass_kg = 5.0\n", "mass_kg = 10.0\n");
    s.load_airframe(&heavier).unwrap();
    assert_eq!(s.airframe_file(), None);
    let (c, base) = (s.canopy().unwrap(), example().canopy().unwrap());
    assert!((c.airspeed_mps / base.airspeed_mps - 2f64.sqrt()).abs() < 1e-9);
    assert!((c.sink_mps / base.sink_mps - 2f64.sqrt()).abs() < 1e-9);
}
