//! Plans as computed: the scenario given and the planner's GeoJSON.

use std::collections::HashMap;

use super::Store;

impl Store {
    pub async fn add_plan(
        &self,
        flight_id: Option<i64>,
        time_ms: i64,
        scenario: &str,
        result_json: &str,
    ) -> anyhow::Result<i64> {
        Ok(sqlx::query!(
            "INSERT INTO plans (flight_id, created_at_ms, scenario_json, result_json) VALUES (?, ?, ?, ?)",
            flight_id,
            time_ms,
            scenario,
            result_json
        )
        .execute(&self.writer)
        .await?
        .last_insert_rowid())
    }

    /// Each flight's latest plan, as the scenario text it was planned from: what live
    /// planning assumes about that flight.
    pub async fn flight_plans(&self) -> anyhow::Result<HashMap<i64, String>> {
        let rows: Vec<(i64, String)> = sqlx::query_as(
            "SELECT p.flight_id, p.scenario_json FROM plans p
             WHERE p.id = (SELECT MAX(q.id) FROM plans q WHERE q.flight_id = p.flight_id)",
        )
        .fetch_all(&self.readers)
        .await?;
        Ok(rows.into_iter().collect())
    }
}
