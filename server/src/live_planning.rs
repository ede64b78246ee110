//! Live planning: from the fixes stored so far, recompute and stream what the chase team
//! asks while the payload flies — the burst and landing during ascent (winds measured on
//! this ascent, over the forecast above them), the landing if released now, the
//! sea-level-normalised descent rate (a fouled canopy shows as the wrong rate), and the
//! region the parafoil can still reach — with the flight's uploaded target watched: leaving
//! the region is a `target_unreachable` event naming the best landing left. Runs beside
//! ingest, never in its way: the work is on a blocking thread and a new computation starts
//! only when the last one is done.

use std::collections::HashMap;
use std::time::Duration;

use homeward_planner::canopy::CanopyPerformance;
use homeward_planner::geo::LocalFrame;
use homeward_planner::mission::ascent_rate_and_burst;
use homeward_planner::predict::descent::Drag;
use homeward_planner::predict::descent_fit::DescentPrior;
use homeward_planner::predict::State;
use homeward_planner::region::geojson::polygon_feature;
use homeward_planner::region::{descent_stages, regions, Convex, Uncertainty};
use homeward_planner::replay::{
    known_winds, predict_ascending, predict_descent, vertical_speed_mps, Assumptions, Ground,
    GroundSource,
};
use homeward_planner::scenario::{FreeFallSpec, Scenario};
use homeward_planner::track::Fix as TrackFix;
use homeward_planner::wind::WindField;
use homeward_wire::{Fix, GeoPoint, LiveMessage, LivePrediction, Waypoint};
use serde::Deserialize;
use std::str::FromStr;
use tokio::sync::broadcast::error::RecvError;

use crate::live::Hub;
use crate::store::Store;
use crate::wind::Dataset;

/// What live planning assumes about the flight where it cannot measure it: the flight's
/// latest plan where it has one ([`LivePlanConfig::for_plan`]), else the server's settings
/// (`[live_planning]` in the config file).
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LivePlanConfig {
    /// Where the balloon is expected to burst, m.
    pub burst_alt_m: f64,
    /// The parachute's sea-level descent rate, m/s: the descent law before the descent is
    /// seen and the prior of the law fitted to it. Unset: the planner's default, held
    /// loosely.
    pub descent_rate_mps: Option<f64>,
    /// A payload that falls with no canopy (`mass_kg`, `drag_coefficient`, `area_m2`): its
    /// drag's terminal velocity is the prior when no `descent_rate_mps` is given.
    pub free_fall: Option<FreeFallSpec>,
    /// Elevation of the landing area, m; unset: the launch altitude.
    pub ground_alt_m: Option<f64>,
    /// The parafoil, for the region it can still reach.
    pub canopy: CanopyPerformance,
    /// Least time between two computations (`min_interval_s`, seconds).
    #[serde(rename = "min_interval_s", with = "seconds")]
    pub min_interval: Duration,
}

mod seconds {
    use serde::{Deserialize, Deserializer};
    use std::time::Duration;

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Duration, D::Error> {
        let s = f64::deserialize(d)?;
        Duration::try_from_secs_f64(s).map_err(serde::de::Error::custom)
    }
}

impl Default for LivePlanConfig {
    /// Release near 30 km (the thesis), the default airframe's canopy (its glide trim, as
    /// the planner, the simulator and the demo fly it); no parachute rate (the planner's
    /// default prior).
    fn default() -> Self {
        Self {
            burst_alt_m: 30_000.0,
            descent_rate_mps: None,
            free_fall: None,
            ground_alt_m: None,
            canopy: default_canopy(),
            min_interval: Duration::from_secs(2),
        }
    }
}

/// The shipped default airframe's trim (its file is pinned by tests: failing to trim it is a
/// build defect, as `Airframe::thesis_parafoil` says).
fn default_canopy() -> CanopyPerformance {
    homeward_planner::scenario::ParafoilSpec::of_airframe(
        homeward_planner::sim::airframe::DEFAULT_AIRFRAME,
        homeward_planner::scenario::DeployAlt::Word("auto".into()),
    )
    .canopy()
    .expect("the shipped default airframe trims")
}

