//! Starting the ground station: store, token, links, live hub, HTTP server.

use anyhow::Context;
use homeward_wire::ConsoleConfig;
use tracing::info;

use crate::api::state::{Autopilot, Tiles, Wind};
use crate::api::{self, AppState};
use crate::auth::Token;
use crate::config::ServeConfig;
use crate::decode::codec::link;
use crate::demo;
use crate::links::autopilot::Uplink;
use crate::links::health::Health;
use crate::links::runner::{self, LinkContext};
use crate::links::serial::{SerialSpec, DEFAULT_BAUD};
use crate::links::sources::{LinkPlan, TrackerSpec};
use crate::links::transport::Transport;
use crate::links::CurrentFlight;
use crate::live::Hub;
use crate::store::{MbTiles, Store};

/// Serves until Ctrl-C. `allowed_hosts`: host names besides IP literals and `localhost` that
/// requests may name (see [`crate::api::AllowedHosts`]).
pub async fn serve(cfg: ServeConfig, allowed_hosts: Vec<String>) -> anyhow::Result<()> {
    let store = Store::open(&cfg.data_dir).await?;
    let (token, created) = Token::load_or_create(&cfg.data_dir)?;
    if created {
        // Printed once, at first start; afterwards it is in the data folder.
        println!(
            "homeward: new access token {} (stored in {})",
            token.value(),
            cfg.data_dir.join(crate::auth::TOKEN_FILE).display()
        );
    }
    let (signer, created) = crate::signing::Signer::load_or_create(&cfg.data_dir)?;
    if created {
        println!(
            "homeward: new MAVLink signing key in {}: set it into the autopilot at the bench",
            cfg.data_dir.join(crate::signing::KEY_FILE).display()
        );
    }
    let wind = load_forecast(&cfg)?;
    let tiles_configured = cfg.mbtiles.is_some();
    let tiles = match &cfg.mbtiles {
        Some(path) => Some(MbTiles::open(path).await?),
        None => None,
    };
    let hub = Hub::new();
    let ctx = LinkContext {
        store: store.clone(),
        hub: hub.clone(),
        health: Health::default(),
        flight: CurrentFlight::default(),
        latest_status: Default::default(),
        data_dir: cfg.data_dir.clone(),
    };

    // With no source at all, the demo flight provides both links through pseudo-terminals.
    let nothing_given = cfg.trackers.is_empty()
        && cfg.aprs_is.is_none()
        && cfg.chase.is_none()
        && cfg.autopilot.is_none();
    let (trackers, autopilot_spec) = if nothing_given {
        let links = demo::start(cfg.demo_speed, cfg.demo_pad_s, signer.key())?;
        info!(tracker = %links.tracker.display(), autopilot = %links.autopilot.display(), speed = cfg.demo_speed,
            "no device given: demo flight (simulated vehicle running the firmware) on pseudo-terminals");
        (
            vec![TrackerSpec::Nmea(SerialSpec {
                path: links.tracker,
                baud: DEFAULT_BAUD,
            })],
            Some(SerialSpec {
                path: links.autopilot,
                baud: 57_600,
            }),
        )
    } else {
        (cfg.trackers.clone(), cfg.autopilot.clone())
    };
    let mut plans: Vec<LinkPlan> = trackers.iter().map(|t| t.plan(&cfg.decode)).collect();
    plans.extend(
        cfg.aprs_is
            .iter()
            .map(|a| a.plan(&cfg.callsigns, &cfg.decode)),
    );
    plans.extend(cfg.chase.iter().map(|c| c.plan(&cfg.decode)));
    let mut names = std::collections::BTreeSet::new();
    for p in &plans {
        anyhow::ensure!(
            names.insert(p.link),
            "two sources of the same kind ({}): one of each kind at a time",
            p.link
        );
    }
    for p in plans {
        tokio::spawn(runner::run(p.link, p.transport, p.codec, ctx.clone(), None));
    }
    let uplink = match autopilot_spec {
        Some(spec) => {
            let (uplink, rx) = Uplink::new();
            let codec = uplink.codec();
            tokio::spawn(runner::run(
                link::AUTOPILOT,
                Transport::Serial(spec),
                codec,
                ctx.clone(),
                Some(rx),
            ));
            Some(uplink)
        }
        None => None,
    };

    // Live planning follows the primary source (the tracker, or the first payload callsign).
    // Leaked once at start: the process serves one configuration for its lifetime.
    let primary: &'static str = Box::leak(cfg.primary.to_string().into_boxed_str());
    tokio::spawn(crate::live_planning::run(
        hub.clone(),
        store.clone(),
        wind.0.clone(),
        cfg.live_planning.clone(),
        primary,
    ));

    let console = crate::console::Console::new(cfg.static_dir.clone());
    let missing = console.missing();
    if !missing.is_empty() {
        tracing::warn!(console = %console.describe(), missing = %missing.join(", "),
            "the console is incomplete: run scripts/build-frontend.sh (and build homeward again for the embedded one)");
    }
    let state = AppState {
        store,
        jobs: crate::jobs::Jobs::new(hub.clone()),
        hub,
        health: ctx.health.clone(),
        flight: ctx.flight.clone(),
        token,
        autopilot: Autopilot {
            signer: signer.clone(),
            uplink,
            latest_status: ctx.latest_status.clone(),
            lock: Default::default(),
        },
        wind: wind.clone(),
        replays: Default::default(),
        planner: Default::default(),
        allowed_hosts: api::AllowedHosts(std::sync::Arc::new(allowed_hosts)),
        primary: api::Primary(cfg.primary.clone()),
        reads: Default::default(),
        tracks: Default::default(),
        document: Default::default(),
        tiles: Tiles(tiles),
        console: ConsoleConfig {
            tile_url: cfg.tile_url.clone(),
            offline_tiles: tiles_configured,
            tile_attribution: cfg.tile_attribution.clone(),
            forecast: None,
            default_wind: nothing_given.then(demo::forecast_offer),
            default_plan: nothing_given.then(demo::plan_offer).flatten(),
            stability_ceiling_m: None,
        },
    };
    // The console's config carries the default canopy's stability ceiling: start it now.
    tokio::task::spawn_blocking(homeward_planner::sim::stability::default_ceiling_m);
    if nothing_given {
        tokio::spawn(demo::upload_plan(
            state.clone(),
            cfg.demo_speed,
            cfg.demo_pad_s,
        ));
    }
    let app = api::router(state, &console);
    let listener = tokio::net::TcpListener::bind(cfg.bind)
        .await
        .with_context(|| format!("cannot listen on {}", cfg.bind))?;
    let addr = listener.local_addr()?;
    if !addr.ip().is_loopback() {
        tracing::warn!(%addr, "listening beyond loopback: the console is reachable from the network");
    }
    // Scripts and tests wait for this exact line.
    println!("homeward: console at http://{addr}/");
    info!(%addr, data = %cfg.data_dir.display(), "serving");
    axum::serve(api::parse_errors::JsonParseErrors(listener), app)
        .with_graceful_shutdown(async {
            let _ = tokio::signal::ctrl_c().await;
        })
        .await?;
    Ok(())
}

/// `--wind FILE` as given; otherwise the newest complete fetched run in the data folder
/// (`homeward wind fetch`), watched so that a newer run replaces it without a restart.
fn load_forecast(cfg: &ServeConfig) -> anyhow::Result<Wind> {
    if let Some(path) = &cfg.wind {
        let ds = crate::wind::Dataset::load(path)?;
        info!(dataset = %ds.run_iso(), path = %path.display(), "wind dataset loaded");
        return Ok(Wind(crate::forecast::SharedForecast::new(Some(ds))));
    }
    let wind_dir = cfg.data_dir.join(crate::forecast::WIND_DIR);
    let (found, errors) = crate::forecast::newest(&wind_dir);
    for e in &errors {
        tracing::error!(error = %e, "a fetched forecast does not load");
    }
    let loaded = found.as_ref().map(|(dir, _)| dir.clone());
    if let Some((dir, ds)) = &found {
        info!(dataset = %ds.run_iso(), path = %dir.display(), "fetched forecast loaded");
    }
    let shared = crate::forecast::SharedForecast::new(found.map(|(_, ds)| ds));
    tokio::spawn(crate::forecast::watch(wind_dir, shared.clone(), loaded));
    Ok(Wind(shared))
}
