//! ArduPilot Mega board wiring: which USART is which, and the adapters from the HAL to the
//! library's `Eeprom` and `Sink` traits. Pins are in `hal::pins` / `hal::servo`.

use homeward_firmware::link::Sink;
use homeward_firmware::storage::Eeprom;

use crate::hal;

/// MAVLink link on USART0 (FTDI header / telemetry radio default).
pub const LINK_BAUD: u32 = 57_600;
/// NMEA GPS on USART1 (Garmin GPS 18 and EM-406A default, thesis §5.4).
pub const GPS_BAUD: u32 = 4_800;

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
