//! Homeward autopilot on the ArduPilot Mega (ATmega2560 / ATmega1280).
//! All decisions live in `homeward-firmware`; this binary only moves bytes, time and pins.
#![no_std]
#![no_main]
#![feature(asm_experimental_arch, abi_avr_interrupt)]

mod board;
mod hal;

use core::mem::MaybeUninit;
use core::ptr::addr_of_mut;

use homeward_firmware::autopilot::Autopilot;
use homeward_firmware::gps::GpsEvent;
use homeward_firmware::link::Link;

use board::{AvrEeprom, LinkTx, LINK_BAUD};

// Soft-float comes from avr-libc's hand-written assembly (libm.a), linked ahead of
// compiler_builtins' generic Rust versions: several times faster and smaller on an 8-bit core.
#[link(name = "m")]
extern "C" {}

/// The vehicle state lives in .bss (not on the stack) so that avr-size's static SRAM figure
/// is the real memory bill.
static mut AUTOPILOT: MaybeUninit<Autopilot> = MaybeUninit::uninit();
static mut LINK: Link = Link::new();

#[no_mangle]
pub extern "C" fn main() -> ! {
    // First: after a watchdog reset the watchdog is still on with a 16 ms timeout.
    hal::watchdog::start();
    hal::pins::init();
    hal::clock::init();
    hal::uart::USART0.init(LINK_BAUD);
    let mut ee = AvrEeprom;
    // SAFETY: main is the only user of these statics (ISRs touch only the HAL rings).
    let (ap, link) = unsafe {
        let ap = boot_into(&mut *addr_of_mut!(AUTOPILOT), &mut ee);
        (ap, &mut *addr_of_mut!(LINK))
    };
    link.load(&mut ee);
    hal::uart::USART1.init(ap.params.gps_baud());
    let mut servo_us = ap.outputs(0).servo_us;
    hal::servo::init(servo_us);
    hal::interrupt::enable();

    let mut tx = LinkTx;
    loop {
        hal::watchdog::kick();
        let now = hal::clock::now_ms();
        while let Some(b) = hal::uart::USART1.read() {
            if let Some(ev) = ap.gps_byte(b, now) {
                let accepted = matches!(ev, GpsEvent::Accepted(_));
                // PC0 brackets exactly one guidance step for the emulator's cycle count.
                hal::pins::set_marker(accepted);
                ap.on_gps_event(ev);
                hal::pins::set_marker(false);
            }
        }
        while let Some(b) = hal::uart::USART0.read() {
            link.on_byte(b, now, ap, &mut ee, &mut tx);
        }
        // A signature check runs a few SHA-256 rounds per turn, after the GPS bytes; PC1
        // brackets each turn's share for the emulator's cycle count.
        if link.busy() {
            hal::pins::set_check_marker(true);
            link.check_turn();
            hal::pins::set_check_marker(false);
            link.act(now, ap, &mut ee, &mut tx);
        }
        if ap.plan_pending() {
            // The rest of the fix's work (estimates, terminal re-plan), after its servo is
            // set: PC0 brackets it too, so the emulator times it as a step of its own.
            hal::pins::set_marker(true);
            ap.plan();
            hal::pins::set_marker(false);
        }
        let out = ap.tick(now, &mut ee);
        if out.servo_us != servo_us {
            servo_us = out.servo_us;
            hal::servo::set_pulse_us(servo_us);
        }
        hal::pins::set_cutdown(out.cutdown_relay);
        hal::pins::set_deploy(out.deploy_relay);
        link.tick(now, ap, &mut tx);
        // Idle until the next byte or the 1 ms clock tick (unless a signature check is
        // running): saves power, and lets the emulator skip the idle cycles.
        let busy = link.busy();
        hal::interrupt::idle_unless(|| {
            busy || hal::uart::USART0.has_input() || hal::uart::USART1.has_input()
        });
    }
}

/// Boots the autopilot into its static. Not inlined, so that the boot-time temporaries
/// (a whole Autopilot and Mission by value) live in this frame and are released on return
/// instead of staying reserved in main's frame for ever.
#[inline(never)]
fn boot_into(
    slot: &'static mut MaybeUninit<Autopilot>,
    ee: &mut AvrEeprom,
) -> &'static mut Autopilot {
    slot.write(Autopilot::boot(ee))
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // Fail safe: servo to neutral, relays off, stop.
    hal::servo::set_pulse_us(1500);
    hal::pins::set_cutdown(false);
    hal::pins::set_deploy(false);
    loop {}
}
