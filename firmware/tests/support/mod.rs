//! Shared plumbing of the emulator tests: locate the AVR build outputs, run the harness,
//! decode the link with pymavlink.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

pub const CHIPS: [&str; 2] = ["atmega2560", "atmega1280"];

/// Repository root (firmware/ is one level below it).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("firmware/ has a parent")
        .to_path_buf()
}

/// Path of a build output, failing loudly (never skipping) when build.sh has not run.
pub fn artifact(name: &str) -> PathBuf {
    let p = repo_root().join("target/firmware").join(name);
    assert!(
        p.exists(),
        "{} is missing: run `bash firmware/avr/build.sh` first (scripts/test.sh does)",
        p.display()
    );
    p
}

pub fn elf(chip: &str) -> PathBuf {
    artifact(&format!("homeward-{chip}.elf"))
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = repo_root()
        .join("target/h-firmware-scratch")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}

/// Runs the harness; returns its stdout (event lines). Panics with its stderr on failure.
pub fn run_harness(chip: &str, seconds: f64, args: &[&str]) -> String {
    let out = Command::new(artifact("simavr-harness"))
        .arg(chip)
        .arg(elf(chip))
        .arg(seconds.to_string())
        .args(args)
        .output()
        .expect("start simavr-harness");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "harness failed on {chip}: {}\n{}",
        String::from_utf8_lossy(&out.stderr),
        stdout
    );
    stdout
}

/// One message as pymavlink decoded it.
#[derive(Debug, Clone)]
pub struct Decoded {
    pub t_us: f64,
    pub kind: String,
    pub magic: u64,
    pub src_system: u64,
    pub src_component: u64,
    pub fields: serde_json::Value,
}

/// Decodes a link log with pymavlink (the independent ground-station implementation).
/// Returns the messages and pymavlink's receive-error count.
pub fn decode_link_log(log: &Path) -> (Vec<Decoded>, u64) {
    let script = repo_root().join("firmware/tests/mavlink_decode.py");
    let out = Command::new("python3")
        .arg(&script)
        .arg(log)
        .output()
        .expect("start python3 (pymavlink decoder)");
    assert!(
        out.status.success(),
        "pymavlink decoder failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut msgs = Vec::new();
    let mut errors = 0;
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let v: serde_json::Value = serde_json::from_str(line).expect("decoder prints JSON lines");
        if let Some(s) = v.get("summary") {
            errors = s["receive_errors"].as_u64().unwrap_or(0);
            continue;
        }
        msgs.push(Decoded {
            t_us: v["t_us"].as_f64().unwrap_or(f64::NAN),
            kind: v["type"].as_str().unwrap_or("").to_string(),
            magic: v["magic"].as_u64().unwrap_or(0),
            src_system: v["srcSystem"].as_u64().unwrap_or(0),
            src_component: v["srcComponent"].as_u64().unwrap_or(0),
            fields: v["fields"].clone(),
        });
    }
    (msgs, errors)
}

/// Harness event lines of one kind, split into fields after the kind.
pub fn events<'a>(stdout: &'a str, kind: &str) -> Vec<Vec<&'a str>> {
    stdout
        .lines()
        .filter_map(|l| {
            let mut it = l.split_whitespace();
            (it.next() == Some(kind)).then(|| it.collect())
        })
        .collect()
}

pub mod nmea;

use homeward_firmware::guidance::Waypoint;
use homeward_firmware::params::{Param, Params};
use homeward_firmware::storage::{self, MissionWriter, RamEeprom};

/// An EEPROM image as the firmware writes it (built with the firmware's own storage code,
/// whose format the host tests pin), for `--eeprom-in`.
pub fn eeprom_image(params: &Params, home: Option<Waypoint>, mission: &[Waypoint]) -> RamEeprom {
    let mut e = RamEeprom::default();
    storage::save_params(&mut e, params);
    if let Some(h) = home {
        storage::save_home(&mut e, &h);
    }
    if !mission.is_empty() {
        let active = storage::load_mission(&mut e);
        let w = MissionWriter::begin(&mut e, &active, mission.len()).expect("mission fits");
        for (i, wp) in mission.iter().enumerate() {
            w.write_item(&mut e, i, wp);
        }
        w.commit(&mut e);
    }
    e
}

