//! Seeded random draws for the simulator. Every run owns its generator, seeded from
//! (ensemble seed, run index), so results never depend on which thread ran what.

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// The generator of run `run` in the ensemble seeded with `seed` (its own ChaCha stream).
pub fn run_rng(seed: u64, run: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(run);
    rng
}

/// Uniform in [0, 1).
pub fn unit(rng: &mut impl RngCore) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Uniform in [lo, hi).
pub fn uniform(rng: &mut impl RngCore, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * unit(rng)
}

/// Standard normal (Box–Muller).
pub fn normal(rng: &mut impl RngCore) -> f64 {
    let u1 = 1.0 - unit(rng); // (0, 1]: ln is finite
    let u2 = unit(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A point uniformly distributed in a disc of `radius`: (north, east).
pub fn in_disc(rng: &mut impl RngCore, radius: f64) -> (f64, f64) {
    let r = radius * unit(rng).sqrt();
    let a = std::f64::consts::TAU * unit(rng);
    (r * a.cos(), r * a.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_and_run_give_the_same_draws_and_runs_differ() {
        let a: Vec<f64> = (0..4).map(|_| unit(&mut run_rng(7, 3))).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        assert_ne!(unit(&mut run_rng(7, 3)), unit(&mut run_rng(7, 4)));
    }

    #[test]
    fn normal_draws_have_zero_mean_and_unit_variance() {
        let mut rng = run_rng(1, 0);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| normal(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.01);
    }
}
