//! The flight store: one SQLite file (WAL) behind sqlx. The schema lives only in
//! `migrations/`, applied at open; queries are checked at compile time (`.sqlx/`).
//! This module tree is the only place with SQL.

mod events;
mod flights;
mod ingest;
mod missions;
mod plans;

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use anyhow::Context;
use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions, SqliteSynchronous};
use sqlx::SqlitePool;

pub use flights::{FlightPatch, NewFlight, TrackQuery};
pub use ingest::{Ingested, Observation, StatusSample, Stored};

/// A flight whose last record is younger than this is resumed after a restart
/// instead of starting a new one.
pub const RESUME_WINDOW_MS: i64 = 30 * 60 * 1000;

/// File name of the store inside the data folder.
pub const DB_FILE: &str = "homeward.sqlite";

#[derive(Clone)]
pub struct Store {
    pool: SqlitePool,
}

impl Store {
    /// Opens (creating if needed) the store in `data_dir` and applies migrations.
    pub async fn open(data_dir: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(data_dir)
            .with_context(|| format!("cannot create data folder {}", data_dir.display()))?;
        Self::open_file(&data_dir.join(DB_FILE)).await
    }

    pub async fn open_file(path: &Path) -> anyhow::Result<Self> {
        let options = SqliteConnectOptions::from_str(&format!("sqlite://{}", path.display()))?
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            // NORMAL in WAL mode: a committed transaction survives a process crash (kill -9);
            // only a power cut can lose the last commits.
            .synchronous(SqliteSynchronous::Normal)
            .foreign_keys(true)
            .busy_timeout(Duration::from_secs(5));
        let pool = SqlitePoolOptions::new()
            .max_connections(4)
            .connect_with(options)
            .await
            .with_context(|| format!("cannot open flight store {}", path.display()))?;
        sqlx::migrate!("../migrations")
            .run(&pool)
            .await
            .context("cannot apply migrations")?;
        Ok(Self { pool })
    }
}

/// Wall-clock now in Unix ms.
pub fn now_ms() -> i64 {
    chrono::Utc::now().timestamp_millis()
}
