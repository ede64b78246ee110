-- The autopilot's own wind estimate (WIND_COV), with each status it reported: the wind the
-- vehicle flies its final approach into, kept for replay and for comparing with the forecast.
ALTER TABLE autopilot_status ADD COLUMN wind_east_mps REAL;
ALTER TABLE autopilot_status ADD COLUMN wind_north_mps REAL;
