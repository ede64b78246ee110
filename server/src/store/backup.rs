//! `homeward backup`: a consistent copy of the store taken while the server keeps writing.
//! SQLite's `VACUUM INTO` reads one snapshot of the WAL database through a read-only
//! connection, so ingest is never blocked and the copy is compact and self-contained.

use std::path::Path;

use anyhow::Context;
use serde::Serialize;
use sqlx::Connection;

#[derive(Debug, Clone, Serialize)]
pub struct BackupSummary {
    pub flights: i64,
    pub raw_records: i64,
    pub bytes: u64,
}

/// Copies the store at `src` to the new file `dest` (refused if it exists) and checks the copy.
pub async fn backup(src: &Path, dest: &Path) -> anyhow::Result<BackupSummary> {
    anyhow::ensure!(src.is_file(), "no flight store at {}", src.display());
    anyhow::ensure!(
        !dest.exists(),
        "{} already exists: a backup never overwrites a file",
        dest.display()
    );
    let dest_text = dest
        .to_str()
        .with_context(|| format!("{} is not valid UTF-8", dest.display()))?;
    let mut conn = super::connect_read_only(src)
        .await
        .context("cannot open the flight store")?;
    sqlx::query("VACUUM INTO ?")
        .bind(dest_text)
        .execute(&mut conn)
        .await
        .with_context(|| format!("cannot write the backup {}", dest.display()))?;
    conn.close().await?;

    let mut copy = super::connect_read_only(dest).await?;
    let check: String = sqlx::query_scalar("PRAGMA integrity_check")
        .fetch_one(&mut copy)
        .await?;
    anyhow::ensure!(
        check == "ok",
        "the backup {} fails SQLite's integrity check: {check}",
        dest.display()
    );
    let flights: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM flights")
        .fetch_one(&mut copy)
        .await?;
    let raw_records: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM raw_records")
        .fetch_one(&mut copy)
        .await?;
    copy.close().await?;
    Ok(BackupSummary {
        flights,
        raw_records,
        bytes: std::fs::metadata(dest)?.len(),
    })
}
