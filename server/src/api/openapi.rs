//! `GET /api/openapi.json`: the OpenAPI 3.1 description of every `/api` endpoint, so that
//! other tools can call the ground station without reading its source. Hand-maintained; a test
//! checks it against every route the routers register.

use axum::routing::get;
use axum::{Json, Router};
use serde_json::{json, Value};

use super::AppState;

pub fn router() -> Router<AppState> {
    Router::new().route("/openapi.json", get(|| async { Json(document()) }))
}

fn schema(name: &str) -> Value {
    json!({"$ref": format!("#/components/schemas/{name}")})
}

fn body(name: &str) -> Value {
    json!({"required": true, "content": {"application/json": {"schema": schema(name)}}})
}

fn ok(description: &str, name: &str) -> Value {
    json!({"description": description, "content": {"application/json": {"schema": schema(name)}}})
}

fn list_of(description: &str, name: &str) -> Value {
    json!({"description": description,
           "content": {"application/json": {"schema": {"type": "array", "items": schema(name)}}}})
}

fn error(description: &str) -> Value {
    ok(description, "ApiError")
}

fn flight_id() -> Value {
    json!({"name": "id", "in": "path", "required": true, "schema": {"type": "integer"},
           "description": "Flight id"})
}

fn source_param() -> Value {
    json!({"name": "source", "in": "query", "required": false,
           "schema": {"type": "string", "enum": ["tracker", "autopilot"], "default": "tracker"},
           "description": "Link the fixes came from"})
}

/// Security requirement of the mutating endpoints.
fn token() -> Value {
    json!([{"token": []}])
}

fn export_path(ext: &str, media_type: &str, what: &str) -> Value {
    json!({"get": {
        "summary": format!("The flight's track as {what}"),
        "tags": ["exports"],
        "parameters": [flight_id(), source_param()],
        "responses": {
            "200": {"description": format!("{what} file, with a Content-Disposition file name ending in .{ext}"),
                    "content": {media_type: {"schema": {"type": "string"}}}},
            "400": error("Unknown source"),
            "404": error("No such flight"),
        }
    }})
}

/// `GET /api/v1/`: the Tawhiri (CUSF predictor) API, same parameters and response shape.
fn tawhiri() -> Value {
    let q = |name: &str, schema: Value, required: bool, description: &str| json!({"name": name, "in": "query", "required": required, "schema": schema, "description": description});
    let num = json!({"type": "number"});
    json!({"get": {
        "summary": "Tawhiri-compatible prediction (profile=standard_profile) on the server's GFS dataset",
        "tags": ["planning"],
        "parameters": [
            q("profile", json!({"type": "string", "enum": ["standard_profile"], "default": "standard_profile"}), false, "Flight profile"),
            q("launch_latitude", num.clone(), true, "Degrees north"),
            q("launch_longitude", num.clone(), true, "Degrees east, 0-360 or -180-180"),
            q("launch_altitude", num.clone(), false, "Metres above sea level"),
            q("launch_datetime", json!({"type": "string", "format": "date-time"}), true, "RFC 3339"),
            q("ascent_rate", num.clone(), true, "m/s"),
            q("burst_altitude", num.clone(), true, "Metres"),
            q("descent_rate", num, true, "Sea-level descent rate, m/s")
        ],
        "responses": {
            "200": {"description": "Tawhiri response: request, prediction (ascent and descent stages with trajectories) and metadata",
                    "content": {"application/json": {"schema": {"type": "object"}}}},
            "400": {"description": "Tawhiri error body {\"error\": {\"type\", \"description\"}}",
                    "content": {"application/json": {"schema": {"type": "object"}}}}
        }
    }})
}

