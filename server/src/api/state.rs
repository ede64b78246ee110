//! The API's state: one [`AppState`] built at start, split by axum's `FromRef` into the
//! sub-states a handler names (`State<Store>`, `State<Jobs>`, ...), so that each handler
//! sees only what it needs.

use std::sync::Arc;

use axum::extract::FromRef;
use homeward_wire::ConsoleConfig;

use super::access::AllowedHosts;
use super::openapi::Document;
use super::read_gate::ReadGate;
use super::track_cache::TrackCache;
use crate::auth::Token;
use crate::forecast::SharedForecast;
use crate::jobs::Jobs;
use crate::links::autopilot::{LatestStatus, Uplink};
use crate::links::health::Health;
use crate::links::CurrentFlight;
use crate::live::Hub;
use crate::replay::Replays;
use crate::store::{MbTiles, Store};

/// What a mission upload needs: the uplink, its signing key and the gates in front of it.
#[derive(Clone)]
pub struct Autopilot {
    /// Signs what goes up the autopilot link (the vehicle acts only on signed commands).
    pub signer: crate::signing::Signer,
    /// `None` when no autopilot link is configured.
    pub uplink: Option<Uplink>,
    pub latest_status: LatestStatus,
    /// One mission conversation at a time on the autopilot link.
    pub lock: Arc<tokio::sync::Mutex<()>>,
}

/// The forecast (`--wind`, or the newest fetched run, swapped when a newer one lands).
#[derive(Clone, Default)]
pub struct Wind(pub SharedForecast);

/// Offline tiles (`--mbtiles`), when a file was given.
#[derive(Clone, Default)]
pub struct Tiles(pub Option<MbTiles>);

/// Planner computations (predict, plan, a Monte Carlo's planning) allowed at once: the
/// machine's cores. More wait for nothing: they are answered 503 at once.
pub const PLANNER_SLOTS: usize = 2;

/// The permits for planner computations.
#[derive(Clone)]
pub struct PlannerSlots(pub Arc<tokio::sync::Semaphore>);

impl Default for PlannerSlots {
    fn default() -> Self {
        Self(Arc::new(tokio::sync::Semaphore::new(PLANNER_SLOTS)))
    }
}

/// The source live planning follows (`--primary`, else the first callsign, else the
/// tracker): a flight's sources are cross-checked against it when the flight has it.
#[derive(Clone)]
pub struct Primary(pub homeward_wire::Source);

impl Default for Primary {
    fn default() -> Self {
        Self(homeward_wire::Source::Tracker)
    }
}

/// Everything the API holds; cheap to clone. Handlers take the parts they need.
#[derive(Clone, FromRef)]
pub struct AppState {
    pub store: Store,
    pub hub: Hub,
    pub health: Health,
    pub flight: CurrentFlight,
    pub token: Token,
    pub autopilot: Autopilot,
    pub console: ConsoleConfig,
    pub jobs: Jobs,
    pub replays: Replays,
    pub tiles: Tiles,
    pub wind: Wind,
    pub planner: PlannerSlots,
    pub allowed_hosts: AllowedHosts,
    pub primary: Primary,
    /// Turns at the store's read connections (see [`super::read_gate`]).
    pub reads: ReadGate,
    /// Track bodies shared between concurrent readers of the same track.
    pub tracks: TrackCache,
    /// Set by [`super::router`] from the routers it builds.
    pub document: Document,
}
