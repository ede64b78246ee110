-- Flight metadata, events (phases, link gaps, mission attempts), autopilot status,
-- saved plans and mission uploads.

ALTER TABLE flights ADD COLUMN launch_lat_deg REAL;
ALTER TABLE flights ADD COLUMN launch_lon_deg REAL;
ALTER TABLE flights ADD COLUMN deleted INTEGER NOT NULL DEFAULT 0;

CREATE TABLE events (
    id        INTEGER PRIMARY KEY,
    flight_id INTEGER NOT NULL REFERENCES flights(id),
    time_ms   INTEGER NOT NULL,
    -- stable machine-readable word: link_up, link_gap, phase, mission_attempt, mission_result, ...
    kind      TEXT    NOT NULL,
    message   TEXT    NOT NULL
);
CREATE INDEX events_by_flight ON events(flight_id, time_ms);

CREATE TABLE autopilot_status (
    id              INTEGER PRIMARY KEY,
    flight_id       INTEGER NOT NULL REFERENCES flights(id),
    raw_id          INTEGER REFERENCES raw_records(id),
    time_ms         INTEGER NOT NULL,
    phase           TEXT    NOT NULL,
    servo_us        INTEGER,
    mission_current INTEGER
);
CREATE INDEX autopilot_status_by_flight ON autopilot_status(flight_id, time_ms);

CREATE TABLE plans (
    id            INTEGER PRIMARY KEY,
    flight_id     INTEGER REFERENCES flights(id),
    created_at_ms INTEGER NOT NULL,
    -- the scenario as given, and the planner's GeoJSON result
    scenario_json TEXT    NOT NULL,
    result_json   TEXT    NOT NULL
);

CREATE TABLE mission_uploads (
    id            INTEGER PRIMARY KEY,
    flight_id     INTEGER NOT NULL REFERENCES flights(id),
    created_at_ms INTEGER NOT NULL,
    waypoints_json TEXT   NOT NULL,
    ok            INTEGER NOT NULL,
    frames_sent   INTEGER NOT NULL,
    retries       INTEGER NOT NULL,
    message       TEXT    NOT NULL
);
