//! The errors a run's wind carries beyond the thesis's bias and rotation: a forecast error
//! that varies with height, and Dryden turbulence in time. Each run draws its own.
//!
//! Forecast error: each horizontal component is a first-order Gauss–Markov process in
//! height (exponential autocorrelation e^(−Δz/L), so a vertical spectrum ∝ 1/(1 + (kL)²):
//! flat above L, falling as k⁻² below it, near the k⁻²…k⁻³ measured for the mesoscale
//! vertical spectrum of horizontal wind).
//!
//! Turbulence: the Dryden form of MIL-F-8785C (first-order, longitudinal filter on both
//! horizontal axes, frozen turbulence passed at the vehicle's true airspeed: correlation
//! time L/V). Below 1000 ft σ = 0.1·W20 / (0.177 + 0.000823 h)^0.4 and
//! L = h / (0.177 + 0.000823 h)^1.2 (h in ft); above 2000 ft σ is the `aloft` value,
//! L = 1750 ft; linear between; σ tapers to a third of `aloft` from 10 km to 15 km (the
//! stratosphere is calm).

use super::kinematic::DensityBand;
use super::perturbed_wind::PerturbedWind;
use super::random::{normal, normal_pair};
use crate::geo::{LocalFrame, Ne};
use crate::units::M_PER_FT;
use crate::wind::{Wind, WindField, WindProfile};
use rand_chacha::ChaCha8Rng;
use rand_core::RngCore;
use std::cell::{Cell, RefCell};

/// A forecast-error profile from `bottom_m` to `top_m`: per-component σ and vertical
/// correlation length `length_m` (see the module documentation). Empty when σ is 0.
pub fn forecast_error_profile(
    rng: &mut impl RngCore,
    sigma_mps: f64,
    length_m: f64,
    bottom_m: f64,
    top_m: f64,
) -> WindProfile {
    if sigma_mps <= 0.0 || top_m <= bottom_m {
        return WindProfile::default();
    }
    // Ten levels per correlation length resolve the process; the profile interpolates.
    let dz = (length_m / 10.0).clamp(25.0, 250.0);
    let phi = (-dz / length_m.max(1.0)).exp();
    let k = (1.0 - phi * phi).sqrt();
    let (n0, n1) = normal_pair(rng);
    let (mut e, mut n) = (sigma_mps * n0, sigma_mps * n1);
    let levels = ((top_m - bottom_m) / dz).ceil() as usize;
    let mut out = Vec::with_capacity(levels + 1);
    for i in 0..=levels {
        out.push((
            bottom_m + i as f64 * dz,
            Wind {
                east_mps: e,
                north_mps: n,
            },
        ));
        let (a, b) = normal_pair(rng);
        e = phi * e + k * sigma_mps * a;
        n = phi * n + k * sigma_mps * b;
    }
    WindProfile::new(out)
}

/// Turbulence intensity for the Dryden model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Turbulence {
    /// Wind speed at 20 ft that sets the low-altitude intensity, m/s.
    pub w20_mps: f64,
    /// σ per horizontal axis above 2000 ft, m/s.
    pub aloft_sigma_mps: f64,
}

impl Turbulence {
    /// MIL-F-8785C "light": W20 = 15 kt; aloft 1 m/s (between its light and moderate
    /// high-altitude intensities at the heights a parafoil flies).
    pub fn light() -> Self {
        Self {
            w20_mps: 15.0 * 1852.0 / 3600.0,
            aloft_sigma_mps: 1.0,
        }
    }

    /// σ (m/s) and length scale (m) at a height above ground.
    pub fn sigma_and_length(&self, agl_m: f64) -> (f64, f64) {
        let low = |h_ft: f64| {
            let h = h_ft.max(10.0);
            let d = 0.177 + 0.000823 * h;
            (0.1 * self.w20_mps / d.powf(0.4), h / d.powf(1.2) * M_PER_FT)
        };
        let aloft = |agl_m: f64| {
            let taper = ((agl_m - 10_000.0) / 5_000.0).clamp(0.0, 1.0);
            (
                self.aloft_sigma_mps * (1.0 - taper * 2.0 / 3.0),
                1750.0 * M_PER_FT,
            )
        };
        let h_ft = agl_m / M_PER_FT;
        if h_ft <= 1000.0 {
            low(h_ft)
        } else if h_ft >= 2000.0 {
            aloft(agl_m)
        } else {
            let (s0, l0) = low(1000.0);
            let (s1, l1) = aloft(2000.0 * M_PER_FT);
            let f = (h_ft - 1000.0) / 1000.0;
            (s0 + (s1 - s0) * f, l0 + (l1 - l0) * f)
        }
    }
}

