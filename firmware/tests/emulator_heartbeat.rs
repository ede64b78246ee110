//! The AVR build boots in simavr on both chips and announces itself once a second.

mod support;

use support::*;

fn heartbeats_of(chip: &str) -> Vec<Decoded> {
    let dir = scratch(&format!("heartbeat-{chip}"));
    let log = dir.join("link.log");
    run_harness(chip, 4.5, &["--link-log", log.to_str().unwrap()]);
    let (msgs, errors) = decode_link_log(&log);
    assert_eq!(errors, 0, "pymavlink rejected bytes from {chip}");
    msgs.into_iter().filter(|m| m.kind == "HEARTBEAT").collect()
}

#[test]
fn both_chips_send_a_mavlink2_parafoil_heartbeat_every_second() {
    for chip in CHIPS {
        let hbs = heartbeats_of(chip);
        assert!(
            hbs.len() >= 4,
            "{chip}: only {} heartbeats in 4.5 s",
            hbs.len()
        );
        for hb in &hbs {
            assert_eq!(hb.magic, 0xFD, "{chip}: not a MAVLink 2 frame");
            assert_eq!(hb.fields["type"], 28, "{chip}: MAV_TYPE_PARAFOIL expected");
            assert_eq!(
                hb.fields["autopilot"], 0,
                "{chip}: MAV_AUTOPILOT_GENERIC expected"
            );
            assert_eq!(hb.src_system, 1);
            assert_eq!(hb.src_component, 1);
        }
        for pair in hbs.windows(2) {
            let gap_s = (pair[1].t_us - pair[0].t_us) / 1e6;
            assert!(
                (0.95..=1.05).contains(&gap_s),
                "{chip}: heartbeats {gap_s:.3} s apart in simulated time"
            );
        }
    }
}
