//! Storing what a link received: the raw record first, then what was decoded from it,
//! in one transaction per batch.

use homeward_wire::{Fix, FlightEvent, Source};

use super::Store;
use crate::decode::{Ingested, Observation, StatusSample};

/// What a batch put in the store, for publishing.
#[derive(Debug, Default)]
pub struct Stored {
    /// Each fix with its source.
    pub fixes: Vec<(Source, Fix)>,
    pub statuses: Vec<StatusSample>,
    pub events: Vec<FlightEvent>,
}

impl Store {
    /// Stores a batch of raw records and their observations in one transaction: either all
    /// of the batch is on disk when this returns, or none of it.
    pub async fn ingest(
        &self,
        flight_id: i64,
        link: &str,
        batch: Vec<Ingested>,
    ) -> anyhow::Result<Stored> {
        let mut stored = Stored::default();
        // A link's own fixes are of the source it is named after (`tracker`, `autopilot`,
        // `chase`, or an imported export's source).
        let own = link.parse::<Source>();
        let mut tx = self.writer.begin().await?;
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
            for obs in rec.observations {
                match obs {
                    Observation::Fix(fix) => {
                        let source = own.clone().map_err(|e| {
                            anyhow::anyhow!("fixes on the {link} link, which names no source: {e}")
                        })?;
                        insert_fix(&mut tx, flight_id, raw_id, &source, &fix).await?;
                        stored.fixes.push((source, fix));
                    }
                    Observation::PayloadFix { source, fix } => {
                        insert_fix(&mut tx, flight_id, raw_id, &source, &fix).await?;
                        stored.fixes.push((source, fix));
                    }
                    Observation::Status(s) => {
                        let phase = s.phase.to_string();
                        sqlx::query!(
                            "INSERT INTO autopilot_status (flight_id, raw_id, time_ms, phase, servo_us, mission_current, wind_east_mps, wind_north_mps)
                             VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                            flight_id,
                            raw_id,
                            s.time_ms,
                            phase,
                            s.servo_us,
                            s.mission_current,
                            s.wind_east_mps,
                            s.wind_north_mps
                        )
                        .execute(&mut *tx)
                        .await?;
                        stored.statuses.push(s);
                    }
                    Observation::Event { kind, message } => {
                        let time_ms = rec.received_at_ms;
                        let id = super::events::insert_event(
                            &mut *tx, flight_id, time_ms, &kind, &message,
                        )
                        .await?;
                        stored.events.push(FlightEvent {
                            id,
                            flight_id,
                            time_ms,
                            kind,
                            message,
                        });
                    }
                }
            }
        }
        tx.commit().await?;
        Ok(stored)
    }
}

async fn insert_fix(
    tx: &mut sqlx::SqliteConnection,
    flight_id: i64,
    raw_id: i64,
    source: &Source,
    fix: &Fix,
) -> sqlx::Result<()> {
    let source = source.as_str();
    sqlx::query!(
        "INSERT INTO fixes (flight_id, raw_id, source, time_ms, lat_deg, lon_deg, alt_m, course_deg, speed_mps)
                             VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
        flight_id,
        raw_id,
        source,
        fix.time_ms,
        fix.lat_deg,
        fix.lon_deg,
        fix.alt_m,
        fix.course_deg,
        fix.speed_mps
    )
    .execute(tx)
    .await?;
    Ok(())
}