/// Every operation, by path. Two `json!` blocks: one would pass the macro's recursion limit.
fn paths() -> Value {
    let mut paths = json!({
            "/api/flights": {
                "get": {"summary": "List flights", "tags": ["flights"],
                        "responses": {"200": list_of("Flights, oldest first", "Flight")}},
                "post": {"summary": "Create a flight; new data goes to it", "tags": ["flights"], "security": token(),
                         "requestBody": body("NewFlight"),
                         "responses": {"201": ok("The new flight", "Flight"), "400": error("Empty name or launch site out of range"),
                                       "401": error("Missing or wrong token")}}
            },
            "/api/flights/{id}": {
                "parameters": [flight_id()],
                "get": {"summary": "One flight", "tags": ["flights"],
                        "responses": {"200": ok("The flight", "Flight"), "404": error("No such flight")}},
                "patch": {"summary": "Rename a flight or set its launch site", "tags": ["flights"], "security": token(),
                          "requestBody": body("FlightPatch"),
                          "responses": {"200": ok("The changed flight", "Flight"), "400": error("Bad field"),
                                        "401": error("Missing or wrong token"), "404": error("No such flight")}},
                "delete": {"summary": "Hide a flight (its records stay in the store)", "tags": ["flights"], "security": token(),
                           "responses": {"204": {"description": "Hidden"}, "401": error("Missing or wrong token"),
                                         "404": error("No such flight")}}
            },
            "/api/flights/{id}/track": {
                "get": {"summary": "The flight's fixes from one source, in time order", "tags": ["flights"],
                        "parameters": [flight_id(), source_param(),
                            {"name": "from_ms", "in": "query", "schema": {"type": "integer"}, "description": "Earliest fix time, Unix ms"},
                            {"name": "to_ms", "in": "query", "schema": {"type": "integer"}, "description": "Latest fix time, Unix ms"},
                            {"name": "max_points", "in": "query", "schema": {"type": "integer", "minimum": 1},
                             "description": "Thin to at most this many fixes, first and last kept"}],
                        "responses": {"200": ok("The track", "Track"), "400": error("Bad query parameter"),
                                      "404": error("No such flight")}}
            },
            "/api/flights/{id}/events": {
                "get": {"summary": "The flight's events (phases, link gaps, mission attempts)", "tags": ["flights"],
                        "parameters": [flight_id()],
                        "responses": {"200": list_of("Events in time order", "FlightEvent"), "404": error("No such flight")}}
            },
            "/api/flights/{id}/export.gpx": export_path("gpx", "application/gpx+xml", "GPX 1.1"),
            "/api/flights/{id}/export.kml": export_path("kml", "application/vnd.google-earth.kml+xml", "KML 2.2"),
            "/api/flights/{id}/export.csv": export_path("csv", "text/csv", "CSV (time_utc,time_ms,source,lat_deg,lon_deg,alt_m,course_deg,speed_mps)"),
            "/api/flights/{id}/export.geojson": export_path("geojson", "application/geo+json", "GeoJSON (a LineString and a Point per fix)"),
            "/api/imports": {
                "post": {"summary": "Import a recorded flight (raw NMEA log, MAVLink tlog, our CSV or GeoJSON export) as a new flight",
                         "description": "The file is the request body. Every line or record is stored raw, dated by its own time; \
                            nothing is stored unless the whole file is good.",
                         "tags": ["flights"], "security": token(),
                         "parameters": [
                            {"name": "name", "in": "query", "schema": {"type": "string"}, "description": "Name of the new flight"},
                            {"name": "format", "in": "query",
                             "schema": {"type": "string", "enum": ["nmea", "tlog", "csv", "geojson"]},
                             "description": "How to read the file; told from its content when absent"}],
                         "requestBody": {"required": true, "content": {"application/octet-stream": {"schema": {"type": "string", "format": "binary"}}}},
                         "responses": {"201": ok("What was stored", "ImportSummary"),
                                       "400": error("Bad file (the message names the line or record) or unknown format"),
                                       "401": error("Missing or wrong token")}}
            },
            "/api/flights/{id}/replay": {
                "post": {"summary": "Play, pause, seek or stop the replay of a stored flight on the live stream",
                         "description": "One replay per flight. The flight's raw records are decoded again and pushed over /api/live \
                            as they were received, paced at 1-100x; the state is also pushed as a job of kind `replay`.",
                         "tags": ["replay"], "security": token(), "parameters": [flight_id()],
                         "requestBody": body("ReplayControl"),
                         "responses": {"200": ok("The replay's state", "ReplayState"),
                                       "400": error("Speed outside 1..100 or position outside the flight"),
                                       "401": error("Missing or wrong token"), "404": error("No such flight"),
                                       "409": error("Nothing to replay, or stop without a replay")}}
            },
            "/api/flights/{id}/mission": {
                "post": {"summary": "Upload waypoints to the autopilot over the MAVLink mission protocol, read them back and compare",
                         "tags": ["mission"], "security": token(), "parameters": [flight_id()],
                         "requestBody": body("MissionRequest"),
                         "responses": {"200": ok("Upload result and read-back", "MissionResult"),
                                       "400": error("Invalid waypoint"), "401": error("Missing or wrong token"),
                                       "404": error("No such flight"),
                                       "409": error("No autopilot link, link down, or autopilot not in PRELAUNCH")}}
            }
    });
    let more = json!({
            "/api/predict": {
                "post": {"summary": "Predict a flight from a scenario: trajectory by stage, burst, deployment and landing",
                         "tags": ["planning"], "security": token(), "requestBody": body("PlanRequest"),
                         "responses": {"200": ok("GeoJSON FeatureCollection", "FeatureCollection"),
                                       "400": error("Bad scenario or wind file (the message names the line)"),
                                       "401": error("Missing or wrong token")}}
            },
            "/api/plan": {
                "post": {"summary": "Plan a guided return: prediction plus regions, corridors, waypoints and guided path; kept in the store",
                         "tags": ["planning"], "security": token(), "requestBody": body("PlanRequest"),
                         "responses": {"200": ok("GeoJSON FeatureCollection", "FeatureCollection"),
                                       "400": error("Bad scenario or wind file (the message names the line)"),
                                       "401": error("Missing or wrong token"), "404": error("flight_id names no flight")}}
            },
            "/api/v1/": tawhiri(),
            "/api/v1": tawhiri(),
            "/api/jobs/montecarlo": {
                "post": {"summary": "Start a Monte Carlo ensemble of closed-loop guided descents; progress comes over /api/live as jobs; the result is {summary, geojson} with the landing points",
                         "tags": ["planning"], "security": token(),
                         "requestBody": {"required": true, "content": {"application/json": {"schema": {"type": "object",
                             "additionalProperties": false,
                             "properties": {"runs": {"type": "integer", "minimum": 1, "maximum": 20000, "default": 200},
                                            "seed": {"type": "integer", "minimum": 0, "default": 1},
                                            "plan": {"allOf": [schema("PlanRequest")],
                                                     "description": "Fly this mission as /api/plan plans it: the thesis parafoil released 500 m above the planned deployment, told the planned waypoints and target, in the scenario's wind column, with the scenario's uncertainty set drawn per run. Without it, the thesis default scenario (3,000 m deployment near 40 N 88 W)."}}}}}},
                         "responses": {"202": ok("The job, running", "JobProgress"), "400": error("runs out of range, or a bad plan scenario or wind file (the message names the line)"),
                                       "401": error("Missing or wrong token")}}
            },
            "/api/jobs/simulate": {
                "post": {"summary": "Start a 6-DOF simulation of an airframe with scripted control pulses; the CSV time history is the job's result",
                         "tags": ["planning"], "security": token(),
                         "requestBody": {"required": true, "content": {"application/json": {"schema": {"type": "object",
                             "required": ["airframe"], "additionalProperties": false,
                             "properties": {
                                 "airframe": {"type": "string", "description": "`thesis-parafoil`, `navion`, or the text of an airframe TOML file"},
                                 "duration_s": {"type": "number", "default": 60},
                                 "alt_m": {"type": "number", "default": 1000},
                                 "heading_deg": {"type": "number", "default": 0},
                                 "inputs": {"type": "array", "items": {"type": "string"},
                                            "description": "Control pulses CHANNEL:VALUE:START_S:END_S (channel da, de or dr), e.g. da:0.1:1:2"},
                                 "step_s": {"type": "number", "default": 0.01}}}}}},
                         "responses": {"202": ok("The job, running", "JobProgress"), "400": error("Bad airframe, input or duration"),
                                       "401": error("Missing or wrong token")}}
            },
            "/api/jobs/{id}": {
                "parameters": [{"name": "id", "in": "path", "required": true, "schema": {"type": "integer"}, "description": "Job id"}],
                "get": {"summary": "A job's progress, and its result once done", "tags": ["planning"],
                        "responses": {"200": ok("The job", "JobProgress"), "404": error("No such job")}},
                "delete": {"summary": "Cancel a job", "tags": ["planning"], "security": token(),
                           "responses": {"202": {"description": "Cancelling; the job reports `cancelled` over /api/live"},
                                         "401": error("Missing or wrong token"), "404": error("No such job")}}
            },
            "/api/live": {
                "get": {"summary": "WebSocket of live messages (JSON text frames, LiveMessage tagged by `type`)",
                        "tags": ["live"],
                        "responses": {"101": {"description": "Switching to the WebSocket protocol; every frame is a LiveMessage",
                                              "content": {"application/json": {"schema": schema("LiveMessage")}}}}}
            },
            "/api/config": {
                "get": {"summary": "What the console needs to know about this server", "tags": ["system"],
                        "responses": {"200": ok("Console configuration", "ConsoleConfig")}}
            },
            "/api/links": {
                "get": {"summary": "Health of every serial link", "tags": ["system"],
                        "responses": {"200": list_of("Link health", "LinkHealth")}}
            },
            "/api/token/rotate": {
                "post": {"summary": "Issue a new access token; the one used stops working", "tags": ["system"],
                         "security": token(),
                         "responses": {"200": ok("The new token", "NewToken"), "401": error("Missing or wrong token")}}
            },
            "/api/openapi.json": {
                "get": {"summary": "This document", "tags": ["system"],
                        "responses": {"200": {"description": "OpenAPI 3.1 document",
                                              "content": {"application/json": {"schema": {"type": "object"}}}}}}
            }
    });
    if let (Some(p), Value::Object(m)) = (paths.as_object_mut(), more) {
        p.extend(m);
    }
    paths
}

