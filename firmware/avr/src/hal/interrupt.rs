//! Global interrupt control and critical sections.

use core::arch::asm;

const SREG: usize = 0x5F;

/// Enables interrupts.
pub fn enable() {
    // SAFETY: called once after all ISR-shared state is initialised.
    unsafe { asm!("sei") }
}

/// Runs `f` with interrupts off, restoring the previous state (so it nests).
#[inline(always)]
pub fn free<R>(f: impl FnOnce() -> R) -> R {
    let sreg = super::rd(SREG);
    // SAFETY: disabling interrupts is always sound.
    unsafe { asm!("cli") }
    let r = f();
    super::wr(SREG, sreg);
    r
}
