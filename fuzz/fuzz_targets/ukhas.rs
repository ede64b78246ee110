//! UKHAS sentences from a LoRa/RTTY gateway, with the default layout.
#![no_main]
use homeward_server::decode::codec::Payloads;
use homeward_server::decode::ukhas::UkhasCodec;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    homeward_fuzz::check_codec(
        &mut UkhasCodec::new(Payloads::all(), Default::default()),
        data,
    );
});
