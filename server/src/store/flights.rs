//! Flights and their tracks.

use std::collections::HashMap;

use homeward_wire::{Fix, Flight, GeoPoint, Source, Waypoint};
use serde::Deserialize;

use super::{Store, RESUME_WINDOW_MS};

/// Body of `POST /api/flights`.
#[derive(Debug, Clone, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewFlight {
    pub name: String,
    pub launch_lat_deg: Option<f64>,
    pub launch_lon_deg: Option<f64>,
}

/// Body of `PATCH /api/flights/{id}`: fields given are changed.
#[derive(Debug, Clone, Default, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FlightPatch {
    pub name: Option<String>,
    pub launch_lat_deg: Option<f64>,
    pub launch_lon_deg: Option<f64>,
}

/// Which fixes of a flight to return.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct TrackQuery {
    /// Source of the fixes: `tracker`, `autopilot`, `chase` or a payload's name
    /// [default: tracker].
    #[param(inline)]
    pub source: Option<Source>,
    /// Earliest fix time, Unix ms.
    pub from_ms: Option<i64>,
    /// Latest fix time, Unix ms.
    pub to_ms: Option<i64>,
    /// Thin the track to at most this many points (first and last kept).
    pub max_points: Option<usize>,
}

/// What a track query selects at one moment: its number of fixes and the newest row id
/// among them. Fixes are never changed or removed, so equal versions mean equal tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrackVersion {
    pub fixes: i64,
    pub last_id: i64,
}

/// The source and time window of a track query, as bound in SQL.
fn track_range(q: &TrackQuery) -> (&str, i64, i64) {
    let source = q.source.as_ref().unwrap_or(&Source::Tracker).as_str();
    (
        source,
        q.from_ms.unwrap_or(i64::MIN),
        q.to_ms.unwrap_or(i64::MAX),
    )
}

