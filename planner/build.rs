//! The shipped airframes without their comments, for `sim::airframe` to embed: the files
//! document every value's source at length, the parser needs none of it, and the console
//! carries the thesis parafoil inside its size-budgeted wasm. Also each as JSON, which
//! the program reads them from (the wasm then needs no TOML parser).

use std::path::Path;

fn main() {
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    for name in ["thesis-parafoil", "navion"] {
        let src = format!("airframes/{name}.toml");
        println!("cargo:rerun-if-changed={src}");
        let text = std::fs::read_to_string(&src).unwrap_or_else(|e| panic!("{src}: {e}"));
        let bare: String = text
            .lines()
            .map(without_comment)
            .filter(|l| !l.is_empty())
            .map(|l| format!("{l}\n"))
            .collect();
        let table: toml::Table = text.parse().unwrap_or_else(|e| panic!("{src}: {e}"));
        let json = serde_json::to_string(&table).expect("TOML values are JSON values");
        for (ext, body) in [("toml", bare), ("json", json)] {
            let dst = Path::new(&out).join(format!("{name}.{ext}"));
            std::fs::write(&dst, body).unwrap_or_else(|e| panic!("{}: {e}", dst.display()));
        }
    }
}

/// A TOML line up to its comment (a `#` outside a string), trailing blanks removed.
fn without_comment(line: &str) -> &str {
    let mut quote = None;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), _) if c == q => quote = None,
            (None, '#') => return line[..i].trim_end(),
            _ => {}
        }
    }
    line.trim_end()
}
