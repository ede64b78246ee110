//! Offline map tiles from an MBTiles file (`--mbtiles`). MBTiles stores rows in TMS order
//! (y counted from the south), so the XYZ `y` a map asks for is flipped. The file's schema
//! belongs to the MBTiles spec, not to our migrations, so these queries are checked at run
//! time.

use std::path::Path;

use anyhow::Context;
use sqlx::sqlite::SqlitePoolOptions;
use sqlx::SqlitePool;

#[derive(Clone)]
pub struct MbTiles {
    pool: SqlitePool,
    content_type: &'static str,
}

impl MbTiles {
    /// Opens the file read-only and reads its tile format from `metadata`.
    pub async fn open(path: &Path) -> anyhow::Result<Self> {
        let options = super::read_only(path);
        let pool = SqlitePoolOptions::new()
            .max_connections(2)
            .connect_with(options)
            .await
            .with_context(|| format!("cannot open MBTiles file {}", path.display()))?;
        let format: Option<String> =
            sqlx::query_scalar("SELECT value FROM metadata WHERE name = 'format'")
                .fetch_optional(&pool)
                .await
                .with_context(|| {
                    format!(
                        "{} is not an MBTiles file (no metadata table)",
                        path.display()
                    )
                })?;
        let content_type = match format.as_deref() {
            Some("jpg" | "jpeg") => "image/jpeg",
            Some("webp") => "image/webp",
            Some("pbf") => "application/x-protobuf",
            _ => "image/png",
        };
        Ok(Self { pool, content_type })
    }

    /// The media type of every tile in the file.
    pub fn content_type(&self) -> &'static str {
        self.content_type
    }

    /// The tile at XYZ coordinates, if the file has it.
    pub async fn tile(&self, z: u32, x: u32, y: u32) -> anyhow::Result<Option<Vec<u8>>> {
        if z > 30 || x >= (1 << z) || y >= (1 << z) {
            return Ok(None);
        }
        let tms_y = (1u32 << z) - 1 - y;
        Ok(sqlx::query_scalar(
            "SELECT tile_data FROM tiles WHERE zoom_level = ? AND tile_column = ? AND tile_row = ?",
        )
        .bind(z)
        .bind(x)
        .bind(tms_y)
        .fetch_optional(&self.pool)
        .await?)
    }
}
