//! The firmware's uplink: MAVLink 2 frames byte by byte into the vehicle's link (frame
//! parser, signing, the parameter, command and mission protocols), as the AVR runs it.
#![no_main]
use homeward_firmware::autopilot::Autopilot;
use homeward_firmware::link::{Link, Sink};
use homeward_firmware::storage::RamEeprom;
use libfuzzer_sys::fuzz_target;

struct Wire(usize);
impl Sink for Wire {
    fn send(&mut self, frame: &[u8]) {
        self.0 += frame.len();
    }
}

fuzz_target!(|data: &[u8]| {
    let stream = homeward_fuzz::mavlink_stream(data);
    let mut e = RamEeprom::default();
    let mut ap = Autopilot::boot(&mut e);
    let mut link = Link::new();
    link.load(&mut e);
    let mut out = Wire(0);
    for (i, &b) in stream.iter().enumerate() {
        let now_ms = i as u32 * 2;
        link.on_byte(b, now_ms, &mut ap, &mut e, &mut out);
        while link.busy() {
            link.poll(now_ms, &mut ap, &mut e, &mut out);
        }
    }
});
