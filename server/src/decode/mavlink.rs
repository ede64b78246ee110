//! MAVLink 2 from the autopilot → observations. The dialect is the firmware's own
//! (`homeward_firmware::mavlink`): defined once, decoded here exactly as it is encoded there.

use homeward_firmware::mavlink::frame::Drop;
use homeward_firmware::mavlink::msg::*;
use homeward_firmware::mavlink::{FrameParser, RxFrame};
use homeward_firmware::phase::Phase;
use homeward_firmware::terminal::Stage;
use homeward_wire::Fix;

use super::range::{self, Reasons};
use super::{Observation, StatusSample};

/// Counters of one MAVLink stream.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MavlinkStats {
    pub frames: u64,
    pub bad_crc: u64,
    pub unknown: u64,
}

/// Stateful decoder of one MAVLink byte stream.
#[derive(Debug, Default)]
pub struct MavlinkDecoder {
    parser: FrameParser,
    stats: MavlinkStats,
    phase: Option<Phase>,
    /// The terminal guidance stage the last HEARTBEAT gave (`None`: not steering to it).
    stage: Option<Stage>,
    servo_us: Option<u16>,
    mission_current: Option<u16>,
    /// The last on-board wind estimate, (east, north) m/s.
    wind: Option<(f64, f64)>,
    /// Positions that gave no fix because a value cannot be true, by reason.
    rejected: Reasons,
    repeats: Repeats,
}

/// A vehicle message that comes again within this long of its last stored line is counted,
/// not stored: a GPS at the edge of coverage sends "GPS STALE"/"GPS OK" every few seconds for
/// hours (7,188 of each in one flight), which buried everything else in the message log.
pub const REPEAT_WINDOW_MS: i64 = 20_000;

/// STATUSTEXT lines seen recently, for collapsing repeats into one summary line per window.
#[derive(Debug, Default)]
struct Repeats(Vec<Repeat>);

#[derive(Debug)]
struct Repeat {
    text: String,
    /// When its last line was stored (the message itself or a summary).
    stored_ms: i64,
    /// Occurrences since, not stored.
    more: u32,
    /// The latest of them.
    last_ms: i64,
}

impl Repeats {
    /// The line to store for `text` arriving at `now_ms`, if any.
    fn admit(&mut self, text: String, now_ms: i64) -> Option<String> {
        match self.0.iter_mut().find(|r| r.text == text) {
            Some(r) if now_ms - r.stored_ms < REPEAT_WINDOW_MS => {
                r.more += 1;
                r.last_ms = now_ms;
                None
            }
            Some(r) => {
                r.stored_ms = now_ms;
                Some(text)
            }
            None => {
                self.0.push(Repeat {
                    text: text.clone(),
                    stored_ms: now_ms,
                    more: 0,
                    last_ms: now_ms,
                });
                Some(text)
            }
        }
    }

    /// Summaries of the windows closed by `now_ms` ("GPS OK (12 more in 20 s)"), in the order
    /// of their last occurrence, so that the log ends on the latest state; forgets the rest.
    fn closed(&mut self, now_ms: i64) -> Vec<String> {
        let mut due: Vec<&mut Repeat> = self
            .0
            .iter_mut()
            .filter(|r| r.more > 0 && now_ms - r.stored_ms >= REPEAT_WINDOW_MS)
            .collect();
        due.sort_by_key(|r| r.last_ms);
        let lines = due
            .into_iter()
            .map(|r| {
                let line = format!(
                    "{} ({} more in {} s)",
                    r.text,
                    r.more,
                    (r.last_ms - r.stored_ms + 999) / 1000
                );
                r.more = 0;
                r.stored_ms = now_ms;
                line
            })
            .collect();
        self.0
            .retain(|r| r.more > 0 || now_ms - r.stored_ms < REPEAT_WINDOW_MS);
        lines
    }
}

impl MavlinkDecoder {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn stats(&self) -> MavlinkStats {
        self.stats
    }

    /// Positions rejected so far, by reason.
    pub fn rejected(&self) -> &Reasons {
        &self.rejected
    }

