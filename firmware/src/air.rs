//! What the vehicle knows of the air it flies in, from GPS alone (there is no compass):
//! the wind and its airspeed.
//!
//! Flying at a constant airspeed V through a steady wind W, every ground velocity lies
//! on a circle of radius V about W, so a least-squares circle fit over the recent fixes gives
//! both (Kåsa's fit: |v|² = 2 W·v + c is linear in W and c, V² = c + |W|²). The fit keeps
//! exponentially weighted means and covariances of (vn, ve, |v|²), centred so that f32 keeps
//! its digits, and solves a 2×2 system per fix: a few dozen soft-float operations and one
//! square root on the AVR. It needs turns: while the ground velocities do not spread round
//! the circle the last good fit is held (before the first one: calm air at the
//! AIRSPEED_MPS prior).
//!
//! The fit remembers WIND_TAU_S of descent, longer than the approach and final legs, and
//! learns nothing on their straight legs, where the wind still changes with height. So there
//! (the caller says when: on those legs, flying straight) a faster correction rides on it:
//! the airspeed is known, so the ground velocity fixes the wind along the heading
//! (W = v − V·(v − W)/|v − W|); the correction follows that component with CORRECT_TAU_S and
//! keeps the cross-heading one, which straight flight cannot observe. In the pattern's turns the fit alone is better: the
//! canopy's banked airspeed is not the one the fit averaged over its laps.

use crate::mathf::sqrt;
use crate::params::{Param, Params};

/// The fit is trusted once the ground velocities spread over the circle: the determinant of
/// their covariance (the product of its eigenvalues) above this fraction of V⁴. A full circle
/// gives V⁴/4; straight flight with GPS noise gives ~0.
const MIN_SPREAD: f32 = 0.005;
/// Time constant of the along-heading wind correction, s: a few fixes of GPS velocity noise
/// averaged, quick against the ~100 m of height a canopy sinks in it.
const CORRECT_TAU_S: f32 = 8.0;
/// The wind's change with height is sampled from the circle fit every this much descent, m:
/// long against the fit's noise, short against the ~1 km a pattern descends.
const SHEAR_STEP_M: f32 = 300.0;
/// Each sample moves the shear estimate this far toward what it measured (a memory of a few
/// hundred metres of descent).
const SHEAR_GAIN: f32 = 0.5;
/// Larger shears (1/s, m/s per m) are taken as fit noise and clipped: 10 m/s per km.
const SHEAR_MAX: f32 = 0.01;
/// The estimates, and the running sums behind them.
#[derive(Clone, Debug, PartialEq)]
pub struct AirData {
    fixes: u16,
    mean: [f32; 3],
    /// Covariances xx, xy, yy, xz, yz of (vn, ve, |v|²).
    cov: [f32; 5],
    /// Wind toward north / east, m/s: the fit plus the correction.
    pub wind_n_mps: f32,
    pub wind_e_mps: f32,
    /// The last good circle fit's wind (north, east), m/s.
    fit_wind: (f32, f32),
    /// The along-heading correction (north, east), m/s.
    correction: (f32, f32),
    /// Airspeed as a multiple of the AIRSPEED_MPS prior.
    airspeed_ratio: f32,
    /// The last solve gave a well-conditioned fit.
    pub fitted: bool,
    /// Fits accepted since the canopy opened.
    pub fits: u16,
    /// The wind's change with height (north, east), 1/s: how much stronger the wind is per
    /// metre higher, from the fits along the descent (0 until two are 100 m apart).
    pub shear: (f32, f32),
    /// The fit wind (north, east) and the height (m) of the last shear sample; NaN height
    /// before the first.
    shear_ref: (f32, f32, f32),
}

/// As `new` (a derived default would start the airspeed at 0 × the prior).
impl Default for AirData {
    fn default() -> Self {
        Self::new()
    }
}

impl AirData {
    pub const fn new() -> Self {
        AirData {
            fixes: 0,
            mean: [0.0; 3],
            cov: [0.0; 5],
            wind_n_mps: 0.0,
            wind_e_mps: 0.0,
            fit_wind: (0.0, 0.0),
            correction: (0.0, 0.0),
            airspeed_ratio: 1.0,
            fitted: false,
            fits: 0,
            shear: (0.0, 0.0),
            shear_ref: (0.0, 0.0, f32::NAN),
        }
    }

