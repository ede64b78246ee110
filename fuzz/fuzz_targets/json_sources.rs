//! JSON and CSV sources: chasemapper payload summaries, gpsd reports, auto_rx log rows (the
//! first byte picks which).
#![no_main]
use homeward_server::decode::codec::Payloads;
use homeward_server::decode::json_sources::{codec, Format};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let formats = [Format::PayloadSummary, Format::Gpsd, Format::AutoRx];
    let Some((format, rest)) = homeward_fuzz::pick(data, &formats) else {
        return;
    };
    homeward_fuzz::check_codec(codec(format, Payloads::all()).as_mut(), rest);
});