impl LivePlanConfig {
    /// Every number finite and in its range, naming the key that is not.
    pub fn validate(&self) -> anyhow::Result<()> {
        let check = |key: &str, v: f64, ok: bool| {
            anyhow::ensure!(
                v.is_finite() && ok,
                "[live_planning] {key} = {v} is out of range"
            );
            Ok(())
        };
        check(
            "burst_alt_m",
            self.burst_alt_m,
            (0.0..=86_000.0).contains(&self.burst_alt_m),
        )?;
        if let Some(r) = self.descent_rate_mps {
            check("descent_rate_mps", r, r > 0.0)?;
        }
        if let Some(g) = self.ground_alt_m {
            check("ground_alt_m", g, (-500.0..=9_000.0).contains(&g))?;
        }
        if let Some(f) = &self.free_fall {
            check("free_fall.mass_kg", f.mass_kg, f.mass_kg > 0.0)?;
            check(
                "free_fall.drag_coefficient",
                f.drag_coefficient,
                f.drag_coefficient > 0.0,
            )?;
            check("free_fall.area_m2", f.area_m2, f.area_m2 > 0.0)?;
        }
        check(
            "canopy.airspeed_mps",
            self.canopy.airspeed_mps,
            self.canopy.airspeed_mps > 0.0,
        )?;
        check(
            "canopy.sink_mps",
            self.canopy.sink_mps,
            self.canopy.sink_mps > 0.0,
        )
    }

    /// These settings with what the flight's own plan says in their place: its release
    /// altitude (burst or cut-down), its parachute or packed fall, its parafoil, its target's
    /// ground. What the plan does not say stays the server's.
    pub fn for_plan(&self, s: &Scenario) -> LivePlanConfig {
        let mut c = self.clone();
        if let Ok((_, release_alt_m)) = ascent_rate_and_burst(s) {
            c.burst_alt_m = release_alt_m;
        }
        match (&s.parachute, s.free_fall) {
            (Some(p), _) => c.descent_rate_mps = Some(p.descent_rate_mps),
            (None, Some(f)) => {
                c.descent_rate_mps = None;
                c.free_fall = Some(f);
            }
            (None, None) => {}
        }
        if let Some(canopy) = s.canopy() {
            c.canopy = canopy;
        }
        if let Some(t) = s.target {
            c.ground_alt_m = Some(t.alt_m);
        }
        c
    }

    /// The planner's assumptions from these settings.
    pub fn assumptions(&self) -> Assumptions {
        let descent = match (self.descent_rate_mps, self.free_fall) {
            (None, Some(f)) => DescentPrior::free_fall(&Drag {
                mass_kg: f.mass_kg,
                drag_coefficient: f.drag_coefficient,
                area_m2: f.area_m2,
            }),
            (rate, _) => DescentPrior::from_plan(rate),
        };
        Assumptions {
            descent,
            ground: self.ground_alt_m.map(|g| (g, GroundSource::LandingArea)),
        }
    }
}

/// A payload descending faster than this (m/s) after losing this much height from its
/// highest fix (m) is past burst or release.
const DESCENT_VZ_MPS: f64 = -1.0;
const DESCENT_DROP_M: f64 = 100.0;
/// A payload climbing faster than this (m/s) is still on its balloon.
const CLIMB_VZ_MPS: f64 = 0.5;
/// Height of the reachable-region stages.
const REGION_STAGE_M: f64 = 100.0;

fn geo(s: &State, t0_ms: i64) -> GeoPoint {
    GeoPoint {
        lat_deg: s.lat_deg,
        lon_deg: s.lon_deg,
        alt_m: Some(s.alt_m),
        time_ms: Some(t0_ms + (s.t_s * 1000.0) as i64),
    }
}

