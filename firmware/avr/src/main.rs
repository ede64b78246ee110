//! Homeward autopilot on the ArduPilot Mega (ATmega2560 / ATmega1280).
//! All decisions live in `homeward-firmware`; this binary only moves bytes and pins.
#![no_std]
#![no_main]
#![feature(asm_experimental_arch, abi_avr_interrupt)]

mod hal;

use homeward_firmware::mavlink::msg::Heartbeat;
use homeward_firmware::mavlink::{
    FrameWriter, COMPONENT_ID, MAV_AUTOPILOT_GENERIC, MAV_TYPE_PARAFOIL, MAX_FRAME, SYSTEM_ID,
};

/// Link baud on USART0 (3DR radio default).
const LINK_BAUD: u32 = 57_600;

#[no_mangle]
pub extern "C" fn main() -> ! {
    hal::pins::init();
    hal::clock::init();
    hal::uart::USART0.init(LINK_BAUD);
    hal::servo::init(1500);
    hal::interrupt::enable();

    let mut writer = FrameWriter::new(SYSTEM_ID, COMPONENT_ID);
    let mut frame = [0u8; MAX_FRAME];
    let mut next_hb_ms = 0u32;
    loop {
        let now = hal::clock::now_ms();
        if now.wrapping_sub(next_hb_ms) < 0x8000_0000 {
            next_hb_ms = next_hb_ms.wrapping_add(1000);
            let hb = Heartbeat {
                custom_mode: 0,
                mav_type: MAV_TYPE_PARAFOIL,
                autopilot: MAV_AUTOPILOT_GENERIC,
                base_mode: 0,
                system_status: 3,
                mavlink_version: 3,
            };
            let n = writer.write(&hb, &mut frame);
            hal::uart::USART0.write(&frame[..n]);
        }
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
