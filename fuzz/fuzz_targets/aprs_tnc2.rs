//! APRS as TNC2 text lines (a serial TNC, APRS-IS, an aprs.fi export).
#![no_main]
use homeward_server::decode::aprs_codec::Tnc2Codec;
use homeward_server::decode::codec::Payloads;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    homeward_fuzz::check_codec(&mut Tnc2Codec::new(Payloads::all()), data);
});