/// One live prediction from the fixes of a flight (time order), by the planner's replay
/// functions, the same that `homeward predict --log` measures on recorded flights; with the
/// flight's `target`, whether it is still reachable.
pub fn compute(
    fixes: &[Fix],
    dataset: Option<&Dataset>,
    cfg: &LivePlanConfig,
    target: Option<&Waypoint>,
    now_ms: i64,
) -> Option<LivePrediction> {
    let with_alt: Vec<&Fix> = fixes.iter().filter(|f| f.alt_m.is_some()).collect();
    let t0_ms = with_alt.first()?.time_ms;
    let track: Vec<TrackFix> = with_alt
        .iter()
        .map(|f| TrackFix {
            t_s: (f.time_ms - t0_ms) as f64 / 1000.0,
            lat_deg: f.lat_deg,
            lon_deg: f.lon_deg,
            alt_m: f.alt_m.unwrap_or_default(),
        })
        .collect();
    let assume = cfg.assumptions();
    let ground = Ground::given_or_launch(assume.ground, &track)?;
    let top = track
        .iter()
        .map(|f| f.alt_m)
        .fold(f64::NEG_INFINITY, f64::max);
    let last = *track.last()?;
    let vz = vertical_speed_mps(&track);
    let descending = top - last.alt_m > DESCENT_DROP_M && vz.is_some_and(|v| v < DESCENT_VZ_MPS);
    let forecast = dataset.and_then(|d| d.from_launch(t0_ms.div_euclid(1000)));
    let forecast = forecast.as_ref().map(|f| f as &dyn WindField);
    let winds = known_winds(&track, forecast);
    let measured_winds = winds
        .profile()
        .levels()
        .map(|(alt, w)| (alt, w.east_mps, w.north_mps))
        .collect();
    let mut p = LivePrediction {
        computed_at_ms: now_ms,
        burst: None,
        landing: None,
        landing_if_released_now: None,
        sea_level_descent_rate_mps: None,
        measured_winds,
        reachable_region: None,
        target_reachable: None,
        best_landing: None,
    };
    if !descending {
        // Still going up: burst at the configured altitude at the measured climb.
        if let Some(rate) = vz.filter(|v| *v > CLIMB_VZ_MPS) {
            if let Ok(t) = predict_ascending(&track, rate, cfg.burst_alt_m, &assume, forecast) {
                p.burst = t.burst().map(|s| geo(&s, t0_ms));
                p.landing = t.landing().map(|s| geo(&s, t0_ms));
            }
        }
        if last.alt_m > ground.alt_m + DESCENT_DROP_M {
            if let Ok(d) = predict_descent(&track, &assume, forecast) {
                p.landing_if_released_now = d.trajectory.landing().map(|s| geo(&s, t0_ms));
            }
        }
    } else if let Ok(d) = predict_descent(&track, &assume, forecast) {
        p.sea_level_descent_rate_mps = (d.fit.samples > 0).then_some(d.fit.law.sea_level_rate_mps);
        p.landing = d.trajectory.landing().map(|s| geo(&s, t0_ms));
        if let Some(region) = reachable(&d.from, ground.alt_m, &winds, cfg) {
            let frame = LocalFrame::new(d.from.lat_deg, d.from.lon_deg);
            let props = serde_json::json!({ "kind": "reachable", "alt_m": ground.alt_m, "scenario_count": 1 });
            p.reachable_region = polygon_feature(&region, &frame, props)
                .map(|f| serde_json::json!({ "type": "FeatureCollection", "features": [f] }));
            if let Some(t) = target {
                let (inside, best) = watch_target(&region, &frame, t);
                p.target_reachable = Some(inside);
                p.best_landing = best.map(|(lat_deg, lon_deg)| GeoPoint {
                    lat_deg,
                    lon_deg,
                    alt_m: Some(t.alt_m),
                    time_ms: None,
                });
            }
        }
    }
    Some(p)
}

/// Slack of the inside test, m: a target on the region's edge counts as reachable.
const REACH_TOLERANCE_M: f64 = 1.0;

