-- How a flight ended: the target and parameters sent with each mission upload (the landing
-- itself is the autopilot's LANDED status and its last fix, already stored).

ALTER TABLE mission_uploads ADD COLUMN target_lat_deg REAL;
ALTER TABLE mission_uploads ADD COLUMN target_lon_deg REAL;
ALTER TABLE mission_uploads ADD COLUMN target_alt_m REAL;
-- the parameters as sent and read back (homeward_wire::ParamReadBack, JSON array)
ALTER TABLE mission_uploads ADD COLUMN params_json TEXT;

CREATE INDEX autopilot_status_by_phase ON autopilot_status(flight_id, phase, time_ms);
