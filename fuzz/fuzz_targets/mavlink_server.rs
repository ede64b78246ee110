//! MAVLink 2 from the autopilot as the server's link decodes it: frames and the messages
//! behind a valid checksum (status, GPS, wind, text, mission protocol).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let stream = homeward_fuzz::mavlink_stream(data);
    let mut input = vec![data.first().copied().unwrap_or(0)];
    input.extend(stream);
    homeward_fuzz::check_codec(
        &mut homeward_server::decode::mavlink_codec::MavlinkCodec::default(),
        &input,
    );
});
