//! ArduPilot Mega board wiring: which USART is which, and the adapters from the HAL to the
//! library's `Eeprom` and `Sink` traits. Pins are in `hal::pins` / `hal::servo`.

use homeward_firmware::link::Sink;
use homeward_firmware::storage::Eeprom;

use crate::hal;

/// MAVLink link on USART0 (FTDI header / telemetry radio default).
pub const LINK_BAUD: u32 = 57_600;
// The GPS on USART1 runs at the GPS_BAUD parameter (4800 or 9600), read at boot.

/// The on-chip EEPROM.
pub struct AvrEeprom;

impl Eeprom for AvrEeprom {
    fn read(&mut self, addr: u16) -> u8 {
        hal::eeprom::read(addr)
    }
    fn write(&mut self, addr: u16, value: u8) {
        hal::eeprom::write(addr, value)
    }
}

/// Frames to the USART0 transmit ring.
pub struct LinkTx;

impl Sink for LinkTx {
    fn send(&mut self, frame: &[u8]) {
        hal::uart::USART0.write(frame);
    }
}
