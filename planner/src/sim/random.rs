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

/// Standard normal (one of a Marsaglia polar pair).
pub fn normal(rng: &mut impl RngCore) -> f64 {
    normal_pair(rng).0
}

/// Two independent standard normals (Marsaglia's polar method: no trigonometry, which
/// matters in the GPS model's inner loop).
pub fn normal_pair(rng: &mut impl RngCore) -> (f64, f64) {
    loop {
        let x = 2.0 * unit(rng) - 1.0;
        let y = 2.0 * unit(rng) - 1.0;
        let r2 = x * x + y * y;
        if r2 > 0.0 && r2 < 1.0 {
            let k = (-2.0 * r2.ln() / r2).sqrt();
            return (x * k, y * k);
        }
    }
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
    fn the_two_normals_of_a_pair_are_uncorrelated() {
        let mut rng = run_rng(2, 0);
        let n = 200_000;
        let c = (0..n)
            .map(|_| {
                let (a, b) = normal_pair(&mut rng);
                a * b
            })
            .sum::<f64>()
            / n as f64;
        assert!(c.abs() < 0.01, "{c}");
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