/// The signing key the emulated vehicles are given at the bench (and pymavlink signs with).
pub const SIGNING_KEY: [u8; 32] = *b"bench key of the emulator tests!";

pub fn signing_key_hex() -> String {
    SIGNING_KEY.iter().map(|b| format!("{b:02x}")).collect()
}

/// Writes the EEPROM image of a fresh vehicle whose key was set at the bench; returns its path.
pub fn keyed_eeprom(dir: &Path) -> String {
    let mut e = RamEeprom::default();
    storage::save_signing_key(&mut e, &SIGNING_KEY);
    let path = dir.join("keyed-eeprom.bin");
    std::fs::write(&path, e.0).expect("write EEPROM image");
    path.to_string_lossy().into_owned()
}

/// Parameters that squeeze a whole flight into a minute of simulated time.
pub fn quick_flight_params() -> Params {
    let mut p = Params::defaults();
    for (param, v) in [
        (Param::LaunchClimbM, 50.0),
        (Param::CutAltM, 600.0),
        (Param::BurstS, 2.0),
        (Param::DeployAltM, 500.0),
        (Param::DeploySettleS, 1.0),
        (Param::FinalAglM, 0.0),
        // The thesis's seek law on the target leg: these flights check its steering.
        (Param::GuideMode, 0.0),
    ] {
        p.set(param, v).expect("within limits");
    }
    p
}

/// Pulse widths seen on the servo pin: (time s, width µs) at each change.
pub fn pwm_changes(stdout: &str) -> Vec<(f64, i64)> {
    events(stdout, "pwm")
        .iter()
        .map(|f| {
            (
                f[0].parse::<f64>().unwrap_or(f64::NAN) / 1e6,
                f[1].parse().unwrap_or(-1),
            )
        })
        .collect()
}

/// The pulse width in force at simulated time `t_s`.
pub fn pwm_at(stdout: &str, t_s: f64) -> i64 {
    pwm_changes(stdout)
        .iter()
        .take_while(|(t, _)| *t <= t_s)
        .last()
        .map(|&(_, us)| us)
        .unwrap_or(-1)
}

/// Edges of a relay pin ("cutdown" / "deploy"): (time s, level).
pub fn pin_edges(stdout: &str, name: &str) -> Vec<(f64, u8)> {
    events(stdout, "pin")
        .iter()
        .filter(|f| f[0] == name)
        .map(|f| {
            (
                f[1].parse::<f64>().unwrap_or(f64::NAN) / 1e6,
                f[2].parse().unwrap_or(9),
            )
        })
        .collect()
}

/// Status texts pymavlink decoded, with their times.
pub fn status_texts(msgs: &[Decoded]) -> Vec<(f64, String)> {
    msgs.iter()
        .filter(|m| m.kind == "STATUSTEXT")
        .map(|m| {
            (
                m.t_us / 1e6,
                m.fields["text"]
                    .as_str()
                    .unwrap_or("")
                    .trim_end_matches('\0')
                    .to_string(),
            )
        })
        .collect()
}

/// Writes `contents` to `dir/name` and returns the path as a string for harness arguments.
pub fn write_file(dir: &std::path::Path, name: &str, contents: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, contents).expect("write scratch file");
    p.to_string_lossy().into_owned()
}

/// (flash, static SRAM) in bytes from avr-size: text + data live in flash, data + bss in SRAM.
pub fn avr_sizes(chip: &str) -> (u64, u64) {
    let out = Command::new("avr-size")
        .arg(elf(chip))
        .output()
        .expect("run avr-size (binutils-avr)");
    let text = String::from_utf8_lossy(&out.stdout);
    let row: Vec<u64> = text
        .lines()
        .nth(1)
        .expect("avr-size prints a row")
        .split_whitespace()
        .take(3)
        .map(|v| v.parse().expect("numeric size"))
        .collect();
    (row[0] + row[1], row[1] + row[2])
}

/// Most stack bytes the firmware used during a harness run (its `end` line).
pub fn stack_peak(stdout: &str) -> u64 {
    events(stdout, "end")
        .last()
        .and_then(|f| f.iter().find_map(|kv| kv.strip_prefix("stack_peak=")))
        .and_then(|v| v.parse().ok())
        .expect("harness end line with stack_peak")
}
