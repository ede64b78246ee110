//! CRC-16/MCRF4XX ("X.25" in the MAVLink docs): the checksum every MAVLink frame carries.

/// Running CRC-16/MCRF4XX (poly 0x1021 reflected, init 0xFFFF, no final xor).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Crc16(u16);

impl Default for Crc16 {
    fn default() -> Self {
        Self::new()
    }
}

impl Crc16 {
    pub const fn new() -> Self {
        Crc16(0xFFFF)
    }

    /// Folds one byte in (the byte-wise form from the MAVLink reference, no table: 0 B of SRAM).
    /// Never inlined: on the AVR each inlined copy costs ~40 B of flash at some twenty sites.
    #[inline(never)]
    pub fn push(&mut self, byte: u8) {
        *self = self.with(byte);
    }

    /// `push` as a `const fn`, so CRC_EXTRA is computed at compile time.
    pub const fn with(self, byte: u8) -> Self {
        let mut tmp = byte ^ (self.0 as u8);
        tmp ^= tmp << 4;
        let t = tmp as u16;
        Crc16((self.0 >> 8) ^ (t << 8) ^ (t << 3) ^ (t >> 4))
    }

    pub fn push_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.push(b);
        }
    }

    pub const fn value(self) -> u16 {
        self.0
    }
}

/// CRC of a whole buffer.
pub fn crc16(bytes: &[u8]) -> u16 {
    let mut c = Crc16::new();
    c.push_all(bytes);
    c.value()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_published_check_value_of_crc16_mcrf4xx() {
        // The catalogue check value of CRC-16/MCRF4XX over ASCII "123456789" is 0x6F91.
        assert_eq!(crc16(b"123456789"), 0x6F91);
    }

    #[test]
    fn empty_input_leaves_the_initial_value() {
        assert_eq!(crc16(&[]), 0xFFFF);
    }
}
