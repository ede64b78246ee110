//! The launch window as the CLI prints it and the API returns it: the window checked
//! against the forecast's hours, and each launch time's entry as JSON.

use homeward_planner::predict::State;
use homeward_planner::wind::gfs::GfsWind;
use homeward_planner::window::WindowEntry;
use homeward_wire::{WindowLaunch, WindowPoint};

pub fn iso(unix_s: i64) -> String {
    chrono::DateTime::from_timestamp(unix_s, 0)
        .unwrap_or_default()
        .format("%Y-%m-%dT%H:%M:%SZ")
        .to_string()
}

/// What the forecast covers, for messages: valid times and hours after the run.
pub fn coverage(g: &GfsWind) -> String {
    let hours = g.forecast_hours();
    let (first, last) = (hours[0], hours[hours.len() - 1]);
    let at = |h: f64| iso(g.run_unix_s() + (h * 3600.0).round() as i64);
    let list: Vec<String> = hours.iter().map(|h| format!("+{h:.0}")).collect();
    format!(
        "it covers {} to {} (run {}, hours {})",
        at(first),
        at(last),
        iso(g.run_unix_s()),
        list.join(", ")
    )
}

/// Every launch must fall inside the forecast: the error names the first that does not and
/// the hours there are.
pub fn check_launches(g: &GfsWind, launches: &[i64], forecast_name: &str) -> Result<(), String> {
    match launches.iter().find(|&&t| g.hours_after_run_of(t).is_err()) {
        Some(&t) => Err(format!(
            "launch {} is outside the forecast {forecast_name}: {}",
            iso(t),
            coverage(g)
        )),
        None if launches.is_empty() => Err("the window holds no launch time".into()),
        None => Ok(()),
    }
}

fn point(s: &State) -> WindowPoint {
    WindowPoint {
        lat_deg: s.lat_deg,
        lon_deg: s.lon_deg,
        alt_m: s.alt_m,
        t_s: Some(s.t_s),
    }
}

/// One launch time as the wire carries it.
pub fn launch(e: &WindowEntry) -> WindowLaunch {
    WindowLaunch {
        launch_time: iso(e.launch_unix_s),
        launch_unix_s: e.launch_unix_s,
        reachable: e.reachable,
        margin_m: e.margin_m,
        burst: e.burst.as_ref().map(point),
        deployment: e.deployment.as_ref().map(point),
        guided_miss_m: e.guided_miss_m,
        nearest_reachable: e.nearest_reachable.map(|p| WindowPoint {
            lat_deg: p.lat_deg,
            lon_deg: p.lon_deg,
            alt_m: p.alt_m,
            t_s: None,
        }),
        error: e.error.clone(),
    }
}