/// Interval of the turbulence samples, s; wind in between is interpolated.
const GUST_STEP_S: f64 = 0.5;

/// The unit-variance Dryden processes of one run, sampled every [`GUST_STEP_S`] as the
/// run's clock reaches them (the runs ask in increasing time; an earlier time gets the
/// current interval).
struct GustState {
    rng: ChaCha8Rng,
    /// The true-airspeed factor at the vehicle's height, from a band as in the kinematic
    /// model (the US76 density at every sample cost about a tenth of a run's time).
    tas_factor: DensityBand,
    t0_s: f64,
    x0: (f64, f64),
    x1: (f64, f64),
}

/// Dryden gusts for one run.
pub struct DrydenGusts {
    pub turbulence: Turbulence,
    pub ground_alt_m: f64,
    /// Equivalent airspeed of the vehicle: the true airspeed sets the correlation time.
    pub eas_mps: f64,
    state: RefCell<GustState>,
}

impl DrydenGusts {
    pub fn new(
        turbulence: Turbulence,
        ground_alt_m: f64,
        eas_mps: f64,
        mut rng: ChaCha8Rng,
    ) -> Self {
        let x0 = (normal(&mut rng), normal(&mut rng));
        let x1 = x0;
        Self {
            turbulence,
            ground_alt_m,
            eas_mps,
            state: RefCell::new(GustState {
                rng,
                tas_factor: DensityBand::around(ground_alt_m),
                t0_s: f64::NEG_INFINITY,
                x0,
                x1,
            }),
        }
    }

    /// The gust at `t_s` and altitude `alt_m`.
    pub fn at(&self, t_s: f64, alt_m: f64) -> Wind {
        let agl = (alt_m - self.ground_alt_m).max(0.0);
        let (sigma, length) = self.turbulence.sigma_and_length(agl);
        let mut s = self.state.borrow_mut();
        if s.t0_s == f64::NEG_INFINITY {
            s.t0_s = t_s;
        }
        if t_s >= s.t0_s + GUST_STEP_S {
            let tas = self.eas_mps * s.tas_factor.factor(alt_m);
            let phi = (-GUST_STEP_S * tas.max(1.0) / length).exp();
            let k = (1.0 - phi * phi).sqrt();
            while t_s >= s.t0_s + GUST_STEP_S {
                let (a, b) = normal_pair(&mut s.rng);
                s.x0 = s.x1;
                s.x1 = (phi * s.x1.0 + k * a, phi * s.x1.1 + k * b);
                s.t0_s += GUST_STEP_S;
            }
        }
        let f = ((t_s - s.t0_s) / GUST_STEP_S).clamp(0.0, 1.0);
        Wind {
            east_mps: sigma * (s.x0.0 + (s.x1.0 - s.x0.0) * f),
            north_mps: sigma * (s.x0.1 + (s.x1.1 - s.x0.1) * f),
        }
    }
}

/// The wind one run flies: a base field (forecast or measured truth), the thesis's bias
/// and rotation, a height-varying forecast error and Dryden gusts.
pub struct RunWind<'a, W: ?Sized> {
    pub perturbed: PerturbedWind<'a, W>,
    pub error: WindProfile,
    pub gusts: Option<DrydenGusts>,
    /// The base field when it is a profile, looked up from the levels of the last step.
    base_profile: Option<&'a WindProfile>,
    base_near: Cell<usize>,
    error_near: Cell<usize>,
}

impl<'a, W: WindField + ?Sized> RunWind<'a, W> {
    pub fn new(
        perturbed: PerturbedWind<'a, W>,
        error: WindProfile,
        gusts: Option<DrydenGusts>,
    ) -> Self {
        Self {
            base_profile: perturbed.base.as_profile(),
            perturbed,
            error,
            gusts,
            base_near: Cell::new(0),
            error_near: Cell::new(0),
        }
    }

