//! `homeward window`: go/no-go over launch times. The scenario is planned at every launch
//! time of the window on one GFS forecast (the 4-D field, read once), and each time gets
//! its burst, deployment, whether the target is inside the robust landing region, the
//! margin, and the guided miss (or the nearest reachable point).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Args;
use homeward_planner::scenario::{parse_launch_time, Scenario, WindFormat};
use homeward_planner::wind::gfs::GfsWind;
use homeward_planner::window::{launch_times, plan_window, WindowEntry};

use crate::window::{check_launches, coverage, iso, launch};

#[derive(Debug, Args)]
pub struct WindowArgs {
    /// Scenario TOML whose [wind] names a GFS file (or give --wind).
    scenario: PathBuf,
    /// First launch time, RFC 3339 (e.g. 2026-05-29T12:00:00Z).
    #[arg(long)]
    from: String,
    /// Last launch time, RFC 3339 (inclusive).
    #[arg(long)]
    to: String,
    /// Time between launches: 1h, 30m, 90min, 3600s.
    #[arg(long, default_value = "1h")]
    step: String,
    /// GFS GRIB2 forecast to use instead of the scenario's wind file.
    #[arg(long)]
    wind: Option<PathBuf>,
    /// Print a JSON array, one object per launch time.
    #[arg(long)]
    json: bool,
}

pub fn run(a: WindowArgs) -> anyhow::Result<()> {
    let scenario = super::planner_cmds::read_scenario(&a.scenario)?;
    let gfs_path = forecast_path(&a, &scenario)?;
    let bytes = std::fs::read(&gfs_path)
        .with_context(|| format!("reading forecast {}", gfs_path.display()))?;
    let gfs =
        GfsWind::from_grib2(&bytes).map_err(|e| anyhow::anyhow!("{}: {e}", gfs_path.display()))?;
    let from = parse_launch_time(&a.from).context("--from")?;
    let to = parse_launch_time(&a.to).context("--to")?;
    let step_s = parse_step_s(&a.step)?;
    if to < from {
        bail!("--to {} is before --from {}", a.to, a.from);
    }
    let launches = launch_times(from, to, step_s);
    check_launches(&gfs, &launches, &gfs_path.display().to_string()).map_err(anyhow::Error::msg)?;
    let entries = plan_window(&scenario, &gfs, gfs.run_unix_s(), &launches);
    if a.json {
        let doc: Vec<_> = entries.iter().map(launch).collect();
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print_table(&scenario, &entries, &coverage(&gfs));
    }
    Ok(())
}

/// `--wind`, else the scenario's GFS wind file (relative to the scenario's folder).
fn forecast_path(a: &WindowArgs, s: &Scenario) -> anyhow::Result<PathBuf> {
    if let Some(p) = &a.wind {
        return Ok(p.clone());
    }
    match s.wind_file() {
        Some((path, WindFormat::Gfs)) => {
            Ok(a.scenario.parent().unwrap_or(Path::new(".")).join(path))
        }
        _ => bail!(
            "a launch window needs a time-varying forecast: give --wind FILE.grib2, or \
             [wind] source = \"file\", format = \"gfs\" in {}",
            a.scenario.display()
        ),
    }
}

/// `1h`, `30m`/`30min`, `3600s` or bare seconds, as seconds.
pub fn parse_step_s(text: &str) -> anyhow::Result<i64> {
    let t = text.trim();
    let split = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let n: i64 =
        number.parse().ok().filter(|n| *n > 0).with_context(|| {
            format!("--step {text:?}: give a positive whole number with h, m or s")
        })?;
    let per = match unit {
        "h" => 3600,
        "m" | "min" => 60,
        "s" | "" => 1,
        _ => bail!("--step {text:?}: the unit is h, m (min) or s"),
    };
    Ok(n * per)
}

fn print_table(s: &Scenario, entries: &[WindowEntry], coverage: &str) {
    println!("{}: launch window; the forecast {coverage}", s.name);
    println!(
        "{:<21} {:>6}  {:>20} {:>8}  {:>9} {:>9}  note",
        "launch (UTC)", "go", "burst lat,lon", "deploy m", "margin km", "miss m"
    );
    for e in entries {
        let go = if e.reachable { "GO" } else { "no-go" };
        let burst = e
            .burst
            .map_or("-".into(), |b| format!("{:.4},{:.4}", b.lat_deg, b.lon_deg));
        let deploy = e
            .deployment
            .map_or("-".into(), |d| format!("{:.0}", d.alt_m));
        let margin = e
            .margin_m
            .map_or("-".into(), |m| format!("{:.1}", m / 1000.0));
        let miss = e.guided_miss_m.map_or("-".into(), |m| format!("{m:.0}"));
        let note = match (&e.error, e.nearest_reachable) {
            (Some(err), _) => err.clone(),
            (None, Some(p)) => format!("nearest reachable {:.4},{:.4}", p.lat_deg, p.lon_deg),
            (None, None) => String::new(),
        };
        println!(
            "{:<21} {go:>6}  {burst:>20} {deploy:>8}  {margin:>9} {miss:>9}  {note}",
            iso(e.launch_unix_s)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::parse_step_s;

    #[test]
    fn steps_read_with_their_units() {
        assert_eq!(parse_step_s("1h").unwrap(), 3600);
        assert_eq!(parse_step_s("30m").unwrap(), 1800);
        assert_eq!(parse_step_s("90min").unwrap(), 5400);
        assert_eq!(parse_step_s("600s").unwrap(), 600);
        assert_eq!(parse_step_s("45").unwrap(), 45);
        assert!(parse_step_s("0h").is_err());
        assert!(parse_step_s("1d").is_err());
        assert!(parse_step_s("h").is_err());
    }
}