    /// Samples the shear at this fix's height (m, any datum) when the fit is good and the
    /// vehicle has sunk SHEAR_STEP_M since the last sample. Called in turns only: on straight
    /// legs the fit holds old fixes and learns nothing of the wind lower down.
    #[inline(never)]
    pub fn learn_shear(&mut self, height_m: f32) {
        if !self.fitted {
            return;
        }
        let (wn, we, h0) = self.shear_ref;
        let dh = h0 - height_m;
        // A first sample (NaN reference) only sets the reference.
        if dh >= SHEAR_STEP_M || dh.is_nan() {
            if !dh.is_nan() {
                let (fn_, fe) = self.fit_wind;
                let g = |w0: f32, w: f32| ((w0 - w) / dh).clamp(-SHEAR_MAX, SHEAR_MAX);
                self.shear.0 += SHEAR_GAIN * (g(wn, fn_) - self.shear.0);
                self.shear.1 += SHEAR_GAIN * (g(we, fe) - self.shear.1);
            }
            self.shear_ref = (self.fit_wind.0, self.fit_wind.1, height_m);
        }
    }

    /// True airspeed, m/s: the fitted one, else the prior.
    pub fn airspeed_mps(&self, p: &Params) -> f32 {
        p.get(Param::AirspeedMps) * self.airspeed_ratio
    }

    /// The fitted airspeed over the AIRSPEED_MPS prior (1 before any fit).
    pub fn airspeed_ratio(&self) -> f32 {
        self.airspeed_ratio
    }

    /// One fix under canopy: ground velocity (north, east) m/s and the time since the
    /// previous fix.
    #[inline(never)]
    pub fn update(&mut self, (vn, ve): (f32, f32), dt_s: f32, correcting: bool, p: &Params) {
        self.fixes = self.fixes.saturating_add(1);
        // Plain averaging while the memory fills, then exponential forgetting.
        let a = (1.0 / self.fixes as f32)
            .max(dt_s / p.get(Param::WindTauS))
            .min(1.0);
        let z = vn * vn + ve * ve;
        let d = [vn - self.mean[0], ve - self.mean[1], z - self.mean[2]];
        for (m, di) in self.mean.iter_mut().zip(d) {
            *m += a * di;
        }
        let b = 1.0 - a;
        for (ci, prod) in self.cov.iter_mut().zip([
            d[0] * d[0],
            d[0] * d[1],
            d[1] * d[1],
            d[0] * d[2],
            d[1] * d[2],
        ]) {
            *ci = b * (*ci + a * prod);
        }
        self.solve(p);
        self.correct((vn, ve), dt_s, correcting, p);
    }

    /// The along-heading correction from this fix's ground velocity (see the module doc).
    /// The speed error |v − W| − V is taken as (|v − W|² − V²) / 2V², relative to V: no
    /// square root on the AVR, and the same fixed point.
    #[inline(never)]
    fn correct(&mut self, (vn, ve): (f32, f32), dt_s: f32, correcting: bool, p: &Params) {
        if correcting {
            let (an, ae) = (
                vn - self.fit_wind.0 - self.correction.0,
                ve - self.fit_wind.1 - self.correction.1,
            );
            let va = self.airspeed_mps(p);
            let va2 = va * va;
            let k =
                ((an * an + ae * ae - va2) / va2).clamp(-1.0, 1.0) * (0.5 / CORRECT_TAU_S) * dt_s;
            self.correction.0 += k * an;
            self.correction.1 += k * ae;
        } else {
            self.correction = (0.0, 0.0);
        }
        self.wind_n_mps = self.fit_wind.0 + self.correction.0;
        self.wind_e_mps = self.fit_wind.1 + self.correction.1;
    }