    /// The perturbed base wind plus the drawn errors at `t_s`, `alt_m`.
    fn with_errors(&self, t_s: f64, alt_m: f64, base: impl FnOnce() -> Wind) -> Wind {
        let base = match self.base_profile {
            Some(p) => p.at_alt_near(alt_m, &self.base_near),
            None => base(),
        };
        let mut w = self.perturbed.perturb(base);
        if !self.error.is_empty() {
            let e = self.error.at_alt_near(alt_m, &self.error_near);
            w.east_mps += e.east_mps;
            w.north_mps += e.north_mps;
        }
        if let Some(g) = &self.gusts {
            let e = g.at(t_s, alt_m);
            w.east_mps += e.east_mps;
            w.north_mps += e.north_mps;
        }
        w
    }
}

impl<W: WindField + ?Sized> WindField for RunWind<'_, W> {
    fn wind_at(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind {
        self.with_errors(t_s, alt_m, || {
            self.perturbed.base.wind_at(t_s, lat_deg, lon_deg, alt_m)
        })
    }

    fn wind_at_local(&self, t_s: f64, frame: &LocalFrame, ne: Ne, alt_m: f64) -> Wind {
        self.with_errors(t_s, alt_m, || {
            self.perturbed.base.wind_at_local(t_s, frame, ne, alt_m)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::random::run_rng;

    #[test]
    fn forecast_error_has_its_sigma_and_decorrelates_over_its_length() {
        let (sigma, length) = (2.0, 1000.0);
        let (mut var, mut cov_l, mut cov_4l, mut n) = (0.0, 0.0, 0.0, 0.0);
        for run in 0..400 {
            let p = forecast_error_profile(&mut run_rng(3, run), sigma, length, 0.0, 20_000.0);
            for k in 0..14 {
                let z = 1000.0 + k as f64 * 1000.0;
                let a = p.at_alt(z).east_mps;
                var += a * a;
                cov_l += a * p.at_alt(z + length).east_mps;
                cov_4l += a * p.at_alt(z + 4.0 * length).east_mps;
                n += 1.0;
            }
        }
        let (var, rho_l, rho_4l) = (var / n, cov_l / n / (var / n), cov_4l / n / (var / n));
        assert!((var.sqrt() / sigma - 1.0).abs() < 0.05, "σ {}", var.sqrt());
        // e^-1 = 0.37 one length apart, e^-4 = 0.02 four apart.
        assert!((rho_l - (-1f64).exp()).abs() < 0.06, "ρ(L) {rho_l}");
        assert!(rho_4l.abs() < 0.06, "ρ(4L) {rho_4l}");
    }

    #[test]
    fn light_turbulence_is_stronger_near_the_ground_than_above_the_tropopause() {
        let t = Turbulence::light();
        let (s_low, l_low) = t.sigma_and_length(50.0);
        let (s_mid, l_mid) = t.sigma_and_length(3000.0);
        let (s_high, _) = t.sigma_and_length(20_000.0);
        assert!(s_low > s_mid && s_mid > s_high, "{s_low} {s_mid} {s_high}");
        // Eddies grow with height near the ground, to 1750 ft aloft.
        assert!(l_low < l_mid && (l_mid - 1750.0 * M_PER_FT).abs() < 1e-9);
    }

    #[test]
    fn gusts_have_the_dryden_sigma_over_a_long_record() {
        let t = Turbulence::light();
        let g = DrydenGusts::new(t, 0.0, 7.0, run_rng(4, 0));
        let alt = 3000.0;
        let (sigma, _) = t.sigma_and_length(alt);
        let n = 1_000_000;
        let var = (0..n)
            .map(|i| g.at(i as f64 * GUST_STEP_S, alt).north_mps.powi(2))
            .sum::<f64>()
            / n as f64;
        assert!(
            (var.sqrt() / sigma - 1.0).abs() < 0.05,
            "{} vs {sigma}",
            var.sqrt()
        );
    }
}
