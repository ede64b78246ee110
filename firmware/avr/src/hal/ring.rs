//! Single-producer single-consumer byte ring shared between an ISR and the main loop.

use core::cell::UnsafeCell;
use core::sync::atomic::{compiler_fence, Ordering};

/// N-byte ring (N a power of two, at most 256); indices are u8 so that reading or writing
/// one is atomic on the AVR. A full RX ring drops the new byte (the parsers resynchronise).
pub struct Ring<const N: usize> {
    buf: UnsafeCell<[u8; N]>,
    head: UnsafeCell<u8>,
    tail: UnsafeCell<u8>,
}

// SAFETY: one side only writes `head` (producer), the other only `tail` (consumer); u8 access is atomic.
unsafe impl<const N: usize> Sync for Ring<N> {}

impl<const N: usize> Ring<N> {
    const MASK: u8 = (N - 1) as u8;

    pub const fn new() -> Self {
        Ring {
            buf: UnsafeCell::new([0; N]),
            head: UnsafeCell::new(0),
            tail: UnsafeCell::new(0),
        }
    }

    /// Producer side: false when full (the byte is not stored).
    pub fn push(&self, b: u8) -> bool {
        // SAFETY: see the Sync impl.
        unsafe {
            let head = core::ptr::read_volatile(self.head.get());
            let next = head.wrapping_add(1) & Self::MASK;
            if next == core::ptr::read_volatile(self.tail.get()) {
                return false;
            }
            (*self.buf.get())[head as usize] = b;
            compiler_fence(Ordering::SeqCst);
            core::ptr::write_volatile(self.head.get(), next);
            true
        }
    }

    /// True when there is nothing to pop.
    pub fn is_empty(&self) -> bool {
        // SAFETY: see the Sync impl.
        unsafe {
            core::ptr::read_volatile(self.tail.get()) == core::ptr::read_volatile(self.head.get())
        }
    }

    /// Consumer side.
    pub fn pop(&self) -> Option<u8> {
        // SAFETY: see the Sync impl.
        unsafe {
            let tail = core::ptr::read_volatile(self.tail.get());
            if tail == core::ptr::read_volatile(self.head.get()) {
                return None;
            }
            let b = (*self.buf.get())[tail as usize];
            compiler_fence(Ordering::SeqCst);
            core::ptr::write_volatile(self.tail.get(), tail.wrapping_add(1) & Self::MASK);
            Some(b)
        }
    }
}