    /// The circle fit from the running sums.
    #[inline(never)]
    fn solve(&mut self, p: &Params) {
        let [cxx, cxy, cyy, cxz, cyz] = self.cov;
        let det = cxx * cyy - cxy * cxy;
        let va = p.get(Param::AirspeedMps);
        let v4 = va * va * va * va;
        self.fitted = false;
        if det > MIN_SPREAD * v4 {
            let k = 0.5 / det;
            let wn = k * (cyy * cxz - cxy * cyz);
            let we = k * (cxx * cyz - cxy * cxz);
            // Mean of |v − W|²: the squared radius.
            let r2 =
                self.mean[2] - 2.0 * (wn * self.mean[0] + we * self.mean[1]) + wn * wn + we * we;
            let ratio = sqrt(r2) / va;
            if (0.5..2.0).contains(&ratio) && wn * wn + we * we < 60.0 * 60.0 {
                self.fit_wind = (wn, we);
                self.airspeed_ratio = ratio;
                self.fitted = true;
                self.fits = self.fits.saturating_add(1);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mathf::sin_cos;

    /// Ground velocities of a vehicle at `va` turning at `rate_dps` in wind (wn, we).
    fn fly(air: &mut AirData, va: f32, wn: f32, we: f32, rate_dps: f32, secs: u32, p: &Params) {
        for k in 0..secs {
            let (s, c) = sin_cos((k as f32 * rate_dps).to_radians());
            air.update((wn + va * c, we + va * s), 1.0, false, p);
        }
    }

    #[test]
    fn circling_down_through_a_wind_that_weakens_lower_down_measures_its_shear() {
        let p = Params::defaults();
        let mut air = AirData::new();
        // 4 m/s of sink from 2,500 m through an eastward wind 2 m/s + 4 m/s per km of height.
        for k in 0..500u32 {
            let h = 2500.0 - 4.0 * k as f32;
            let (s, c) = sin_cos((k as f32 * 12.0).to_radians());
            let we = 2.0 + 0.004 * h;
            air.update((12.0 * c, we + 12.0 * s), 1.0, false, &p);
            air.learn_shear(h);
        }
        assert!((air.shear.1 - 0.004).abs() < 0.001, "{:?}", air.shear);
        assert!(air.shear.0.abs() < 0.001, "{:?}", air.shear);
    }

    #[test]
    fn a_default_estimate_is_calm_air_at_the_prior_airspeed() {
        let p = Params::defaults();
        let air = AirData::default();
        assert_eq!((air.wind_n_mps, air.wind_e_mps, air.fits), (0.0, 0.0, 0));
        assert_eq!(air.airspeed_mps(&p), p.get(Param::AirspeedMps));
    }

    #[test]
    fn the_circle_fit_finds_a_steady_wind_and_the_airspeed_in_a_turn() {
        let p = Params::defaults();
        let mut air = AirData::new();
        fly(&mut air, 11.0, -4.0, 6.5, 15.0, 40, &p);
        assert!(air.fitted);
        assert!((air.wind_n_mps + 4.0).abs() < 0.01, "{air:?}");
        assert!((air.wind_e_mps - 6.5).abs() < 0.01, "{air:?}");
        assert!((air.airspeed_mps(&p) - 11.0).abs() < 0.01);
    }

    #[test]
    fn straight_flight_learns_the_wind_along_the_heading_only() {
        let p = Params::defaults();
        let va = p.get(Param::AirspeedMps);
        let mut air = AirData::new();
        // Before any fit: 8.2 m/s over ground at the 12.7 m/s prior is a headwind.
        for _ in 0..60 {
            air.update((8.0, 2.0), 1.0, true, &p);
        }
        assert!(!air.fitted);
        assert_eq!(air.airspeed_mps(&p), va);
        let a = ((8.0 - air.wind_n_mps), (2.0 - air.wind_e_mps));
        assert!((sqrt(a.0 * a.0 + a.1 * a.1) - va).abs() < 0.05, "{air:?}");
        // Turning: the straight fixes are forgotten (WIND_TAU_S) and the fit takes over.
        fly(&mut air, 10.0, 3.0, 0.0, 20.0, 900, &p);
        assert!(air.fitted);
        assert!((air.wind_n_mps - 3.0).abs() < 0.05, "{air:?}");
        // Flying north, the wind along the heading grows to 5 m/s: learnt in seconds, long
        // before the fit's memory would.
        for _ in 0..40 {
            air.update((15.0, 0.0), 1.0, true, &p);
        }
        assert!((air.wind_n_mps - 5.0).abs() < 0.3, "{air:?}");
        assert!(air.wind_e_mps.abs() < 0.3, "{air:?}");
    }
}
