//! Single-precision sin/cos, atan2 and sqrt small enough for the AVR: short polynomials after
//! range reduction, accurate to ~1e-6 rad, with no f64 soft-float (the `libm` crate's f32
//! trig promotes to f64 and costs ~15 KiB of flash there).

use core::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// π/2 split in two so that x − k·π/2 keeps its low bits.
const PIO2_HI: f32 = 1.570_796_4;
const PIO2_LO: f32 = -4.371_139e-8;
const TAN_PI_8: f32 = 0.414_213_57;

/// (sin x, cos x) for |x| up to a few thousand radians.
pub fn sin_cos(x: f32) -> (f32, f32) {
    // Most calls (latitudes, half-differences) are already within ±π/4: skip the reduction.
    let (k, r) = if x.abs() <= FRAC_PI_4 {
        (0, x)
    } else {
        let k = (x * (2.0 / PI) + if x >= 0.0 { 0.5 } else { -0.5 }) as i32;
        let kf = k as f32;
        (k, (x - kf * PIO2_HI) - kf * PIO2_LO)
    };
    let r2 = r * r;
    // Taylor terms to r^7 / r^8: the first dropped term is < 3e-7 on |r| <= π/4.
    let s = r * (1.0 + r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0))));
    let c = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40320.0))));
    match k & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// atan on |u| <= tan(π/8): odd series to u^11 (first dropped term < 1e-6).
fn atan_small(u: f32) -> f32 {
    let u2 = u * u;
    u * (1.0
        + u2 * (-1.0 / 3.0
            + u2 * (1.0 / 5.0 + u2 * (-1.0 / 7.0 + u2 * (1.0 / 9.0 + u2 * (-1.0 / 11.0))))))
}

/// atan on [0, 1], folding (tan π/8, 1] onto the small range with atan t = π/4 + atan((t−1)/(t+1)).
fn atan_unit(t: f32) -> f32 {
    if t > TAN_PI_8 {
        FRAC_PI_4 + atan_small((t - 1.0) / (t + 1.0))
    } else {
        atan_small(t)
    }
}

/// Four-quadrant arctangent in (−π, π]; atan2(0, 0) = 0.
pub fn atan2(y: f32, x: f32) -> f32 {
    let (ax, ay) = (x.abs(), y.abs());
    if ax == 0.0 && ay == 0.0 {
        return 0.0;
    }
    let mut a = if ax >= ay {
        atan_unit(ay / ax)
    } else {
        FRAC_PI_2 - atan_unit(ax / ay)
    };
    if x < 0.0 {
        a = PI - a;
    }
    if y < 0.0 {
        -a
    } else {
        a
    }
}

/// Square root by two Newton steps from the exponent-halving bit trick (initial error < 4 %,
/// then 7e-4, then < 3e-7); 0 for x <= 0.
pub fn sqrt(x: f32) -> f32 {
    if x <= 0.0 || x.is_nan() {
        return 0.0;
    }
    if x.is_infinite() {
        return x;
    }
    let mut g = f32::from_bits(0x1FBD_1DF5 + (x.to_bits() >> 1));
    for _ in 0..2 {
        g = 0.5 * (g + x / g);
    }
    g
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    #[test]
    fn sine_and_cosine_match_the_reference_over_several_turns() {
        let mut x = -20.0f64;
        while x < 20.0 {
            let (s, c) = sin_cos(x as f32);
            assert!((s as f64 - x.sin()).abs() < 2e-6, "sin({x})");
            assert!((c as f64 - x.cos()).abs() < 2e-6, "cos({x})");
            x += 0.013;
        }
    }

    #[test]
    fn atan2_matches_the_reference_in_all_four_quadrants() {
        for i in 0..720 {
            let a = (i as f64).to_radians() * 0.5 - std::f64::consts::PI + 1e-3;
            for r in [1e-4f64, 1.0, 3e4] {
                let (y, x) = (r * a.sin(), r * a.cos());
                let got = atan2(y as f32, x as f32) as f64;
                assert!((got - y.atan2(x)).abs() < 2e-6, "atan2({y}, {x})");
            }
        }
    }

    #[test]
    fn atan2_of_the_axes_is_exact_quarter_turns() {
        assert_eq!(atan2(0.0, 1.0), 0.0);
        assert_eq!(atan2(1.0, 0.0), FRAC_PI_2);
        assert_eq!(atan2(0.0, -1.0), PI);
        assert_eq!(atan2(-1.0, 0.0), -FRAC_PI_2);
        assert_eq!(atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn square_root_is_accurate_to_single_precision() {
        for x in [1e-12f32, 2e-6, 0.25, 2.0, 10.0, 12345.0, 4e9] {
            let rel = (sqrt(x) as f64 - (x as f64).sqrt()).abs() / (x as f64).sqrt();
            assert!(rel < 1e-6, "sqrt({x}) rel error {rel}");
        }
        assert_eq!(sqrt(0.0), 0.0);
        assert_eq!(sqrt(-1.0), 0.0);
    }
}