/// The document served at `/api/openapi.json`.
pub fn document() -> Value {
    json!({
        "openapi": "3.1.0",
        "info": {
            "title": "Homeward ground station API",
            "version": env!("CARGO_PKG_VERSION"),
            "description": "Flights, tracks, exports, replay, mission upload and the live WebSocket of the Homeward ground station. \
                SI units, times in Unix milliseconds UTC. Errors are JSON {status, message}. Requests that change data need \
                `Authorization: Bearer <token>` (the token file in the data folder); read-only requests need none."
        },
        "servers": [{"url": "/"}],
        "tags": [
            {"name": "flights"}, {"name": "exports"}, {"name": "replay"}, {"name": "mission"},
            {"name": "planning"}, {"name": "live"}, {"name": "system"}
        ],
        "paths": paths(),
        "components": {
            "securitySchemes": {"token": {"type": "http", "scheme": "bearer",
                                          "description": "The token in the data folder's `token` file"}},
            "schemas": schemas()
        }
    })
}

fn schemas() -> Value {
    let num = json!({"type": "number"});
    let opt_num = json!({"type": ["number", "null"]});
    let int = json!({"type": "integer"});
    let text = json!({"type": "string"});
    json!({
        "ApiError": {"type": "object", "required": ["status", "message"],
                     "properties": {"status": int, "message": text}},
        "Fix": {"type": "object", "required": ["time_ms", "lat_deg", "lon_deg"],
                "properties": {"time_ms": int, "lat_deg": num, "lon_deg": num, "alt_m": opt_num,
                               "course_deg": opt_num, "speed_mps": opt_num}},
        "Flight": {"type": "object", "required": ["id", "name", "created_at_ms", "fix_count"],
                   "properties": {"id": int, "name": text, "created_at_ms": int, "fix_count": int}},
        "NewFlight": {"type": "object", "required": ["name"],
                      "properties": {"name": text, "launch_lat_deg": opt_num, "launch_lon_deg": opt_num}},
        "FlightPatch": {"type": "object",
                        "properties": {"name": {"type": ["string", "null"]}, "launch_lat_deg": opt_num, "launch_lon_deg": opt_num}},
        "Track": {"type": "object", "required": ["flight_id", "fixes"],
                  "properties": {"flight_id": int, "fixes": {"type": "array", "items": schema("Fix")}}},
        "FlightEvent": {"type": "object", "required": ["id", "flight_id", "time_ms", "kind", "message"],
                        "properties": {"id": int, "flight_id": int, "time_ms": int, "kind": text, "message": text}},
        "GeoPoint": {"type": "object", "required": ["lat_deg", "lon_deg"],
                     "properties": {"lat_deg": num, "lon_deg": num, "alt_m": opt_num, "time_ms": {"type": ["integer", "null"]}}},
        "ConsoleConfig": {"type": "object", "required": ["offline_tiles"],
                          "properties": {"tile_url": {"type": ["string", "null"]}, "offline_tiles": {"type": "boolean"},
                                         "tile_attribution": {"type": ["string", "null"]}}},
        "LinkHealth": {"type": "object",
                       "required": ["link", "device", "connected", "records", "bad_checksum", "malformed", "reconnects"],
                       "properties": {"link": text, "device": text, "connected": {"type": "boolean"},
                                      "last_rx_ms": {"type": ["integer", "null"]}, "records": int, "bad_checksum": int,
                                      "malformed": int, "reconnects": int}},
        "AutopilotStatus": {"type": "object", "required": ["time_ms", "phase", "error_counts"],
                            "properties": {"time_ms": int, "phase": text, "servo_us": {"type": ["integer", "null"]},
                                           "mission_current": {"type": ["integer", "null"]},
                                           "error_counts": {"type": "array", "items": {"type": "array",
                                               "prefixItems": [text, int], "minItems": 2, "maxItems": 2}}}},
        "LivePrediction": {"type": "object", "required": ["computed_at_ms", "measured_winds"],
                           "properties": {"computed_at_ms": int, "burst": schema("GeoPoint"), "landing": schema("GeoPoint"),
                                          "landing_if_released_now": schema("GeoPoint"),
                                          "sea_level_descent_rate_mps": opt_num,
                                          "measured_winds": {"type": "array", "items": {"type": "array", "items": num,
                                                             "description": "[alt_m, east_mps, north_mps]"}},
                                          "reachable_region": {"description": "GeoJSON FeatureCollection"}}},
        "JobProgress": {"type": "object", "required": ["job_id", "kind", "state", "progress", "message"],
                        "properties": {"job_id": int, "kind": text, "state": text, "progress": num, "message": text,
                                       "result": {"description": "The job's result once done (a replay: its ReplayState)"}}},
        "LiveMessage": {"oneOf": [
            {"type": "object", "required": ["type", "flight_id", "source", "fix"],
             "properties": {"type": {"const": "fix"}, "flight_id": int, "source": text, "fix": schema("Fix")}},
            {"type": "object", "required": ["type", "flight_id", "status"],
             "properties": {"type": {"const": "status"}, "flight_id": int, "status": schema("AutopilotStatus")}},
            {"type": "object", "required": ["type", "flight_id", "prediction"],
             "properties": {"type": {"const": "prediction"}, "flight_id": int, "prediction": schema("LivePrediction")}},
            {"type": "object", "required": ["type", "health"],
             "properties": {"type": {"const": "link"}, "health": schema("LinkHealth")}},
            {"type": "object", "required": ["type", "event"],
             "properties": {"type": {"const": "event"}, "event": schema("FlightEvent")}},
            {"type": "object", "required": ["type", "job"],
             "properties": {"type": {"const": "job"}, "job": schema("JobProgress")}}
        ], "discriminator": {"propertyName": "type"}},
        "Waypoint": {"type": "object", "required": ["lat_deg", "lon_deg", "alt_m"],
                     "properties": {"lat_deg": num, "lon_deg": num, "alt_m": num}},
        "MissionRequest": {"type": "object", "required": ["waypoints"],
                           "properties": {"waypoints": {"type": "array", "items": schema("Waypoint")}}},
        "MissionResult": {"type": "object", "required": ["ok", "frames_sent", "retries", "read_back", "message"],
                          "properties": {"ok": {"type": "boolean"}, "frames_sent": int, "retries": int,
                                         "read_back": {"type": "array", "items": schema("Waypoint")}, "message": text}},
        "ReplayControl": {"oneOf": [
            {"type": "object", "required": ["action", "speed"],
             "properties": {"action": {"const": "play"}, "speed": {"type": "number", "minimum": 1, "maximum": 100}}},
            {"type": "object", "required": ["action"], "properties": {"action": {"const": "pause"}}},
            {"type": "object", "required": ["action", "position_ms"],
             "properties": {"action": {"const": "seek"}, "position_ms": {"type": "integer", "minimum": 0,
                            "description": "Milliseconds after the flight's first record"}}},
            {"type": "object", "required": ["action"], "properties": {"action": {"const": "stop"}}}
        ], "discriminator": {"propertyName": "action"}},
        "ReplayState": {"type": "object", "required": ["flight_id", "playing", "speed", "position_ms", "duration_ms"],
                        "properties": {"flight_id": int, "playing": {"type": "boolean"}, "speed": num,
                                       "position_ms": int, "duration_ms": int}},
        "ImportSummary": {"type": "object", "required": ["flight_id", "kind", "records", "fixes"],
                          "properties": {"flight_id": int, "kind": {"type": "string", "enum": ["nmea", "tlog", "csv", "geojson"]},
                                         "records": int, "fixes": int, "first_ms": {"type": ["integer", "null"]},
                                         "last_ms": {"type": ["integer", "null"]}}},
        "PlanRequest": {"type": "object", "required": ["scenario_toml"],
                        "properties": {"scenario_toml": {"type": "string", "description": "The planner's scenario TOML"},
                                       "wind_file": {"type": ["string", "null"], "description": "Text of the wind file the scenario names"},
                                       "flight_id": {"type": ["integer", "null"], "description": "Keep the plan with this flight"}}},
        "FeatureCollection": {"type": "object", "required": ["type", "features"],
                              "properties": {"type": {"const": "FeatureCollection"}, "features": {"type": "array", "items": {"type": "object"}}}},
        "NewToken": {"type": "object", "required": ["token"], "properties": {"token": text}}
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (path, method) of every `.route("...", get(..).post(..))` in the API's source files.
    fn registered_routes() -> Vec<(String, String)> {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/api");
        let mut routes = Vec::new();
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let file = std::fs::read_to_string(&path).unwrap();
            // Routers only; tests (like this one) may mention `.route(` in other ways.
            let src = file.split("#[cfg(test)]").next().unwrap();
            for (at, _) in src.match_indices(".route(") {
                // rustfmt may put the path on the next line.
                let Some(rest) = src[at + ".route(".len()..].trim_start().strip_prefix('"') else {
                    continue;
                };
                let end = rest.find('"').unwrap();
                let route = format!("/api{}", &rest[..end]);
                // The method list runs to the parenthesis that closes `.route(`.
                let mut depth = 1;
                let args = &rest[end..];
                let close = args
                    .char_indices()
                    .find(|&(_, c)| {
                        depth += match c {
                            '(' => 1,
                            ')' => -1,
                            _ => 0,
                        };
                        depth == 0
                    })
                    .map(|(i, _)| i)
                    .unwrap();
                let methods = &args[..close];
                let mut found = false;
                for m in ["get", "post", "put", "patch", "delete"] {
                    let called = methods
                        .match_indices(&format!("{m}("))
                        .any(|(i, _)| i == 0 || !methods.as_bytes()[i - 1].is_ascii_alphanumeric());
                    if called {
                        routes.push((route.clone(), m.to_string()));
                        found = true;
                    }
                }
                // A route built by a helper (`export_route(..)`) serves GET.
                if !found {
                    routes.push((route, "get".into()));
                }
            }
        }
        routes
    }

    #[test]
    fn every_registered_route_is_documented_with_its_method() {
        let doc = document();
        let routes = registered_routes();
        assert!(routes.len() >= 16, "found only {routes:?}");
        for (path, method) in routes {
            assert!(
                doc["paths"][&path][&method].is_object(),
                "{method} {path} is served but missing from /api/openapi.json"
            );
        }
    }

    #[test]
    fn every_documented_operation_is_served() {
        let routes = registered_routes();
        let doc = document();
        for (path, item) in doc["paths"].as_object().unwrap() {
            for method in item.as_object().unwrap().keys() {
                if method == "parameters" {
                    continue;
                }
                assert!(
                    routes.iter().any(|(p, m)| p == path && m == method),
                    "{method} {path} is documented but no router serves it"
                );
            }
        }
    }

    #[test]
    fn every_schema_reference_resolves() {
        let doc = document();
        let text = doc.to_string();
        for (at, _) in text.match_indices("#/components/schemas/") {
            let name: String = text[at + 21..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric())
                .collect();
            assert!(
                doc["components"]["schemas"][&name].is_object(),
                "{name} is referenced but not defined"
            );
        }
    }

    #[test]
    fn mutating_operations_require_the_token() {
        let doc = document();
        for (path, item) in doc["paths"].as_object().unwrap() {
            for (method, op) in item.as_object().unwrap() {
                if matches!(method.as_str(), "post" | "put" | "patch" | "delete") {
                    assert_eq!(op["security"], token(), "{method} {path}");
                }
            }
        }
    }
}
