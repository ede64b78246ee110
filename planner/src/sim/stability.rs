//! The canopy's stability ceiling: the highest altitude at which its hands-off glide damps
//! a disturbance. At trim the dynamic pressure is the same at every height, so the static
//! moments are too, but the damping moments scale with the nondimensional rates (p·b/2V),
//! which fall as 1/V ∝ √ρ: high up, a parafoil's lateral mode diverges into a spiral
//! dive faster than a 1 Hz GPS loop can catch. Deploying above the ceiling loses the
//! vehicle in the 6-DOF model, so the planner keeps its deployment below it.

use super::airframe::Airframe;
use super::six_dof::{SixDof, SixDofOptions};
use super::trim::{default_frame, glide_trim, TrimError};
use super::vec3::Vec3;
use crate::atmosphere::density_clamped_kg_m3;
use crate::wind::WindProfile;
use std::sync::OnceLock;

/// Roll-rate kick that starts the test glide, rad/s (about 1° of bank).
const KICK_RPS: f64 = 0.02;
/// Length of the test glide; the disturbance is compared in its first and last thirds.
const TEST_S: f64 = 90.0;
/// Bank that no damped response to the kick reaches, deg: past it the glide has departed
/// (a fast divergence saturates in a tumble, which would look "smaller" late on).
const DEPARTED_DEG: f64 = 10.0;
/// The ceiling is found to within this, m.
const RESOLUTION_M: f64 = 100.0;
/// Search range: nothing we fly is released above this.
const TOP_M: f64 = 40_000.0;

/// Whether the hands-off glide at `alt_m` (density held there) damps a roll disturbance:
/// the largest bank in the last third of the test is below that in the first third, and
/// the bank never reaches [`DEPARTED_DEG`].
pub fn glide_is_stable(airframe: &Airframe, alt_m: f64) -> Result<bool, TrimError> {
    let mut trim = glide_trim(airframe, 0.0)?;
    // α and γ of the glide do not depend on altitude; the airspeed scales as 1/√ρ.
    trim.airspeed_mps *= (density_clamped_kg_m3(0.0) / density_clamped_kg_m3(alt_m)).sqrt();
    let mut state = trim.state(alt_m, 0.0);
    state.rates_body_rps = Vec3::new(KICK_RPS, 0.0, 0.0);
    let options = SixDofOptions::default();
    let mut sim = SixDof::new(airframe.clone(), options, default_frame(), state);
    let calm = WindProfile::default();
    let steps = (TEST_S / options.step_s).round() as usize;
    let third = steps / 3;
    let (mut early, mut late) = (0.0_f64, 0.0_f64);
    for i in 0..steps {
        sim.step(&calm);
        sim.state.pos_ned_m.z = -alt_m;
        let bank = sim.state.euler_deg().0.abs();
        if bank.is_nan() || bank >= DEPARTED_DEG {
            return Ok(false);
        }
        if i < third {
            early = early.max(bank);
        } else if i >= steps - third {
            late = late.max(bank);
        }
    }
    Ok(late < early)
}

/// The stability ceiling, m MSL, to within [`RESOLUTION_M`]: `None` when the glide is
/// stable up to 40 km, `Some(0.0)` when it is not stable even at sea level. Assumes one
/// crossing (damping only falls with height), and bisects for it.
pub fn stability_ceiling_m(airframe: &Airframe) -> Result<Option<f64>, TrimError> {
    if glide_is_stable(airframe, TOP_M)? {
        return Ok(None);
    }
    if !glide_is_stable(airframe, 0.0)? {
        return Ok(Some(0.0));
    }
    let (mut lo, mut hi) = (0.0, TOP_M);
    while hi - lo > RESOLUTION_M {
        let mid = 0.5 * (lo + hi);
        if glide_is_stable(airframe, mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Some(lo))
}

/// [`stability_ceiling_m`] of the shipped default airframe, computed once per process.
pub fn default_ceiling_m() -> Result<Option<f64>, TrimError> {
    static CEILING: OnceLock<Result<Option<f64>, TrimError>> = OnceLock::new();
    CEILING
        .get_or_init(|| stability_ceiling_m(&Airframe::thesis_parafoil()))
        .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_parafoil_glides_stably_low_and_diverges_high() {
        let af = Airframe::thesis_parafoil();
        assert!(glide_is_stable(&af, 3_000.0).unwrap());
        assert!(!glide_is_stable(&af, 15_000.0).unwrap());
        let ceiling = stability_ceiling_m(&af)
            .unwrap()
            .expect("a ceiling below 40 km");
        assert!(
            (3_000.0..15_000.0).contains(&ceiling),
            "ceiling {ceiling} m"
        );
        // Just above the ceiling the disturbance grows; just below it dies away.
        assert!(glide_is_stable(&af, ceiling).unwrap());
        assert!(!glide_is_stable(&af, ceiling + 2.0 * RESOLUTION_M).unwrap());
    }
}
