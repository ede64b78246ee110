//! Issue 5's hard budgets on the ATmega1280 build: flash ≤ 64 KiB, static SRAM ≤ 4 KiB and one
//! guidance step ≤ 2 ms at 16 MHz, the step timed in simavr by the firmware's PC0 marker.

mod support;

use support::*;

fn step_cycles(chip: &str) -> Vec<u64> {
    let bench = repo_root().join("firmware/sim/bench-nmea.txt");
    let stdout = run_harness(chip, 6.0, &["--gps", bench.to_str().expect("utf-8 path")]);
    let mut v: Vec<u64> = events(&stdout, "step")
        .iter()
        .map(|f| f[1].parse().expect("cycles"))
        .collect();
    v.sort_unstable();
    v
}

#[test]
fn atmega1280_build_fits_64_kib_of_flash_and_4_kib_of_static_sram() {
    let (flash, sram) = avr_sizes("atmega1280");
    println!("atmega1280: flash {flash} B, static SRAM {sram} B");
    assert!(flash <= 64 * 1024, "flash {flash} B");
    assert!(sram <= 4 * 1024, "static SRAM {sram} B");
}

#[test]
fn one_guidance_step_takes_under_2_ms_at_16_mhz_on_both_chips() {
    for chip in CHIPS {
        let steps = step_cycles(chip);
        assert!(steps.len() >= 5, "{chip}: only {} steps timed", steps.len());
        let max = *steps.last().expect("steps");
        println!(
            "{chip}: step median {} cycles, max {max} cycles",
            steps[steps.len() / 2]
        );
        assert!(
            max <= 32_000,
            "{chip}: {max} cycles = {:.3} ms",
            max as f64 / 16_000.0
        );
    }
}
