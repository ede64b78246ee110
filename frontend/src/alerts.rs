//! Alerts a chase team must not miss: burst, canopy deployment, landing, a lost link and
//! a target the payload can no longer reach. Found from the autopilot's phase when it
//! reports one, else from the tracker's altitude history; each fires once when the flight
//! gets there (a lost link again after it came back).

/// What an alert is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AlertKind {
    Burst,
    Deployment,
    Landing,
    LinkLost,
    Unreachable,
}

impl AlertKind {
    /// The word the page marks it with (`.alert-burst`, ...).
    pub fn name(self) -> &'static str {
        match self {
            AlertKind::Burst => "burst",
            AlertKind::Deployment => "deployment",
            AlertKind::Landing => "landing",
            AlertKind::LinkLost => "link-lost",
            AlertKind::Unreachable => "unreachable",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Alert {
    pub kind: AlertKind,
    pub message: String,
    /// Page clock, ms.
    pub time_ms: i64,
}

/// How far a flight has got: 0 before burst, 1 falling, 2 under the canopy, 3 landed.
pub type Stage = u8;

/// The stage an autopilot phase name (firmware `Phase::name`) says the flight is in.
pub fn autopilot_stage(phase: &str) -> Option<Stage> {
    Some(match phase {
        "PRELAUNCH" | "ASCENT" => 0,
        "RELEASE" | "FREE_FALL" => 1,
        "DEPLOY" | "CONTROL" | "SPIRAL" | "FINAL" => 2,
        "LANDED" => 3,
        _ => return None,
    })
}

/// The stage the tracker's guessed phase (`telemetry::phase_from_rate`) says, given the
/// stage before: a slow descent straight after the ascent is a parachute (burst, with no
/// canopy to deploy), after a free fall it is the canopy.
pub fn tracker_stage(phase: &str, before: Option<Stage>) -> Option<Stage> {
    Some(match phase {
        "prelaunch" | "ascent" => 0,
        "free fall" => 1,
        "descent" if before.is_some_and(|s| s >= 1) => 2,
        "descent" => 1,
        "landed" => 3,
        _ => return None,
    })
}

/// The alerts for going from stage `before` to `now`: none for the first stage seen (the
/// console opened mid-flight), one per stage passed when it advances.
pub fn stage_alerts(before: Option<Stage>, now: Stage) -> Vec<AlertKind> {
    let Some(before) = before else {
        return Vec::new();
    };
    (before + 1..=now)
        .filter_map(|s| match s {
            1 => Some(AlertKind::Burst),
            2 => Some(AlertKind::Deployment),
            3 => Some(AlertKind::Landing),
            _ => None,
        })
        .collect()
}

/// Whether an event changes how a flight ended (its target, landing and miss in the
/// flights list): a phase change to LANDED, or a mission upload's result.
pub fn changes_outcome(e: &homeward_wire::FlightEvent) -> bool {
    e.kind == "mission_result" || (e.kind == "phase" && e.message.ends_with("LANDED"))
}

/// Whether (lat, lon) lies inside the ring of (lat, lon) vertices (even-odd rule; the
/// reachable regions are small enough to treat degrees as plane coordinates).
pub fn ring_contains(ring: &[(f64, f64)], lat: f64, lon: f64) -> bool {
    let mut inside = false;
    let n = ring.len();
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + n - 1) % n]);
        if (a.0 > lat) != (b.0 > lat) && lon < (b.1 - a.1) * (lat - a.0) / (b.0 - a.0) + a.1 {
            inside = !inside;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_autopilot_phases_map_to_burst_deployment_and_landing() {
        let stages: Vec<_> = [
            "ASCENT",
            "RELEASE",
            "FREE_FALL",
            "DEPLOY",
            "SPIRAL",
            "LANDED",
        ]
        .iter()
        .map(|p| autopilot_stage(p).unwrap())
        .collect();
        assert_eq!(stages, [0, 1, 1, 2, 2, 3]);
        assert_eq!(autopilot_stage("SOMETHING"), None);
    }

    #[test]
    fn a_descent_is_a_parachute_after_ascent_and_a_canopy_after_free_fall() {
        assert_eq!(tracker_stage("descent", Some(0)), Some(1));
        assert_eq!(tracker_stage("descent", Some(1)), Some(2));
        assert_eq!(tracker_stage("no fix", Some(1)), None);
    }

    #[test]
    fn advancing_stages_alert_once_each_and_the_first_stage_seen_is_silent() {
        assert!(stage_alerts(None, 3).is_empty());
        assert_eq!(stage_alerts(Some(0), 1), [AlertKind::Burst]);
        assert_eq!(
            stage_alerts(Some(0), 3),
            [AlertKind::Burst, AlertKind::Deployment, AlertKind::Landing]
        );
        assert!(stage_alerts(Some(2), 2).is_empty());
        assert!(
            stage_alerts(Some(3), 1).is_empty(),
            "a replay going back is silent"
        );
    }

    #[test]
    fn landing_and_an_upload_change_the_flights_outcome_other_events_do_not() {
        let e = |kind: &str, message: &str| homeward_wire::FlightEvent {
            id: 1,
            flight_id: 1,
            time_ms: 0,
            kind: kind.into(),
            message: message.into(),
        };
        assert!(changes_outcome(&e("phase", "FINAL → LANDED")));
        assert!(changes_outcome(&e("mission_result", "5 waypoints ...")));
        assert!(!changes_outcome(&e("phase", "CONTROL → FINAL")));
        assert!(!changes_outcome(&e(
            "vehicle",
            "PHASE LANDED: no vertical motion"
        )));
    }

    #[test]
    fn a_point_is_inside_a_square_ring_and_outside_beside_it() {
        let square = [
            (39.0, -104.0),
            (39.0, -103.0),
            (40.0, -103.0),
            (40.0, -104.0),
        ];
        assert!(ring_contains(&square, 39.5, -103.5));
        assert!(!ring_contains(&square, 39.5, -102.9));
        assert!(!ring_contains(&square, 40.1, -103.5));
    }
}
