//! Flight events: phase changes, link gaps, mission attempts.

use homeward_wire::FlightEvent;

use super::Store;

impl Store {
    /// Records an event and returns it as stored.
    pub async fn add_event(
        &self,
        flight_id: i64,
        time_ms: i64,
        kind: &str,
        message: &str,
    ) -> anyhow::Result<FlightEvent> {
        let id = sqlx::query!(
            "INSERT INTO events (flight_id, time_ms, kind, message) VALUES (?, ?, ?, ?)",
            flight_id,
            time_ms,
            kind,
            message
        )
        .execute(&self.pool)
        .await?
        .last_insert_rowid();
        Ok(FlightEvent {
            id,
            flight_id,
            time_ms,
            kind: kind.into(),
            message: message.into(),
        })
    }

    pub async fn events(&self, flight_id: i64) -> anyhow::Result<Vec<FlightEvent>> {
        let rows = sqlx::query_as!(
            FlightEvent,
            r#"SELECT id AS "id!", flight_id, time_ms, kind, message FROM events
               WHERE flight_id = ? ORDER BY time_ms, id"#,
            flight_id
        )
        .fetch_all(&self.pool)
        .await?;
        Ok(rows)
    }
}
