//! The flight store: one SQLite file (WAL) behind sqlx. The schema lives only in
//! `migrations/`, applied at open; queries are checked at compile time (`.sqlx/`).
//! This module tree is the only place with SQL.

mod backup;
mod events;
mod flights;
mod ingest;
mod inspect;
mod missions;
mod plans;
mod sources;
mod tiles;

use std::path::Path;
use std::time::Duration;

use anyhow::Context;
use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions, SqliteSynchronous};
use sqlx::{ConnectOptions, SqliteConnection, SqlitePool};

pub use backup::{backup, BackupSummary};
pub use flights::{FlightPatch, NewFlight, TrackQuery, TrackVersion};
pub use ingest::Stored;
pub use inspect::{inspect, StoreReport};
pub use tiles::MbTiles;

/// A flight whose last record is younger than this is resumed after a restart
/// instead of starting a new one.
pub const RESUME_WINDOW_MS: i64 = 30 * 60 * 1000;

/// File name of the store inside the data folder.
pub const DB_FILE: &str = "homeward.sqlite";

/// The schema's history, `migrations/` compiled in: applied at open, compared by `doctor`.
pub static MIGRATOR: sqlx::migrate::Migrator = sqlx::migrate!("../migrations");

/// Read connections: concurrent track reads and exports share these, never the writer.
pub const READERS: u32 = 4;

/// Longest wait for a read connection; past it a read fails as [`sqlx::Error::PoolTimedOut`],
/// which the API answers 503 (try again), not 500.
pub const READ_WAIT: Duration = Duration::from_secs(10);

/// Rows a reader's SQLite thread may run ahead of the task taking them. sqlx hands each row
/// across threads; at its default of 50 the hand-offs cost more than the query (a 7,500-fix
/// track: 24 ms of CPU, 9 ms with room for the whole track). Bounded so that a query read
/// as a stream holds this many rows at most: exports read in chunks of as many.
pub const READ_ROW_BUFFER: usize = 2048;

/// The store's connections: one writer that ingest and every other write queue on (SQLite
/// has one writer at a time anyway), a pool of readers, so that many readers never make a
/// link wait for a connection (issue 16 item 4), and one connection for exports, which take
/// turns on it a chunk at a time, so that downloads (however many, however slow) never hold
/// a reader.
#[derive(Clone)]
pub struct Store {
    writer: SqlitePool,
    readers: SqlitePool,
    exports: SqlitePool,
}

/// Options for the SQLite file at `path`, named as a path, not a URL: a `?` or `#` in a
/// folder name stays part of the name.
fn file_options(path: &Path) -> SqliteConnectOptions {
    SqliteConnectOptions::new().filename(path)
}

/// One read-only connection to an SQLite file (backup and its check, inspect, MBTiles):
/// reading never needs the store's writer, and never creates or changes the file.
fn read_only(path: &Path) -> SqliteConnectOptions {
    file_options(path).read_only(true)
}

/// Opens one read-only connection to the SQLite file at `path`.
async fn connect_read_only(path: &Path) -> anyhow::Result<SqliteConnection> {
    read_only(path)
        .connect()
        .await
        .with_context(|| format!("cannot open {}", path.display()))
}

impl Store {
    /// Opens (creating if needed) the store in `data_dir` and applies migrations.
    pub async fn open(data_dir: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(data_dir)
            .with_context(|| format!("cannot create data folder {}", data_dir.display()))?;
        Self::open_file(&data_dir.join(DB_FILE)).await
    }

    /// Opens the store file, applies migrations and checks that it can be written: a store
    /// that cannot keep what arrives is refused at start, not discovered at the first fix.
    pub async fn open_file(path: &Path) -> anyhow::Result<Self> {
        let options = file_options(path)
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            // NORMAL in WAL mode: a committed transaction survives a process crash (kill -9);
            // only a power cut can lose the last commits.
            .synchronous(SqliteSynchronous::Normal)
            .foreign_keys(true)
            .busy_timeout(Duration::from_secs(5));
        let writer = SqlitePoolOptions::new()
            .max_connections(1)
            .connect_with(options.clone())
            .await
            .with_context(|| format!("cannot open flight store {}", path.display()))?;
        MIGRATOR.run(&writer).await.map_err(|e| match e {
            sqlx::migrate::MigrateError::VersionMissing(v) => anyhow::anyhow!(
                "{} was written by a newer homeward (its schema change {v} is unknown to this \
                 release): run that release, or restore a backup made by this one",
                path.display()
            ),
            e => anyhow::Error::new(e)
                .context(format!("cannot apply migrations to {}", path.display())),
        })?;
        check_writable(&writer)
            .await
            .with_context(|| format!("the flight store {} cannot be written", path.display()))?;
        let read = options
            .create_if_missing(false)
            .read_only(true)
            .row_buffer_size(READ_ROW_BUFFER);
        let readers = |n| {
            SqlitePoolOptions::new()
                .max_connections(n)
                .acquire_timeout(READ_WAIT)
                .connect_with(read.clone())
        };
        let cannot_read = || format!("cannot open flight store {} for reading", path.display());
        Ok(Self {
            writer,
            readers: readers(READERS).await.with_context(cannot_read)?,
            exports: readers(1).await.with_context(cannot_read)?,
        })
    }
}

/// Writes the database header (its user version, to the value it has): fails on a
/// read-only file, folder or file system.
async fn check_writable(writer: &SqlitePool) -> anyhow::Result<()> {
    let version: i64 = sqlx::query_scalar("PRAGMA user_version")
        .fetch_one(writer)
        .await?;
    // A number read from the file itself, not input: safe to put into the statement.
    sqlx::query(sqlx::AssertSqlSafe(format!(
        "PRAGMA user_version = {version}"
    )))
    .execute(writer)
    .await?;
    Ok(())
}

/// Wall-clock now in Unix ms.
pub fn now_ms() -> i64 {
    chrono::Utc::now().timestamp_millis()
}
