//! What `homeward doctor` reports of a store file, read without changing it: whether SQLite
//! finds it sound, how many flights it holds, and how its schema compares with this binary's.

use std::collections::BTreeSet;
use std::path::Path;

use anyhow::Context;
use sqlx::Connection;

use super::MIGRATOR;

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StoreReport {
    /// `PRAGMA quick_check` answered "ok".
    pub integrity_ok: bool,
    pub flights: i64,
    /// Schema changes this binary applies at its next start.
    pub pending_migrations: usize,
    /// Schema changes in the file that this binary does not know: a newer release wrote it.
    pub unknown_migrations: usize,
}

/// Opens `path` read-only and reports on it.
pub async fn inspect(path: &Path) -> anyhow::Result<StoreReport> {
    let mut conn = super::connect_read_only(path).await?;
    let check: String = sqlx::query_scalar("PRAGMA quick_check")
        .fetch_one(&mut conn)
        .await
        .context("not an SQLite database")?;
    let applied: BTreeSet<i64> =
        sqlx::query_scalar("SELECT version FROM _sqlx_migrations WHERE success")
            .fetch_all(&mut conn)
            .await
            .map(|v| v.into_iter().collect())
            .unwrap_or_default();
    let known: BTreeSet<i64> = MIGRATOR.iter().map(|m| m.version).collect();
    let flights: i64 = if applied.is_empty() {
        0
    } else {
        sqlx::query_scalar("SELECT COUNT(*) FROM flights")
            .fetch_one(&mut conn)
            .await?
    };
    conn.close().await?;
    Ok(StoreReport {
        integrity_ok: check == "ok",
        flights,
        pending_migrations: known.difference(&applied).count(),
        unknown_migrations: applied.difference(&known).count(),
    })
}
