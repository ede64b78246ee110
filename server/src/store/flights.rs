//! Flights and their tracks.

use homeward_wire::{Fix, Flight};
use serde::Deserialize;

use super::{Store, RESUME_WINDOW_MS};

/// Body of `POST /api/flights`.
#[derive(Debug, Clone, Deserialize)]
pub struct NewFlight {
    pub name: String,
    pub launch_lat_deg: Option<f64>,
    pub launch_lon_deg: Option<f64>,
}

/// Body of `PATCH /api/flights/{id}`: fields given are changed.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct FlightPatch {
    pub name: Option<String>,
    pub launch_lat_deg: Option<f64>,
    pub launch_lon_deg: Option<f64>,
}

/// Which fixes of a flight to return.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct TrackQuery {
    /// Link the fixes came from: `tracker` (default) or `autopilot`.
    pub source: Option<String>,
    pub from_ms: Option<i64>,
    pub to_ms: Option<i64>,
    /// Thin the track to at most this many points (first and last kept).
    pub max_points: Option<usize>,
}

impl Store {
    /// The flight that new data belongs to: the most recent one if it received data within
    /// [`RESUME_WINDOW_MS`] (a restart mid-flight), otherwise a new one.
    pub async fn resume_or_create_flight(&self, now_ms: i64) -> anyhow::Result<i64> {
        let last = sqlx::query!(
            r#"SELECT f.id AS "id!", MAX(r.received_at_ms) AS "last_ms: i64", f.created_at_ms AS "created_at_ms!"
               FROM flights f LEFT JOIN raw_records r ON r.flight_id = f.id
               WHERE f.deleted = 0
               GROUP BY f.id ORDER BY f.id DESC LIMIT 1"#
        )
        .fetch_optional(&self.pool)
        .await?;
        if let Some(row) = last {
            let last_ms = row.last_ms.unwrap_or(row.created_at_ms);
            if now_ms - last_ms < RESUME_WINDOW_MS {
                return Ok(row.id);
            }
        }
        self.create_flight(
            &NewFlight {
                name: default_flight_name(now_ms),
                launch_lat_deg: None,
                launch_lon_deg: None,
            },
            now_ms,
        )
        .await
    }

    pub async fn create_flight(&self, f: &NewFlight, now_ms: i64) -> anyhow::Result<i64> {
        let id = sqlx::query!(
            "INSERT INTO flights (name, created_at_ms, launch_lat_deg, launch_lon_deg) VALUES (?, ?, ?, ?)",
            f.name,
            now_ms,
            f.launch_lat_deg,
            f.launch_lon_deg
        )
        .execute(&self.pool)
        .await?
        .last_insert_rowid();
        Ok(id)
    }

    /// Applies a patch; `false` when there is no such flight.
    pub async fn update_flight(&self, id: i64, p: &FlightPatch) -> anyhow::Result<bool> {
        let n = sqlx::query!(
            "UPDATE flights SET name = COALESCE(?, name), launch_lat_deg = COALESCE(?, launch_lat_deg),
                    launch_lon_deg = COALESCE(?, launch_lon_deg)
             WHERE id = ? AND deleted = 0",
            p.name,
            p.launch_lat_deg,
            p.launch_lon_deg,
            id
        )
        .execute(&self.pool)
        .await?
        .rows_affected();
        Ok(n == 1)
    }

    /// Hides a flight from lists. Its records stay in the file: nothing recorded is ever erased.
    pub async fn delete_flight(&self, id: i64) -> anyhow::Result<bool> {
        let n = sqlx::query!(
            "UPDATE flights SET deleted = 1 WHERE id = ? AND deleted = 0",
            id
        )
        .execute(&self.pool)
        .await?
        .rows_affected();
        Ok(n == 1)
    }

