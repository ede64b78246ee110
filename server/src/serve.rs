//! Starting the ground station: store, links, live hub, HTTP server.

use std::net::SocketAddr;
use std::path::PathBuf;

use anyhow::Context;
use tracing::info;

use crate::api::{self, AppState};
use crate::links::serial::{SerialSpec, DEFAULT_BAUD};
use crate::live::Hub;
use crate::store::Store;
use crate::{demo, links};

pub struct ServeConfig {
    pub tracker: Option<SerialSpec>,
    pub data_dir: PathBuf,
    pub bind: SocketAddr,
    pub static_dir: PathBuf,
}

pub async fn serve(cfg: ServeConfig) -> anyhow::Result<()> {
    let store = Store::open(&cfg.data_dir).await?;
    let hub = Hub::new();
    let tracker = match cfg.tracker {
        Some(spec) => spec,
        None => {
            let path = demo::start()?;
            info!(device = %path.display(), "no tracker given: demo flight on a pseudo-terminal");
            SerialSpec {
                path,
                baud: DEFAULT_BAUD,
            }
        }
    };
    tokio::spawn(links::tracker::run(tracker, store.clone(), hub.clone()));

    if !cfg.static_dir.join("index.html").exists() {
        tracing::warn!(dir = %cfg.static_dir.display(), "console not built here (no index.html): run scripts/run.sh");
    }
    let app = api::router(AppState { store, hub }, &cfg.static_dir);
    let listener = tokio::net::TcpListener::bind(cfg.bind)
        .await
        .with_context(|| format!("cannot listen on {}", cfg.bind))?;
    let addr = listener.local_addr()?;
    // Scripts and tests wait for this exact line.
    println!("homeward: console at http://{addr}/");
    info!(%addr, data = %cfg.data_dir.display(), "serving");
    axum::serve(listener, app)
        .with_graceful_shutdown(async {
            let _ = tokio::signal::ctrl_c().await;
        })
        .await?;
    Ok(())
}
