//! NMEA 0183 from a tracker or the chase car, as the server's link reads it.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    homeward_fuzz::check_codec(&mut homeward_server::decode::nmea::NmeaCodec::new(), data);
});