impl Store {
    /// The flight that new data belongs to: the most recent one if it received data within
    /// [`RESUME_WINDOW_MS`] (a restart mid-flight) and has not landed, otherwise a new one.
    /// A landed flight is over: a restart on the ground (or a new demo) starts the next.
    pub async fn resume_or_create_flight(&self, now_ms: i64) -> anyhow::Result<i64> {
        let last = sqlx::query!(
            r#"SELECT f.id AS "id!", MAX(r.received_at_ms) AS "last_ms: i64", f.created_at_ms AS "created_at_ms!"
               FROM flights f LEFT JOIN raw_records r ON r.flight_id = f.id
               WHERE f.deleted = 0
               GROUP BY f.id ORDER BY f.id DESC LIMIT 1"#
        )
        .fetch_optional(&self.writer)
        .await?;
        if let Some(row) = last {
            let last_ms = row.last_ms.unwrap_or(row.created_at_ms);
            if now_ms - last_ms < RESUME_WINDOW_MS
                && !self.flight_landings().await?.contains_key(&row.id)
            {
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
        .execute(&self.writer)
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
        .execute(&self.writer)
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
        .execute(&self.writer)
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
        .fetch_all(&self.readers)
        .await?;
        let mut targets = self.flight_targets().await?;
        let mut landings = self.flight_landings().await?;
        Ok(rows
            .into_iter()
            .map(|r| {
                let target = targets.remove(&r.id);
                let landing = landings.remove(&r.id);
                let miss_m = target.zip(landing).map(|(t, l)| {
                    homeward_planner::geo::ground_distance_m(
                        l.lat_deg, l.lon_deg, t.lat_deg, t.lon_deg,
                    )
                });
                Flight {
                    id: r.id,
                    name: r.name,
                    created_at_ms: r.created_at_ms,
                    fix_count: r.fix_count,
                    last_record_ms: r.last_record_ms,
                    target,
                    landing,
                    miss_m,
                }
            })
            .collect())
    }

    /// Each flight's target: that of its last accepted upload that carried one.
    pub async fn flight_targets(&self) -> anyhow::Result<HashMap<i64, Waypoint>> {
        let rows = sqlx::query!(
            r#"SELECT m.flight_id AS "flight_id!", m.target_lat_deg AS "lat_deg!: f64",
                      m.target_lon_deg AS "lon_deg!: f64", m.target_alt_m AS "alt_m!: f64"
               FROM mission_uploads m
               WHERE m.id = (SELECT MAX(u.id) FROM mission_uploads u
                             WHERE u.flight_id = m.flight_id AND u.ok = 1 AND u.target_lat_deg IS NOT NULL)"#
        )
        .fetch_all(&self.readers)
        .await?;
        Ok(rows
            .into_iter()
            .map(|r| {
                let w = Waypoint {
                    lat_deg: r.lat_deg,
                    lon_deg: r.lon_deg,
                    alt_m: r.alt_m,
                };
                (r.flight_id, w)
            })
            .collect())
    }

    /// Each landed flight's landing: the first LANDED status of its autopilot, at the
    /// autopilot's first fix from then on (both stamped on arrival, so they share one clock;
    /// the firmware declares LANDED only after LAND_S without moving, so that fix is the
    /// landing spot), else its last fix before. Not simply the nearest in time: fixes come
    /// at the link's rate, and a demo flown faster than real time sends its last airborne
    /// fix hundreds of metres up the track nearer to the status than the next one.
    async fn flight_landings(&self) -> anyhow::Result<HashMap<i64, GeoPoint>> {
        let rows = sqlx::query!(
            r#"SELECT l.flight_id AS "flight_id!", l.landed_ms AS "landed_ms!: i64",
                      x.lat_deg AS "lat_deg!: f64", x.lon_deg AS "lon_deg!: f64", x.alt_m AS "alt_m?: f64"
               FROM (SELECT flight_id, MIN(time_ms) AS landed_ms FROM autopilot_status
                     WHERE phase = 'LANDED' GROUP BY flight_id) l
               JOIN fixes x ON x.id = (SELECT y.id FROM fixes y
                                       WHERE y.flight_id = l.flight_id AND y.source = 'autopilot'
                                       ORDER BY y.time_ms < l.landed_ms,
                                                ABS(y.time_ms - l.landed_ms), y.id LIMIT 1)"#
        )
        .fetch_all(&self.readers)
        .await?;
        Ok(rows
            .into_iter()
            .map(|r| {
                let p = GeoPoint {
                    lat_deg: r.lat_deg,
                    lon_deg: r.lon_deg,
                    alt_m: r.alt_m,
                    time_ms: Some(r.landed_ms),
                };
                (r.flight_id, p)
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
        .fetch_optional(&self.readers)
        .await?
        .is_some())
    }

    /// How many fixes `q` selects and the newest row among them: fixes are only ever added,
    /// so a read of the same query with the same version returns the same fixes.
    pub async fn track_version(
        &self,
        flight_id: i64,
        q: &TrackQuery,
    ) -> anyhow::Result<TrackVersion> {
        let (source, from, to) = track_range(q);
        let row = sqlx::query!(
            r#"SELECT COUNT(*) AS "fixes!: i64", COALESCE(MAX(id), 0) AS "last_id!: i64" FROM fixes
               WHERE flight_id = ? AND source = ? AND time_ms >= ? AND time_ms <= ?"#,
            flight_id,
            source,
            from,
            to
        )
        .fetch_one(&self.readers)
        .await?;
        Ok(TrackVersion {
            fixes: row.fixes,
            last_id: row.last_id,
        })
    }

    /// The fixes of one flight from one source, in time order, filtered and thinned by `q`.
    pub async fn track(&self, flight_id: i64, q: &TrackQuery) -> anyhow::Result<Vec<Fix>> {
        let version = self.track_version(flight_id, q).await?;
        self.track_at(flight_id, q, version).await
    }

    /// The fixes of [`Store::track`] as they were at `version` (rows added since are left
    /// out). Thinning happens in SQL, so a 20,000-point track read for 1,000 points moves
    /// 1,000 rows, not 20,000.
    pub async fn track_at(
        &self,
        flight_id: i64,
        q: &TrackQuery,
        version: TrackVersion,
    ) -> anyhow::Result<Vec<Fix>> {
        let (source, from, to) = track_range(q);
        let (n, last_id) = (version.fixes, version.last_id);
        let max_points = q
            .max_points
            .map_or(i64::MAX, |m| i64::try_from(m).unwrap_or(i64::MAX));
        if max_points >= n {
            return Ok(sqlx::query_as!(
                Fix,
                "SELECT time_ms, lat_deg, lon_deg, alt_m, course_deg, speed_mps FROM fixes
                 WHERE flight_id = ? AND source = ? AND time_ms >= ? AND time_ms <= ? AND id <= ?
                 ORDER BY time_ms, id",
                flight_id,
                source,
                from,
                to,
                last_id
            )
            .fetch_all(&self.readers)
            .await?);
        }
        // Row k (from 0) of n is kept when k·(m−1)/(n−1) reaches a new whole number: exactly
        // m rows, evenly spaced, the first and the last among them. One point is the last.
        let (m, span) = match max_points {
            1 => (1, 1),
            m => (m - 1, n - 1),
        };
        let skip_to_last = i64::from(max_points == 1) * (n - 1);
        Ok(sqlx::query_as!(
            Fix,
            r#"SELECT time_ms AS "time_ms!", lat_deg AS "lat_deg!", lon_deg AS "lon_deg!",
                      alt_m, course_deg, speed_mps
               FROM (SELECT time_ms, lat_deg, lon_deg, alt_m, course_deg, speed_mps,
                            ROW_NUMBER() OVER (ORDER BY time_ms, id) - 1 AS k
                     FROM fixes
                     WHERE flight_id = ? AND source = ? AND time_ms >= ? AND time_ms <= ? AND id <= ?)
               WHERE k >= ? AND (k * ?) % ? < ?
               ORDER BY k"#,
            flight_id,
            source,
            from,
            to,
            last_id,
            skip_to_last,
            m,
            span,
            m
        )
        .fetch_all(&self.readers)
        .await?)
    }

    /// The fixes of one flight from one source in time order, read in chunks of `chunk` as
    /// the receiver takes them: an export of any size holds one chunk in memory. Each chunk
    /// is its own short query (after the last row of the one before) on the export
    /// connection, so a slow download holds it only while its chunk is read.
    pub fn track_chunks(
        &self,
        flight_id: i64,
        source: Source,
        chunk: usize,
    ) -> tokio::sync::mpsc::Receiver<anyhow::Result<Vec<Fix>>> {
        let (tx, rx) = tokio::sync::mpsc::channel(1);
        let store = self.clone();
        tokio::spawn(async move {
            let source = source.as_str();
            let limit = i64::try_from(chunk.max(1)).unwrap_or(i64::MAX);
            // Where the last chunk ended: (time_ms, id) of its last row.
            let (mut after_ms, mut after_id) = (i64::MIN, i64::MIN);
            loop {
                let rows = sqlx::query!(
                    r#"SELECT id AS "id!", time_ms, lat_deg, lon_deg, alt_m, course_deg, speed_mps FROM fixes
                       WHERE flight_id = ? AND source = ? AND time_ms >= ? AND (time_ms > ? OR id > ?)
                       ORDER BY time_ms, id LIMIT ?"#,
                    flight_id,
                    source,
                    after_ms,
                    after_ms,
                    after_id,
                    limit
                )
                .fetch_all(&store.exports)
                .await;
                let rows = match rows {
                    Ok(rows) => rows,
                    Err(e) => {
                        let _ = tx.send(Err(e.into())).await;
                        return;
                    }
                };
                let Some(last) = rows.last() else { return };
                (after_ms, after_id) = (last.time_ms, last.id);
                let full = rows.len() as i64 == limit;
                let fixes = rows
                    .into_iter()
                    .map(|r| Fix {
                        time_ms: r.time_ms,
                        lat_deg: r.lat_deg,
                        lon_deg: r.lon_deg,
                        alt_m: r.alt_m,
                        course_deg: r.course_deg,
                        speed_mps: r.speed_mps,
                    })
                    .collect();
                // A failed send: the reader went away (the download was cancelled).
                if tx.send(Ok(fixes)).await.is_err() || !full {
                    return;
                }
            }
        });
        rx
    }

    /// When `link` last delivered a record to the flight a restart resumes (the newest, when
    /// that record is younger than [`RESUME_WINDOW_MS`]): where the gap a restart leaves began.
    pub async fn resumed_link_last_ms(
        &self,
        link: &str,
        now_ms: i64,
    ) -> anyhow::Result<Option<i64>> {
        let last = sqlx::query_scalar!(
            r#"SELECT MAX(received_at_ms) AS "last_ms: i64" FROM raw_records
               WHERE link = ? AND flight_id = (SELECT MAX(id) FROM flights WHERE deleted = 0)"#,
            link
        )
        .fetch_one(&self.readers)
        .await?;
        Ok(last.filter(|t| now_ms - t < RESUME_WINDOW_MS))
    }

    /// Number of raw records stored for a flight and link.
    pub async fn raw_count(&self, flight_id: i64, link: &str) -> anyhow::Result<i64> {
        Ok(sqlx::query_scalar!(
            r#"SELECT COUNT(*) AS "n!: i64" FROM raw_records WHERE flight_id = ? AND link = ?"#,
            flight_id,
            link
        )
        .fetch_one(&self.readers)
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
        .fetch_all(&self.readers)
        .await?;
        Ok(rows
            .into_iter()
            .map(|r| (r.received_at_ms, r.data))
            .collect())
    }
}

fn default_flight_name(now_ms: i64) -> String {
    let t = chrono::DateTime::from_timestamp_millis(now_ms).unwrap_or_default();
    format!("Flight {}", t.format("%Y-%m-%d %H:%M UTC"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decode::{Ingested, Observation};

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

    #[tokio::test]
    async fn a_thinned_track_keeps_the_ends_and_the_count() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).await.unwrap();
        let id = store.resume_or_create_flight(0).await.unwrap();
        let batch = (0..20_001)
            .map(|i| Ingested {
                received_at_ms: i,
                data: Vec::new(),
                observations: vec![Observation::Fix(fix(i))],
            })
            .collect();
        store.ingest(id, "tracker", batch).await.unwrap();
        let thin = |max_points| TrackQuery {
            max_points: Some(max_points),
            ..TrackQuery::default()
        };
        let t = store.track(id, &thin(1000)).await.unwrap();
        assert_eq!(t.len(), 1000);
        assert_eq!((t[0].time_ms, t[999].time_ms), (0, 20_000));
        let gaps: Vec<i64> = t.windows(2).map(|w| w[1].time_ms - w[0].time_ms).collect();
        assert!(gaps.iter().all(|g| (20..=21).contains(g)), "evenly spaced");
        assert_eq!(store.track(id, &thin(1)).await.unwrap(), vec![fix(20_000)]);
        assert_eq!(
            store.track(id, &thin(2)).await.unwrap(),
            vec![fix(0), fix(20_000)]
        );
        let window = TrackQuery {
            from_ms: Some(10),
            to_ms: Some(19),
            max_points: Some(1000),
            ..TrackQuery::default()
        };
        assert_eq!(store.track(id, &window).await.unwrap().len(), 10);
    }
}