    /// Feeds bytes; decoded observations go to `out`, every good frame to `frames`.
    pub fn push(
        &mut self,
        bytes: &[u8],
        received_at_ms: i64,
        out: &mut Vec<Observation>,
        frames: &mut Vec<RxFrame>,
    ) {
        for &b in bytes {
            match self.parser.push(b, crc_extra) {
                Some(Ok(frame)) => {
                    self.stats.frames += 1;
                    self.observe(&frame, received_at_ms, out);
                    frames.push(frame);
                }
                Some(Err(Drop::BadCrc)) => self.stats.bad_crc += 1,
                Some(Err(Drop::Unknown)) => self.stats.unknown += 1,
                None => {}
            }
        }
    }

    fn observe(&mut self, frame: &RxFrame, received_at_ms: i64, out: &mut Vec<Observation>) {
        for message in self.repeats.closed(received_at_ms) {
            out.push(Observation::Event {
                kind: "vehicle".into(),
                message,
            });
        }
        if let Some(hb) = frame.decode::<Heartbeat>() {
            // custom_mode: the phase in bits 0–7, the terminal stage in bits 8–15.
            let phase = Phase::from_u8((hb.custom_mode & 0xFF) as u8);
            if let Some(p) = phase {
                if let Some(prev) = self.phase.filter(|prev| *prev != p) {
                    out.push(Observation::Event {
                        kind: "phase".into(),
                        message: format!("{} → {}", prev.name(), p.name()),
                    });
                }
                self.phase = Some(p);
                let stage = Stage::from_code((hb.custom_mode >> 8) as u8);
                if stage != self.stage {
                    if let Some(now) = stage {
                        let name = |s: Option<Stage>| s.map_or("SEEK", Stage::name);
                        out.push(Observation::Event {
                            kind: "stage".into(),
                            message: format!("{} → {}", name(self.stage), now.name()),
                        });
                    }
                    self.stage = stage;
                }
            }
            out.push(Observation::Status(StatusSample {
                time_ms: received_at_ms,
                phase: homeward_wire::Phase::from_custom_mode(hb.custom_mode),
                servo_us: self.servo_us,
                mission_current: self.mission_current,
                wind_east_mps: self.wind.map(|w| w.0),
                wind_north_mps: self.wind.map(|w| w.1),
            }));
        } else if let Some(p) = frame.decode::<GlobalPositionInt>() {
            let (vn, ve) = (f64::from(p.vx_cmps) / 100.0, f64::from(p.vy_cmps) / 100.0);
            let fix = Fix {
                time_ms: received_at_ms,
                lat_deg: f64::from(p.lat_e7) * 1e-7,
                lon_deg: f64::from(p.lon_e7) * 1e-7,
                alt_m: Some(f64::from(p.alt_mm) / 1000.0),
                course_deg: (p.hdg_cdeg != u16::MAX).then(|| f64::from(p.hdg_cdeg) / 100.0),
                speed_mps: Some(vn.hypot(ve)),
            };
            match range::check_fix(&fix) {
                Ok(()) => out.push(Observation::Fix(fix)),
                Err(r) => self.rejected.add(r.reason()),
            }
        } else if let Some(s) = frame.decode::<ServoOutputRaw>() {
            self.servo_us = Some(s.servo_us[0]);
        } else if let Some(m) = frame.decode::<MissionCurrent>() {
            self.mission_current = Some(m.seq);
        } else if let Some(w) = frame.decode::<WindCov>() {
            // wind_x is toward north, wind_y toward east (MAVLink's NED); a value no wind
            // can have (or NaN) is not an estimate.
            let (east, north) = (f64::from(w.wind_y), f64::from(w.wind_x));
            self.wind = (east.hypot(north) < 150.0).then_some((east, north));
        } else if let Some(t) = frame.decode::<StatusText>() {
            let end = t.text.iter().position(|&c| c == 0).unwrap_or(t.text.len());
            let text = String::from_utf8_lossy(&t.text[..end]).into_owned();
            if let Some(message) = self.repeats.admit(text, received_at_ms) {
                out.push(Observation::Event {
                    kind: "vehicle".into(),
                    message,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use homeward_firmware::mavlink::{FrameWriter, Message, MAX_FRAME};

    fn frame<M: Message>(w: &mut FrameWriter, m: &M) -> Vec<u8> {
        let mut buf = [0u8; MAX_FRAME];
        let n = w.write(m, &mut buf);
        buf[..n].to_vec()
    }

    #[test]
    fn a_flapping_gps_is_a_line_per_window_each_occurrence_counted_the_latest_last() {
        let mut w = FrameWriter::new(1, 1);
        let mut d = MavlinkDecoder::new();
        let (mut obs, mut frames) = (Vec::new(), Vec::new());
        let stale = StatusText::from_parts(4, &[b"GPS STALE: holding safe command"]);
        let ok = StatusText::from_parts(5, &[b"GPS OK"]);
        // Every 2.5 s for a minute, then a heartbeat after the last window closed.
        let n = 24;
        for k in 0..n {
            let m = if k % 2 == 0 { &stale } else { &ok };
            d.push(&frame(&mut w, m), k * 2500, &mut obs, &mut frames);
        }
        let hb = Heartbeat {
            mav_type: 28,
            ..Default::default()
        };
        d.push(&frame(&mut w, &hb), 100_000, &mut obs, &mut frames);
        let lines: Vec<&str> = obs
            .iter()
            .filter_map(|o| match o {
                Observation::Event { kind, message } if kind == "vehicle" => Some(message.as_str()),
                _ => None,
            })
            .collect();
        let counted: u32 = lines
            .iter()
            .map(|l| match l.split_once(" (") {
                Some((_, more)) => 1 + more.split(' ').next().unwrap().parse::<u32>().unwrap(),
                None => 1,
            })
            .sum();
        assert!(lines.len() <= 10, "{lines:#?}");
        // The first line of a burst of repeats is stored too, and then summarised: each
        // occurrence is in exactly one line (a summary counts its own text once more).
        let summaries = lines.iter().filter(|l| l.contains(" more in ")).count() as u32;
        assert_eq!(counted - summaries, n as u32, "{lines:#?}");
        assert!(lines.last().unwrap().starts_with("GPS OK ("), "{lines:#?}");
        assert_eq!(lines[0], "GPS STALE: holding safe command");
        assert_eq!(lines[1], "GPS OK");
    }

    #[test]
    fn heartbeats_give_status_and_a_phase_change_event() {
        let mut w = FrameWriter::new(1, 1);
        let mut bytes = frame(
            &mut w,
            &Heartbeat {
                custom_mode: Phase::Ascent as u32,
                mav_type: 28,
                ..Default::default()
            },
        );
        bytes.extend(frame(
            &mut w,
            &Heartbeat {
                custom_mode: Phase::Release as u32,
                mav_type: 28,
                ..Default::default()
            },
        ));
        let mut d = MavlinkDecoder::new();
        let (mut obs, mut frames) = (Vec::new(), Vec::new());
        d.push(&bytes, 5, &mut obs, &mut frames);
        assert_eq!(frames.len(), 2);
        assert!(matches!(&obs[0], Observation::Status(s) if s.phase.to_string() == "ASCENT"));
        assert!(
            matches!(&obs[1], Observation::Event { kind, message } if kind == "phase" && message == "ASCENT → RELEASE")
        );
        assert!(matches!(&obs[2], Observation::Status(s) if s.phase.to_string() == "RELEASE"));
    }

    #[test]
    fn the_terminal_stage_rides_in_the_heartbeat_and_its_changes_are_events() {
        let mut w = FrameWriter::new(1, 1);
        let mut bytes = Vec::new();
        for stage in [
            None,
            Some(Stage::Homing),
            Some(Stage::Pattern),
            Some(Stage::Pattern),
        ] {
            let hb = Heartbeat {
                custom_mode: Phase::Control as u32 | u32::from(Stage::code(stage)) << 8,
                mav_type: 28,
                ..Default::default()
            };
            bytes.extend(frame(&mut w, &hb));
        }
        let mut d = MavlinkDecoder::new();
        let (mut obs, mut frames) = (Vec::new(), Vec::new());
        d.push(&bytes, 5, &mut obs, &mut frames);
        let events: Vec<_> = obs
            .iter()
            .filter_map(|o| match o {
                Observation::Event { kind, message } => Some(format!("{kind}: {message}")),
                _ => None,
            })
            .collect();
        assert_eq!(events, ["stage: SEEK → HOMING", "stage: HOMING → PATTERN"]);
        // The phase still reads as CONTROL with the stage beside it.
        assert!(obs
            .iter()
            .all(|o| !matches!(o, Observation::Status(s) if s.phase.to_string() != "CONTROL")));
    }

    #[test]
    fn the_vehicles_wind_estimate_goes_with_its_next_status() {
        let mut w = FrameWriter::new(1, 1);
        let heartbeat = Heartbeat {
            custom_mode: Phase::Control as u32,
            mav_type: 28,
            ..Default::default()
        };
        // A west wind of 4 m/s: toward the east, wind_y in MAVLink's north/east order.
        let mut bytes = frame(&mut w, &heartbeat);
        bytes.extend(frame(
            &mut w,
            &WindCov {
                wind_x: 0.0,
                wind_y: 4.0,
                ..Default::default()
            },
        ));
        bytes.extend(frame(&mut w, &heartbeat));
        bytes.extend(frame(
            &mut w,
            &WindCov {
                wind_x: f32::NAN,
                ..Default::default()
            },
        ));
        bytes.extend(frame(&mut w, &heartbeat));
        let mut d = MavlinkDecoder::new();
        let (mut obs, mut frames) = (Vec::new(), Vec::new());
        d.push(&bytes, 5, &mut obs, &mut frames);
        let winds: Vec<_> = obs
            .iter()
            .filter_map(|o| match o {
                Observation::Status(s) => Some((s.wind_east_mps, s.wind_north_mps)),
                _ => None,
            })
            .collect();
        // None before the first estimate, then the estimate; NaN is no estimate.
        assert_eq!(
            winds,
            vec![(None, None), (Some(4.0), Some(0.0)), (None, None)]
        );
    }

    #[test]
    fn an_impossible_global_position_is_no_fix_and_counted_by_reason() {
        let mut w = FrameWriter::new(1, 1);
        let good = GlobalPositionInt {
            lat_e7: 396_000_000,
            lon_e7: -1_040_000_000,
            alt_mm: 1_600_000,
            ..Default::default()
        };
        let mut bytes = Vec::new();
        for (bad, reason) in [
            (
                GlobalPositionInt {
                    lat_e7: i32::MAX,
                    ..good
                },
                "latitude_out_of_range",
            ),
            (
                GlobalPositionInt {
                    lon_e7: i32::MIN,
                    ..good
                },
                "longitude_out_of_range",
            ),
            (
                GlobalPositionInt {
                    alt_mm: i32::MIN,
                    ..good
                },
                "altitude_out_of_range",
            ),
        ] {
            bytes.extend(frame(&mut w, &bad));
            let mut d = MavlinkDecoder::new();
            let (mut obs, mut frames) = (Vec::new(), Vec::new());
            d.push(&frame(&mut w, &bad), 0, &mut obs, &mut frames);
            assert!(obs.is_empty(), "{reason}: {obs:?}");
            assert_eq!(d.rejected().get(reason), 1, "{reason}");
        }
        bytes.extend(frame(&mut w, &good));
        let mut d = MavlinkDecoder::new();
        let (mut obs, mut frames) = (Vec::new(), Vec::new());
        d.push(&bytes, 0, &mut obs, &mut frames);
        assert_eq!((obs.len(), d.rejected().total()), (1, 3));
    }

    #[test]
    fn a_corrupted_frame_is_dropped_and_counted() {
        let mut w = FrameWriter::new(1, 1);
        let fix = GlobalPositionInt {
            lat_e7: 396_000_000,
            lon_e7: -1_040_000_000,
            alt_mm: 1_600_000,
            ..Default::default()
        };
        let mut bytes = frame(&mut w, &fix);
        bytes[12] ^= 0x40;
        let mut good = frame(&mut w, &fix);
        bytes.append(&mut good);
        let mut d = MavlinkDecoder::new();
        let (mut obs, mut frames) = (Vec::new(), Vec::new());
        d.push(&bytes, 0, &mut obs, &mut frames);
        assert_eq!(d.stats().bad_crc, 1);
        assert_eq!(obs.len(), 1);
        let Observation::Fix(f) = &obs[0] else {
            panic!("{obs:?}")
        };
        assert!((f.lat_deg - 39.6).abs() < 1e-9 && (f.alt_m.unwrap() - 1600.0).abs() < 1e-9);
    }
}
