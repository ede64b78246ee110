//! Where the shared real test data lives: `<workspace root>/../shared/data`, or
//! `$HOMEWARD_SHARED_DATA`.
#![allow(dead_code)]

use std::path::PathBuf;

pub mod flight;

pub fn shared_data(relative: &str) -> PathBuf {
    let root = std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"));
    root.join(relative)
}

pub fn read_text(relative: &str) -> String {
    let p = shared_data(relative);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("reading {}: {e}", p.display()))
}

pub fn read_bytes(relative: &str) -> Vec<u8> {
    let p = shared_data(relative);
    std::fs::read(&p).unwrap_or_else(|e| panic!("reading {}: {e}", p.display()))
}
