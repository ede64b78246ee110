//! APRS as KISS frames of AX.25 (a serial KISS TNC, Direwolf's KISS TCP port).
#![no_main]
use homeward_server::decode::aprs_codec::KissCodec;
use homeward_server::decode::codec::Payloads;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    homeward_fuzz::check_codec(&mut KissCodec::new(Payloads::all()), data);
});