    pub async fn flights(&self) -> anyhow::Result<Vec<Flight>> {
        let rows = sqlx::query!(
            r#"SELECT f.id AS "id!", f.name, f.created_at_ms,
                      (SELECT COUNT(*) FROM fixes x WHERE x.flight_id = f.id) AS "fix_count!: i64",
                      (SELECT MAX(r.received_at_ms) FROM raw_records r WHERE r.flight_id = f.id) AS "last_record_ms: i64"
               FROM flights f WHERE f.deleted = 0 ORDER BY f.id"#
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
                last_record_ms: r.last_record_ms,
            })
            .collect())
    }

    pub async fn flight(&self, id: i64) -> anyhow::Result<Option<Flight>> {
        Ok(self.flights().await?.into_iter().find(|f| f.id == id))
    }

    pub async fn flight_exists(&self, flight_id: i64) -> anyhow::Result<bool> {
        Ok(sqlx::query!(
            "SELECT id FROM flights WHERE id = ? AND deleted = 0",
            flight_id
        )
        .fetch_optional(&self.pool)
        .await?
        .is_some())
    }

    /// The fixes of one flight from one source, in time order, filtered and thinned by `q`.
    pub async fn track(&self, flight_id: i64, q: &TrackQuery) -> anyhow::Result<Vec<Fix>> {
        let source = q.source.as_deref().unwrap_or("tracker");
        let from = q.from_ms.unwrap_or(i64::MIN);
        let to = q.to_ms.unwrap_or(i64::MAX);
        let fixes = sqlx::query_as!(
            Fix,
            "SELECT time_ms, lat_deg, lon_deg, alt_m, course_deg, speed_mps FROM fixes
             WHERE flight_id = ? AND source = ? AND time_ms >= ? AND time_ms <= ? ORDER BY time_ms, id",
            flight_id,
            source,
            from,
            to
        )
        .fetch_all(&self.pool)
        .await?;
        Ok(match q.max_points {
            Some(n) => decimate(fixes, n),
            None => fixes,
        })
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

    /// Raw records of a flight and link in arrival order: (received_at_ms, data).
    pub async fn raw_records(
        &self,
        flight_id: i64,
        link: &str,
    ) -> anyhow::Result<Vec<(i64, Vec<u8>)>> {
        let rows = sqlx::query!(
            "SELECT received_at_ms, data FROM raw_records WHERE flight_id = ? AND link = ? ORDER BY id",
            flight_id,
            link
        )
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .into_iter()
            .map(|r| (r.received_at_ms, r.data))
            .collect())
    }
}

/// At most `max_points` evenly spaced fixes, always keeping the first and the last.
pub fn decimate(fixes: Vec<Fix>, max_points: usize) -> Vec<Fix> {
    let n = fixes.len();
    if n <= max_points || max_points == 0 {
        return fixes;
    }
    if max_points == 1 {
        return fixes.into_iter().last().into_iter().collect();
    }
    let step = (n - 1) as f64 / (max_points - 1) as f64;
    (0..max_points)
        .map(|i| fixes[((i as f64 * step).round() as usize).min(n - 1)].clone())
        .collect()
}

fn default_flight_name(now_ms: i64) -> String {
    let t = chrono::DateTime::from_timestamp_millis(now_ms).unwrap_or_default();
    format!("Flight {}", t.format("%Y-%m-%d %H:%M UTC"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fix(i: i64) -> Fix {
        Fix {
            time_ms: i,
            lat_deg: 0.0,
            lon_deg: 0.0,
            alt_m: None,
            course_deg: None,
            speed_mps: None,
        }
    }

    #[test]
    fn decimation_keeps_the_ends_and_the_count() {
        let fixes: Vec<Fix> = (0..20_001).map(fix).collect();
        let thin = decimate(fixes.clone(), 1000);
        assert_eq!(thin.len(), 1000);
        assert_eq!(thin[0].time_ms, 0);
        assert_eq!(thin[999].time_ms, 20_000);
        assert!(thin.windows(2).all(|w| w[0].time_ms < w[1].time_ms));
        assert_eq!(decimate(fixes[..10].to_vec(), 1000).len(), 10);
    }
}
