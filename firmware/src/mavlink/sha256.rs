//! SHA-256 (FIPS 180-4) for MAVLink 2 signing. Hand-written because the vehicle is `no_std`
//! on an 8-bit core: the usual crates pull in tables and block buffers sized for 64-bit hosts,
//! and we need a compression that can stop after any round, so that a signature check is
//! spread over main-loop turns and never delays a guidance step.

/// The round constants. On the AVR they stay in flash (`.progmem.data`, read with `lpm` by
/// [`k`]): as an ordinary constant the start-up code would copy all 256 bytes into the 4 KiB
/// of SRAM.
#[cfg_attr(target_arch = "avr", link_section = ".progmem.data")]
static K: [u32; 64] = [
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2,
];

/// Round constant `t` (< 64).
#[inline(always)]
fn k(t: usize) -> u32 {
    #[cfg(target_arch = "avr")]
    {
        // Flash byte address of K[t]: the linker puts .progmem first in flash, below 64 KiB,
        // so a 16-bit Z and plain `lpm` reach it on both chips (no RAMPZ / `elpm`).
        let addr = (core::ptr::addr_of!(K) as usize + 4 * (t % 64)) as u16;
        let (b0, b1, b2, b3): (u8, u8, u8, u8);
        // SAFETY: reads four bytes of program memory inside K (t % 64 keeps them in it);
        // writes nothing but the four outputs and Z, declared as clobbered.
        unsafe {
            core::arch::asm!(
                "lpm {0}, Z+",
                "lpm {1}, Z+",
                "lpm {2}, Z+",
                "lpm {3}, Z+",
                out(reg) b0,
                out(reg) b1,
                out(reg) b2,
                out(reg) b3,
                inout("Z") addr => _,
                options(pure, readonly, nostack, preserves_flags),
            );
        }
        u32::from_le_bytes([b0, b1, b2, b3])
    }
    #[cfg(not(target_arch = "avr"))]
    {
        K[t]
    }
}

const H0: [u32; 8] = [
    0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19,
];

/// Bytes of a padded message of `len` bytes: a multiple of the 64-byte block.
pub const fn padded_len(len: usize) -> usize {
    (len + 9).div_ceil(64) * 64
}

/// Byte `i` of the padded message (0x80, zeros, the bit length big-endian after the message).
fn padded(i: usize, len: usize, byte: &impl Fn(usize) -> u8) -> u8 {
    let end = padded_len(len);
    if i < len {
        byte(i)
    } else if i == len {
        0x80
    } else if i >= end - 8 {
        ((len as u64 * 8) >> (8 * (end - 1 - i))) as u8
    } else {
        0
    }
}

/// A hash of a message read byte by byte from a function (so the AVR keeps no copy of it),
/// advanced a few rounds at a time.
#[derive(Clone, Debug)]
pub struct Sha256 {
    h: [u32; 8],
    v: [u32; 8],
    /// The last 16 words of the message schedule (a ring: W[t] lives at t % 16).
    w: [u32; 16],
    block: usize,
    round: u8,
}

impl Default for Sha256 {
    fn default() -> Self {
        Self::new()
    }
}

impl Sha256 {
    pub const fn new() -> Self {
        Sha256 {
            h: H0,
            v: [0; 8],
            w: [0; 16],
            block: 0,
            round: 0,
        }
    }

    /// An all-zero state to park in a static (.bss, not .data); `reset` before use.
    pub const fn parked() -> Self {
        Sha256 {
            h: [0; 8],
            v: [0; 8],
            w: [0; 16],
            block: 0,
            round: 0,
        }
    }

    /// Starts over (in place: no 130-byte temporary on the AVR's stack).
    pub fn reset(&mut self) {
        self.h = H0;
        self.block = 0;
        self.round = 0;
    }

    /// Runs up to `rounds` compression rounds over the `len`-byte message whose byte `i` is
    /// `byte(i)`; true once the hash is done.
    pub fn run(&mut self, len: usize, byte: impl Fn(usize) -> u8, mut rounds: u8) -> bool {
        let blocks = padded_len(len) / 64;
        while rounds > 0 && self.block < blocks {
            let t = self.round as usize;
            if t == 0 {
                self.v = self.h;
            }
            let wt = if t < 16 {
                let o = self.block * 64 + 4 * t;
                let b = |k| padded(o + k, len, &byte);
                u32::from_be_bytes([b(0), b(1), b(2), b(3)])
            } else {
                let w15 = self.w[(t - 15) % 16];
                let w2 = self.w[(t - 2) % 16];
                let s0 = w15.rotate_right(7) ^ w15.rotate_right(18) ^ (w15 >> 3);
                let s1 = w2.rotate_right(17) ^ w2.rotate_right(19) ^ (w2 >> 10);
                self.w[t % 16]
                    .wrapping_add(s0)
                    .wrapping_add(self.w[(t - 7) % 16])
                    .wrapping_add(s1)
            };
            self.w[t % 16] = wt;
            let [a, b, c, d, e, f, g, h] = self.v;
            let s1 = e.rotate_right(6) ^ e.rotate_right(11) ^ e.rotate_right(25);
            let ch = (e & f) ^ (!e & g);
            let t1 = h
                .wrapping_add(s1)
                .wrapping_add(ch)
                .wrapping_add(k(t))
                .wrapping_add(wt);
            let s0 = a.rotate_right(2) ^ a.rotate_right(13) ^ a.rotate_right(22);
            let maj = (a & b) ^ (a & c) ^ (b & c);
            let t2 = s0.wrapping_add(maj);
            self.v = [t1.wrapping_add(t2), a, b, c, d.wrapping_add(t1), e, f, g];
            rounds -= 1;
            self.round += 1;
            if self.round == 64 {
                for (h, v) in self.h.iter_mut().zip(self.v) {
                    *h = h.wrapping_add(v);
                }
                self.round = 0;
                self.block += 1;
            }
        }
        self.block == blocks
    }

    /// The first `N` bytes of the digest (valid once `run` returned true).
    pub fn digest<const N: usize>(&self) -> [u8; N] {
        core::array::from_fn(|i| (self.h[i / 4] >> (24 - 8 * (i % 4))) as u8)
    }
}

/// SHA-256 of `msg` in one go.
pub fn sha256(msg: &[u8]) -> [u8; 32] {
    let mut s = Sha256::new();
    while !s.run(msg.len(), |i| msg[i], 64) {}
    s.digest()
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec;

    fn hex(b: &[u8]) -> std::string::String {
        b.iter().map(|x| std::format!("{x:02x}")).collect()
    }

    #[test]
    fn matches_the_fips_180_2_and_nist_example_vectors() {
        assert_eq!(
            hex(&sha256(b"")),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
        assert_eq!(
            hex(&sha256(b"abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        // Two blocks: 56 bytes, so the length no longer fits after the 0x80.
        assert_eq!(
            hex(&sha256(
                b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"
            )),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
        );
        let million_a = vec![b'a'; 1_000_000];
        assert_eq!(
            hex(&sha256(&million_a)),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"
        );
    }

    #[test]
    fn a_hash_run_a_few_rounds_at_a_time_equals_one_run_in_a_go() {
        let msg: std::vec::Vec<u8> = (0..107u8).collect();
        let mut s = Sha256::new();
        let mut turns = 0;
        while !s.run(msg.len(), |i| msg[i], 5) {
            turns += 1;
        }
        assert_eq!(turns, 2 * 64 / 5);
        assert_eq!(s.digest::<32>(), sha256(&msg));
    }
}
