//! The firmware's GPS input: NMEA bytes into the vehicle's GPS reader, as the AVR runs it.
#![no_main]
use homeward_firmware::gps::Gps;
use homeward_firmware::params::Params;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let p = Params::default();
    let mut gps = Gps::new();
    for (i, &b) in data.iter().enumerate() {
        let _ = gps.push(b, i as u32, &p);
    }
});
