//! The flight store: one SQLite file (WAL) behind sqlx. The schema lives only in
//! `migrations/`, applied at open; queries are checked at compile time (`.sqlx/`).

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use anyhow::Context;
use homeward_wire::{Fix, Flight};
use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions, SqliteSynchronous};
use sqlx::SqlitePool;

/// A flight whose last record is younger than this is resumed after a restart
/// instead of starting a new one.
pub const RESUME_WINDOW_MS: i64 = 30 * 60 * 1000;

/// One raw record as it came off a link, with the fixes decoded from it.
#[derive(Debug, Clone)]
pub struct Ingested {
    pub received_at_ms: i64,
    pub data: Vec<u8>,
    pub fixes: Vec<Fix>,
}

#[derive(Clone)]
pub struct Store {
    pool: SqlitePool,
}

impl Store {
    /// Opens (creating if needed) `homeward.sqlite` in `data_dir` and applies migrations.
    pub async fn open(data_dir: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(data_dir)
            .with_context(|| format!("cannot create data folder {}", data_dir.display()))?;
        let path = data_dir.join("homeward.sqlite");
        Self::open_file(&path).await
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

    /// The flight that new data belongs to: the most recent one if it received data within
    /// [`RESUME_WINDOW_MS`] (a restart mid-flight), otherwise a new one.
    pub async fn resume_or_create_flight(&self, now_ms: i64) -> anyhow::Result<i64> {
        let last = sqlx::query!(
            r#"SELECT f.id AS "id!", MAX(r.received_at_ms) AS "last_ms: i64"
               FROM flights f LEFT JOIN raw_records r ON r.flight_id = f.id
               GROUP BY f.id ORDER BY f.id DESC LIMIT 1"#
        )
        .fetch_optional(&self.pool)
        .await?;
        if let Some(row) = last {
            if row.last_ms.is_some_and(|t| now_ms - t < RESUME_WINDOW_MS) {
                return Ok(row.id);
            }
        }
        self.create_flight(&default_flight_name(now_ms), now_ms)
            .await
    }

    pub async fn create_flight(&self, name: &str, now_ms: i64) -> anyhow::Result<i64> {
        let id = sqlx::query!(
            "INSERT INTO flights (name, created_at_ms) VALUES (?, ?)",
            name,
            now_ms
        )
        .execute(&self.pool)
        .await?
        .last_insert_rowid();
        Ok(id)
    }

    /// Stores a batch of raw records and their fixes in one transaction: either all of
    /// the batch is on disk when this returns, or none of it.
    pub async fn ingest(
        &self,
        flight_id: i64,
        link: &str,
        batch: &[Ingested],
    ) -> anyhow::Result<()> {
        let mut tx = self.pool.begin().await?;
        for rec in batch {
            let raw_id = sqlx::query!(
                "INSERT INTO raw_records (flight_id, link, received_at_ms, data) VALUES (?, ?, ?, ?)",
                flight_id,
                link,
                rec.received_at_ms,
                rec.data
            )
            .execute(&mut *tx)
            .await?
            .last_insert_rowid();
            for fix in &rec.fixes {
                sqlx::query!(
                    "INSERT INTO fixes (flight_id, raw_id, source, time_ms, lat_deg, lon_deg, alt_m, course_deg, speed_mps)
                     VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    flight_id,
                    raw_id,
                    link,
                    fix.time_ms,
                    fix.lat_deg,
                    fix.lon_deg,
                    fix.alt_m,
                    fix.course_deg,
                    fix.speed_mps
                )
                .execute(&mut *tx)
                .await?;
            }
        }
        tx.commit().await?;
        Ok(())
    }

    pub async fn flights(&self) -> anyhow::Result<Vec<Flight>> {
        let rows = sqlx::query!(
            r#"SELECT f.id AS "id!", f.name, f.created_at_ms,
                      (SELECT COUNT(*) FROM fixes x WHERE x.flight_id = f.id) AS "fix_count!: i64"
               FROM flights f ORDER BY f.id"#
        )
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .into_iter()
            .map(|r| Flight {
                id: r.id,
                name: r.name,
                created_at_ms: r.created_at_ms,
                fix_count: r.fix_count,
            })
            .collect())
    }

    pub async fn flight_exists(&self, flight_id: i64) -> anyhow::Result<bool> {
        Ok(
            sqlx::query!("SELECT id FROM flights WHERE id = ?", flight_id)
                .fetch_optional(&self.pool)
                .await?
                .is_some(),
        )
    }

    /// The fixes of one flight from one source, in time order.
    pub async fn track(&self, flight_id: i64, source: &str) -> anyhow::Result<Vec<Fix>> {
        let rows = sqlx::query!(
            "SELECT time_ms, lat_deg, lon_deg, alt_m, course_deg, speed_mps FROM fixes
             WHERE flight_id = ? AND source = ? ORDER BY time_ms, id",
            flight_id,
            source
        )
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .into_iter()
            .map(|r| Fix {
                time_ms: r.time_ms,
                lat_deg: r.lat_deg,
                lon_deg: r.lon_deg,
                alt_m: r.alt_m,
                course_deg: r.course_deg,
                speed_mps: r.speed_mps,
            })
            .collect())
    }

    /// Number of raw records stored for a flight and link.
    pub async fn raw_count(&self, flight_id: i64, link: &str) -> anyhow::Result<i64> {
        Ok(sqlx::query_scalar!(
            r#"SELECT COUNT(*) AS "n!: i64" FROM raw_records WHERE flight_id = ? AND link = ?"#,
            flight_id,
            link
        )
        .fetch_one(&self.pool)
        .await?)
    }
}

fn default_flight_name(now_ms: i64) -> String {
    let t = chrono::DateTime::from_timestamp_millis(now_ms).unwrap_or_default();
    format!("Flight {}", t.format("%Y-%m-%d %H:%M UTC"))
}

/// Wall-clock now in Unix ms.
pub fn now_ms() -> i64 {
    chrono::Utc::now().timestamp_millis()
}
