//! Digital outputs: cut-down relay PA0 (Mega pin 22), deploy relay PA1 (pin 23), and the
//! step-timing marker PC0 (pin 37) that the emulator harness times in cycles. The marker is
//! kept off port B: simavr reports a PORTB write as an edge on PB5 even while Timer1 drives it.

use super::{rd, wr};

const DDRA: usize = 0x21;
const PORTA: usize = 0x22;
const DDRC: usize = 0x27;
const PORTC: usize = 0x28;

const CUTDOWN_BIT: u8 = 1 << 0;
const DEPLOY_BIT: u8 = 1 << 1;
const MARKER_BIT: u8 = 1 << 0;

pub fn init() {
    wr(PORTA, rd(PORTA) & !(CUTDOWN_BIT | DEPLOY_BIT));
    wr(DDRA, rd(DDRA) | CUTDOWN_BIT | DEPLOY_BIT);
    wr(PORTC, rd(PORTC) & !MARKER_BIT);
    wr(DDRC, rd(DDRC) | MARKER_BIT);
}

fn set(port: usize, bit: u8, on: bool) {
    let v = rd(port);
    wr(port, if on { v | bit } else { v & !bit });
}

pub fn set_cutdown(on: bool) {
    set(PORTA, CUTDOWN_BIT, on);
}

pub fn set_deploy(on: bool) {
    set(PORTA, DEPLOY_BIT, on);
}

/// High for exactly the duration of one guidance step.
#[inline(always)]
pub fn set_marker(on: bool) {
    set(PORTC, MARKER_BIT, on);
}
