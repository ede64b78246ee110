//! Mission uploads as attempted, with their outcome and the target they carried.

use homeward_wire::MissionResult;

use super::Store;

impl Store {
    pub async fn add_mission_upload(
        &self,
        flight_id: i64,
        time_ms: i64,
        waypoints_json: &str,
        r: &MissionResult,
    ) -> anyhow::Result<i64> {
        let (frames, retries) = (i64::from(r.frames_sent), i64::from(r.retries));
        let (lat, lon, alt) = match &r.target {
            Some(t) => (Some(t.lat_deg), Some(t.lon_deg), Some(t.alt_m)),
            None => (None, None, None),
        };
        let params = serde_json::to_string(&r.params)?;
        Ok(sqlx::query!(
            "INSERT INTO mission_uploads (flight_id, created_at_ms, waypoints_json, ok, frames_sent, retries, message,
                                          target_lat_deg, target_lon_deg, target_alt_m, params_json)
             VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            flight_id,
            time_ms,
            waypoints_json,
            r.ok,
            frames,
            retries,
            r.message,
            lat,
            lon,
            alt,
            params
        )
        .execute(&self.writer)
        .await?
        .last_insert_rowid())
    }
}
