//! Phase marks on the replay seek bar: where each flight event falls along the flight,
//! as a fraction of the replay's duration.

use homeward_wire::FlightEvent;

/// One mark: position 0..=1 along the bar, and its label.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    pub fraction: f64,
    pub label: String,
    pub kind: String,
}

/// Marks for the events inside `[start_ms, start_ms + duration_ms]`, in time order.
pub fn marks(events: &[FlightEvent], start_ms: i64, duration_ms: i64) -> Vec<Mark> {
    if duration_ms <= 0 {
        return Vec::new();
    }
    let mut out: Vec<Mark> = events
        .iter()
        .filter(|e| e.time_ms >= start_ms && e.time_ms <= start_ms + duration_ms)
        .map(|e| Mark {
            fraction: (e.time_ms - start_ms) as f64 / duration_ms as f64,
            label: e.message.clone(),
            kind: e.kind.clone(),
        })
        .collect();
    out.sort_by(|a, b| a.fraction.total_cmp(&b.fraction));
    out
}

/// The replay position (ms after the start) of a click at `fraction` of the bar.
pub fn seek_position_ms(fraction: f64, duration_ms: i64) -> i64 {
    (fraction.clamp(0.0, 1.0) * duration_ms as f64).round() as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn event(time_ms: i64, kind: &str) -> FlightEvent {
        FlightEvent {
            id: time_ms,
            flight_id: 1,
            time_ms,
            kind: kind.into(),
            message: kind.to_uppercase(),
        }
    }

    #[test]
    fn burst_halfway_through_the_flight_marks_the_middle_of_the_bar() {
        let m = marks(
            &[event(16_000, "burst"), event(11_000, "launch")],
            10_000,
            12_000,
        );
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].kind, "launch");
        assert!((m[1].fraction - 0.5).abs() < 1e-12);
    }

    #[test]
    fn events_outside_the_replay_are_not_marked() {
        assert!(marks(&[event(5_000, "gap")], 10_000, 1_000).is_empty());
        assert!(marks(&[event(10_000, "x")], 10_000, 0).is_empty());
    }

    #[test]
    fn a_click_past_the_end_seeks_to_the_end() {
        assert_eq!(seek_position_ms(1.2, 60_000), 60_000);
        assert_eq!(seek_position_ms(0.25, 60_000), 15_000);
    }
}
