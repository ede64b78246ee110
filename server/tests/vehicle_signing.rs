//! `homeward vehicle setup-signing` (issue 16 item 8), the bench step of MAVLink signing, run
//! as the real binary against the firmware's autopilot (host build) on a pseudo-terminal.

mod support;

use std::path::Path;
use std::process::{Command, Output};

use homeward_firmware::phase::Phase;
use homeward_firmware::storage::load_signing_key;
use homeward_server::vehicle::VirtualVehicle;
use support::vehicle::LossyVehicle;

fn setup_signing(device: &str, data_dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_homeward"))
        .args([
            "vehicle",
            "setup-signing",
            "--device",
            device,
            "--baud",
            "57600",
        ])
        .arg("--data-dir")
        .arg(data_dir)
        .output()
        .expect("run homeward vehicle setup-signing")
}

fn stored_key(v: &LossyVehicle) -> Option<[u8; 32]> {
    let mut eeprom = v.vehicle.lock().unwrap().eeprom().clone();
    load_signing_key(&mut eeprom)
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn a_fresh_vehicle_takes_the_data_folders_key_and_then_obeys_only_signed_commands() {
    let dir = tempfile::tempdir().unwrap();
    let vehicle = LossyVehicle::start_with(VirtualVehicle::default(), 0.0, 1);
    assert_eq!(stored_key(&vehicle), None);
    let out = setup_signing(&vehicle.path, dir.path());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    // The folder had no key: the command made one, and that one is in the vehicle.
    assert!(stdout.contains("new signing key"), "{stdout}");
    let file = std::fs::read_to_string(dir.path().join(homeward_server::signing::KEY_FILE))
        .expect("the key file");
    let key = homeward_server::signing::parse_key(file.trim()).expect("64 hex digits");
    assert_eq!(stored_key(&vehicle), Some(key));
    assert!(
        stdout.contains("a signed command was obeyed, the same command unsigned was ignored"),
        "{stdout}"
    );
    // The key's holder may set it again (a second run at the bench passes).
    let again = setup_signing(&vehicle.path, dir.path());
    assert!(again.status.success(), "{}", text(&again.stderr));
    assert!(!text(&again.stdout).contains("new signing key"));
    assert_eq!(stored_key(&vehicle), Some(key));
}

#[test]
fn a_vehicle_holding_another_key_keeps_it() {
    let dir = tempfile::tempdir().unwrap();
    let theirs = [7u8; 32];
    let vehicle = LossyVehicle::start_with(VirtualVehicle::with_key(&theirs), 0.0, 1);
    let out = setup_signing(&vehicle.path, dir.path());
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(stderr.contains("holds another key"), "{stderr}");
    assert_eq!(stored_key(&vehicle), Some(theirs));
}

#[test]
fn a_vehicle_past_prelaunch_is_not_given_a_key() {
    let dir = tempfile::tempdir().unwrap();
    let mut flying = VirtualVehicle::default();
    assert!(flying.ap.command_cutdown(0), "cut-down leaves PRELAUNCH");
    assert_ne!(flying.ap.phase(), Phase::Prelaunch);
    let vehicle = LossyVehicle::start_with(flying, 0.0, 1);
    let out = setup_signing(&vehicle.path, dir.path());
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(stderr.contains("only in PRELAUNCH"), "{stderr}");
    assert_eq!(stored_key(&vehicle), None);
}

#[test]
fn no_vehicle_on_the_device_is_said_so() {
    let dir = tempfile::tempdir().unwrap();
    // A cable with nothing at its end: a pseudo-terminal nobody answers on.
    let silent = support::FakeSerial::new();
    let out = setup_signing(&silent.path, dir.path());
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(stderr.contains("no HEARTBEAT"), "{stderr}");
}