/// Whether `target` lies in `region` (local to `frame`), and if not the region's point
/// nearest to it (lat, lon): the best landing left.
fn watch_target(
    region: &Convex,
    frame: &LocalFrame,
    target: &Waypoint,
) -> (bool, Option<(f64, f64)>) {
    let t = frame.to_local(target.lat_deg, target.lon_deg);
    let (x, y) = (t.east_m, t.north_m);
    if region.contains(x, y, REACH_TOLERANCE_M) {
        return (true, None);
    }
    let v = region.vertices();
    let nearest = (0..v.len())
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len2 = dx * dx + dy * dy;
            let k = if len2 > 0.0 {
                (((x - a.0) * dx + (y - a.1) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (a.0 + k * dx, a.1 + k * dy)
        })
        .min_by(|p, q| {
            let d = |p: &(f64, f64)| (p.0 - x).hypot(p.1 - y);
            d(p).total_cmp(&d(q))
        });
    let best = nearest.map(|(e, n)| {
        frame.to_geo(homeward_planner::geo::Ne {
            north_m: n,
            east_m: e,
        })
    });
    (false, best)
}

/// Where the parafoil can still land from here: the forward reachable region to the
/// ground, in the local frame at `start`.
fn reachable(
    start: &State,
    ground_m: f64,
    wind: &dyn WindField,
    cfg: &LivePlanConfig,
) -> Option<Convex> {
    if start.alt_m <= ground_m + 1.0 {
        return None;
    }
    let stages = descent_stages(
        |alt| wind.wind_at(start.t_s, start.lat_deg, start.lon_deg, alt),
        &cfg.canopy,
        start.alt_m,
        ground_m,
        REGION_STAGE_M,
    );
    let r = regions(&stages, (0.0, 0.0), (0.0, 0.0), &Uncertainty::none());
    Some(r.landing(false).clone()).filter(|c| !c.is_empty())
}

/// Follows the live stream and publishes a prediction per flight as fixes arrive: at most
/// one computation per `min_interval`, and always one after the last fix of a burst of data.
pub async fn run(
    hub: Hub,
    store: Store,
    forecast: crate::forecast::SharedForecast,
    cfg: LivePlanConfig,
    source: &'static str,
) {
    let mut rx = hub.subscribe_typed();
    // Flights whose target was last seen out of reach: one event when it leaves, one when
    // it comes back.
    let watch = std::sync::Arc::new(std::sync::Mutex::new(HashMap::<i64, bool>::new()));
    let mut tracks: HashMap<i64, Vec<Fix>> = HashMap::new();
    // Flights with fixes not yet planned on.
    let mut dirty: Vec<i64> = Vec::new();
    let mut next_due = tokio::time::Instant::now();
    let mut busy: Option<tokio::task::JoinHandle<()>> = None;
    // Each flight's plan as last read and what it gave: parsed again only when it changes.
    type Parsed = HashMap<i64, (String, Option<LivePlanConfig>)>;
    let parsed = std::sync::Arc::new(std::sync::Mutex::new(Parsed::new()));
    loop {
        let wait = async {
            if dirty.is_empty() {
                std::future::pending::<()>().await;
            }
            tokio::time::sleep_until(next_due).await;
        };
        tokio::select! {
            msg = rx.recv() => match msg {
                // A callsign in any case: `--callsign w3eax-11` hears W3EAX-11.
                Ok(LiveMessage::Fix { flight_id, source: s, fix })
                    if s.as_str().eq_ignore_ascii_case(source) =>
                {
                    let track = tracks.entry(flight_id).or_default();
                    // Time going backwards is a replay seeking back: start that flight afresh.
                    if track.last().is_some_and(|l| fix.time_ms < l.time_ms) {
                        track.clear();
                    }
                    track.push(fix);
                    if !dirty.contains(&flight_id) {
                        dirty.push(flight_id);
                    }
                }
                Ok(_) => {}
                // Fell behind: the fixes are in the store, the next ones will trigger a run.
                Err(RecvError::Lagged(_)) => {}
                Err(RecvError::Closed) => return,
            },
            _ = wait => {
                if busy.as_ref().is_some_and(|h| !h.is_finished()) {
                    next_due = tokio::time::Instant::now() + Duration::from_millis(200);
                    continue;
                }
                next_due = tokio::time::Instant::now() + cfg.min_interval;
                let jobs: Vec<(i64, Vec<Fix>)> =
                    dirty.drain(..).filter_map(|id| tracks.get(&id).map(|t| (id, t.clone()))).collect();
                let (ds, c, hub, store, watch) =
                    (forecast.current(), cfg.clone(), hub.clone(), store.clone(), watch.clone());
                let parsed = parsed.clone();
                busy = Some(tokio::spawn(async move {
                    let targets = store.flight_targets().await.unwrap_or_default();
                    let plans = store.flight_plans().await.unwrap_or_default();
                    let hub2 = hub.clone();
                    let done = tokio::task::spawn_blocking(move || {
                        let mut out = Vec::new();
                        for (flight_id, fixes) in jobs {
                            let target = targets.get(&flight_id);
                            // The flight's own plan where it has one (a stored plan parsed
                            // when it was made; one that no longer parses is not used).
                            let own = plans.get(&flight_id).and_then(|text| {
                                let mut cache = parsed.lock().unwrap_or_else(|e| e.into_inner());
                                let (seen, config) = cache.entry(flight_id).or_default();
                                if seen != text {
                                    *config = Scenario::from_str(text).ok().map(|s| c.for_plan(&s));
                                    seen.clone_from(text);
                                }
                                config.clone()
                            });
                            let cfg = own.as_ref().unwrap_or(&c);
                            if let Some(prediction) = compute(&fixes, ds.as_ref(), cfg, target, crate::store::now_ms()) {
                                hub2.publish(&LiveMessage::Prediction { flight_id, prediction: prediction.clone() });
                                out.push((flight_id, prediction));
                            }
                        }
                        out
                    })
                    .await
                    .unwrap_or_default();
                    for (flight_id, p) in done {
                        report_reach(&store, &hub, &watch, flight_id, &p).await;
                    }
                }));
            }
        }
    }
}

/// Records and publishes a change of the target's reachability as an event.
async fn report_reach(
    store: &Store,
    hub: &Hub,
    watch: &std::sync::Mutex<HashMap<i64, bool>>,
    flight_id: i64,
    p: &LivePrediction,
) {
    let Some(reachable) = p.target_reachable else {
        return;
    };
    let was_out = watch
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(flight_id, !reachable)
        .unwrap_or(false);
    let (kind, message) = match (reachable, was_out, &p.best_landing) {
        (false, false, Some(b)) => (
            "target_unreachable",
            format!(
                "the target is outside the region the parafoil can still reach; best landing left {:.5}, {:.5}",
                b.lat_deg, b.lon_deg
            ),
        ),
        (false, false, None) => (
            "target_unreachable",
            "the target is outside the region the parafoil can still reach".to_string(),
        ),
        (true, true, _) => (
            "target_reachable",
            "the target is inside the reachable region again".to_string(),
        ),
        _ => return,
    };
    if let Ok(event) = store
        .add_event(flight_id, crate::store::now_ms(), kind, &message)
        .await
    {
        hub.publish(&LiveMessage::Event { event });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flights_plan_overrides_the_settings_it_speaks_of() {
        let example = include_str!("../../planner/scenarios/example.toml");
        let server = LivePlanConfig {
            descent_rate_mps: Some(4.0),
            ..LivePlanConfig::default()
        };
        // The example: 28 km burst, a packed fall to a parafoil, a target at 1,500 m.
        let s = Scenario::from_str(example).unwrap();
        let c = server.for_plan(&s);
        assert_eq!(c.burst_alt_m, 28_000.0);
        assert_eq!((c.descent_rate_mps, c.free_fall), (None, s.free_fall));
        assert_eq!(c.ground_alt_m, Some(1500.0));
        assert_eq!(c.canopy, s.canopy().unwrap());
        assert_eq!(c.min_interval, server.min_interval);
        // Under a parachute, cut down at 20 km: the plan's rate and the cut-down altitude.
        let chute = "[launch]\nlat_deg = 39.6\nlon_deg = -104.0\nalt_m = 1600.0\n\
            [ascent]\nrate_mps = 5.0\nburst_alt_m = 28000.0\ncut_alt_m = 20000.0\n\
            [parachute]\ndescent_rate_mps = 6.0\n\
            [wind]\nsource = \"constant\"\nspeed_mps = 5.0\ndirection_deg = 270.0\n";
        let s = Scenario::from_str(chute).unwrap();
        let c = server.for_plan(&s);
        assert_eq!((c.burst_alt_m, c.descent_rate_mps), (20_000.0, Some(6.0)));
    }

    /// A balloon rising at 5 m/s in a 10 m/s westerly, then falling under a 5 m/s (sea level)
    /// parachute: one fix per second.
    fn flight(rise_s: usize, fall_s: usize) -> Vec<Fix> {
        let mut out = Vec::new();
        let (mut east_m, mut alt) = (0.0, 1000.0);
        for i in 0..rise_s + fall_s {
            let vz = if i < rise_s {
                5.0
            } else {
                -5.0 / homeward_planner::canopy::density_speed_factor(alt).recip()
            };
            out.push(Fix {
                time_ms: 1_700_000_000_000 + 1000 * i as i64,
                lat_deg: 40.0,
                lon_deg: -104.0 + east_m / (111_320.0 * 40f64.to_radians().cos()),
                alt_m: Some(alt),
                course_deg: None,
                speed_mps: None,
            });
            east_m += 10.0;
            alt += vz;
        }
        out
    }

    #[test]
    fn during_ascent_it_predicts_burst_downwind_and_a_release_now_landing() {
        let cfg = LivePlanConfig {
            burst_alt_m: 10_000.0,
            ..Default::default()
        };
        let p = compute(&flight(600, 0), None, &cfg, None, 0).unwrap();
        let burst = p.burst.unwrap();
        assert!((burst.alt_m.unwrap() - 10_000.0).abs() < 1.0);
        // 6000 m more at 5 m/s in a 10 m/s westerly (measured winds, held above): 12 km east.
        let east_km = (burst.lon_deg + 104.0) * 111.32 * 40f64.to_radians().cos();
        assert!(
            (east_km - (6.0 + 12.0)).abs() < 0.5,
            "burst {east_km:.2} km east"
        );
        assert!(p.landing_if_released_now.is_some() && p.sea_level_descent_rate_mps.is_none());
        assert!(!p.measured_winds.is_empty());
        assert!(p
            .measured_winds
            .iter()
            .all(|(_, e, n)| (e - 10.0).abs() < 0.2 && n.abs() < 0.2));
    }

    #[test]
    fn a_payload_without_a_canopy_falls_by_its_drag_until_the_fall_is_seen() {
        let cfg: LivePlanConfig =
            toml::from_str("[free_fall]\nmass_kg = 2.0\ndrag_coefficient = 0.8\narea_m2 = 0.05")
                .unwrap();
        let drag = Drag {
            mass_kg: 2.0,
            drag_coefficient: 0.8,
            area_m2: 0.05,
        };
        let a = cfg.assumptions();
        assert!((a.descent.law.sea_level_rate_mps - drag.fall_rate_mps(0.0)).abs() < 1e-12);
        // A given parachute rate wins over the drag.
        let cfg = LivePlanConfig {
            descent_rate_mps: Some(5.0),
            ..cfg
        };
        assert_eq!(cfg.assumptions().descent.law.sea_level_rate_mps, 5.0);
    }

    #[test]
    fn during_descent_it_reports_the_sea_level_rate_and_the_reachable_region() {
        let p = compute(&flight(600, 200), None, &LivePlanConfig::default(), None, 0).unwrap();
        let rate = p.sea_level_descent_rate_mps.unwrap();
        assert!((rate - 5.0).abs() < 0.1, "sea-level rate {rate}");
        assert!(p.burst.is_none() && p.landing.is_some());
        let region = p.reachable_region.unwrap();
        assert_eq!(region["features"][0]["geometry"]["type"], "Polygon");
        assert_eq!(p.target_reachable, None, "no target, nothing to watch");
    }

    #[test]
    fn a_target_downwind_is_reachable_and_one_far_upwind_is_not_with_the_nearest_landing_left() {
        let fixes = flight(600, 200);
        let cfg = LivePlanConfig::default();
        let p = compute(&fixes, None, &cfg, None, 0).unwrap();
        let landing = p.landing.unwrap();
        // Where it would land anyway is inside what it can reach.
        let near = Waypoint {
            lat_deg: landing.lat_deg,
            lon_deg: landing.lon_deg,
            alt_m: 1000.0,
        };
        let p = compute(&fixes, None, &cfg, Some(&near), 0).unwrap();
        assert_eq!(p.target_reachable, Some(true));
        assert!(p.best_landing.is_none());
        // 60 km west, into a 10 m/s wind, from a few km up: out of reach.
        let far = Waypoint {
            lon_deg: landing.lon_deg - 60.0 / (111.32 * 40f64.to_radians().cos()),
            ..near
        };
        let p = compute(&fixes, None, &cfg, Some(&far), 0).unwrap();
        assert_eq!(p.target_reachable, Some(false));
        let best = p.best_landing.unwrap();
        // The best landing left lies between the target and the predicted landing, on the
        // region's edge: west of the landing, east of the target.
        assert!(best.lon_deg < landing.lon_deg && best.lon_deg > far.lon_deg);
        let d = |lat: f64, lon: f64| {
            homeward_planner::geo::ground_distance_m(lat, lon, far.lat_deg, far.lon_deg)
        };
        assert!(d(best.lat_deg, best.lon_deg) < d(landing.lat_deg, landing.lon_deg));
    }
}
