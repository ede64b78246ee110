-- Flights, every raw record as it arrived, and the fixes decoded from them.
-- Raw records are stored before decoding so any flight can be decoded again.

CREATE TABLE flights (
    id            INTEGER PRIMARY KEY,
    name          TEXT    NOT NULL,
    created_at_ms INTEGER NOT NULL
);

CREATE TABLE raw_records (
    id             INTEGER PRIMARY KEY,
    flight_id      INTEGER NOT NULL REFERENCES flights(id),
    -- which link it came from: 'tracker', 'autopilot', ...
    link           TEXT    NOT NULL,
    received_at_ms INTEGER NOT NULL,
    data           BLOB    NOT NULL
);
CREATE INDEX raw_records_by_flight ON raw_records(flight_id, id);

CREATE TABLE fixes (
    id         INTEGER PRIMARY KEY,
    flight_id  INTEGER NOT NULL REFERENCES flights(id),
    raw_id     INTEGER REFERENCES raw_records(id),
    source     TEXT    NOT NULL,
    time_ms    INTEGER NOT NULL,
    lat_deg    REAL    NOT NULL,
    lon_deg    REAL    NOT NULL,
    alt_m      REAL,
    course_deg REAL,
    speed_mps  REAL
);
CREATE INDEX fixes_by_flight_time ON fixes(flight_id, source, time_ms);
