//! A whole flight on the host through the same Autopilot + Link the AVR runs: every phase
//! transition arrives at the ground as a STATUSTEXT, in order, with its reason.

use homeward_firmware::autopilot::Autopilot;
use homeward_firmware::geo::GeoPoint;
use homeward_firmware::gps::Fix;
use homeward_firmware::guidance::Waypoint;
use homeward_firmware::link::{Link, Sink};
use homeward_firmware::mavlink::msg::{crc_extra, StatusText};
use homeward_firmware::mavlink::FrameParser;
use homeward_firmware::params::Param;
use homeward_firmware::storage::RamEeprom;

#[derive(Default)]
struct Wire(Vec<u8>);
impl Sink for Wire {
    fn send(&mut self, frame: &[u8]) {
        self.0.extend_from_slice(frame);
    }
}

const M_PER_DEG: f64 = 111_195.08;

fn north_of(p: GeoPoint, m: f64) -> GeoPoint {
    GeoPoint::from_deg(p.lat_deg() + m / M_PER_DEG, p.lon_deg())
}

/// The vehicle, its link and a clock, flown one accepted fix per second.
struct Flight {
    e: RamEeprom,
    ap: Autopilot,
    link: Link,
    wire: Wire,
    t_s: u32,
    alt_m: f32,
}

impl Flight {
    fn fly(&mut self, pos: GeoPoint, climb_mps: f32, secs: u32) {
        for _ in 0..secs {
            self.alt_m += climb_mps;
            let fix = Fix {
                time_ms: self.t_s * 1000,
                utc_ms: self.t_s * 1000,
                pos,
                alt_m: self.alt_m,
                course_deg: 0.0,
                ground_speed_mps: 6.0,
                satellites: 8,
                climb_mps,
            };
            self.ap.step_fix(&fix);
            let now = self.t_s * 1000 + 10;
            self.ap.tick(now, &mut self.e);
            self.link.tick(now, &mut self.ap, &mut self.wire);
            self.t_s += 1;
        }
    }

    fn phase_texts(&self) -> Vec<String> {
        let mut parser = FrameParser::new();
        self.wire
            .0
            .iter()
            .filter_map(|&b| parser.push(b, crc_extra))
            .filter_map(|f| f.ok()?.decode::<StatusText>())
            .map(|st| {
                String::from_utf8_lossy(&st.text)
                    .trim_end_matches('\0')
                    .to_string()
            })
            .filter(|t| t.starts_with("PHASE "))
            .collect()
    }
}

#[test]
fn every_phase_transition_of_a_flight_is_reported_as_statustext() {
    let mut e = RamEeprom::default();
    let mut ap = Autopilot::boot(&mut e);
    // The thesis's guidance, whose SPIRAL phase this flight visits.
    ap.set_param(Param::GuideMode, 0.0, &mut e).unwrap();
    let target = GeoPoint::from_deg(36.132332, -97.081171);
    ap.set_home(
        Waypoint {
            pos: target,
            alt_m: 300.0,
        },
        &mut e,
    );
    let mut f = Flight {
        e,
        ap,
        link: Link::new(),
        wire: Wire::default(),
        t_s: 0,
        alt_m: 300.0,
    };

    let far = north_of(target, -3000.0);
    f.fly(far, 0.0, 2); // on the ground
    f.fly(far, 300.0, 101); // to 30 600 m: ASCENT, RELEASE
    f.fly(far, -150.0, 103); // falling to 15 150 m: FREE_FALL, DEPLOY at 15 240 m
    f.fly(far, -5.0, 10); // canopy settles: CONTROL
    f.fly(north_of(target, 10.0), -5.0, 2); // SPIRAL
    f.fly(north_of(target, 40.0), -5.0, 2); // drifted out: CONTROL
    f.fly(north_of(target, 5.0), -5.0, 2); // SPIRAL
    let to_final = ((f.alt_m - 300.0 - 304.0) / 100.0).ceil() as u32;
    f.fly(north_of(target, 5.0), -100.0, to_final); // FINAL
    f.fly(target, 0.0, 12); // on the ground: LANDED

    assert_eq!(
        f.phase_texts(),
        [
            "PHASE ASCENT: climbing",
            "PHASE RELEASE: cut-down altitude",
            "PHASE FREE_FALL: sustained descent",
            "PHASE DEPLOY: deployment altitude",
            "PHASE CONTROL: canopy open",
            "PHASE SPIRAL: inside capture radius",
            "PHASE CONTROL: drifted out of capture",
            "PHASE SPIRAL: inside capture radius",
            "PHASE FINAL: below final approach height",
            "PHASE LANDED: no vertical motion",
        ]
    );
}
