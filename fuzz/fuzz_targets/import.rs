//! `homeward import` and POST /api/imports: every file kind (the first byte picks it) and
//! the kind detection.
#![no_main]
use homeward_server::import::{detect, parse, Kind};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((kind, rest)) = homeward_fuzz::pick(data, &Kind::ALL) else {
        return;
    };
    let _ = detect(std::path::Path::new("upload"), rest);
    if let Ok(links) = parse(kind, rest) {
        for o in links
            .iter()
            .flat_map(|l| &l.records)
            .flat_map(|r| &r.observations)
        {
            homeward_fuzz::check_observation(o);
        }
    }
});
