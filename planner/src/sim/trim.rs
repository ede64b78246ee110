//! Steady flight: the glide trim of eq. 2.8/2.9 and initial states for a simulation.

use super::aero::{coefficients, lift_drag, Controls, FlowState};
use super::airframe::Airframe;
use super::six_dof::BodyState;
use super::vec3::{Quat, Vec3};
use crate::atmosphere::{density_clamped_kg_m3, G0_MPS2};
use crate::canopy::CanopyPerformance;
use crate::geo::LocalFrame;
use thiserror::Error;

#[derive(Debug, Clone, Error, PartialEq)]
pub enum TrimError {
    #[error("no angle of attack between {lo_deg}° and {hi_deg}° zeroes the pitching moment")]
    NoPitchBalance { lo_deg: f64, hi_deg: f64 },
    #[error("the airframe has no [trim] condition")]
    NoTrimCondition,
    #[error("lift at the pitch-balance angle is not positive (CL = {cl})")]
    NoLift { cl: f64 },
}

/// A steady, straight, unpowered glide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlideTrim {
    pub alpha_rad: f64,
    /// Glide-path angle below the horizon, eq. 2.9.
    pub gamma_rad: f64,
    /// True airspeed, eq. 2.8.
    pub airspeed_mps: f64,
    pub cl: f64,
    pub cd: f64,
}

impl GlideTrim {
    pub fn sink_mps(&self) -> f64 {
        self.airspeed_mps * self.gamma_rad.sin()
    }

    pub fn horizontal_speed_mps(&self) -> f64 {
        self.airspeed_mps * self.gamma_rad.cos()
    }

    pub fn pitch_rad(&self) -> f64 {
        self.alpha_rad - self.gamma_rad
    }

    /// Still-air state flying this glide at `alt_m`, heading `heading_rad` from north.
    pub fn state(&self, alt_m: f64, heading_rad: f64) -> BodyState {
        BodyState {
            pos_ned_m: Vec3::new(0.0, 0.0, -alt_m),
            attitude: Quat::from_euler(0.0, self.pitch_rad(), heading_rad),
            vel_body_mps: Vec3::new(
                self.airspeed_mps * self.alpha_rad.cos(),
                0.0,
                self.airspeed_mps * self.alpha_rad.sin(),
            ),
            rates_body_rps: Vec3::ZERO,
        }
    }
}

/// Glide trim at `alt_m`: α where Cm = 0 with zero rates and controls, then eq. 2.9
/// γ = atan(CD/CL) and eq. 2.8 V = √(2/ρ · W/S · cos γ / CL).
pub fn glide_trim(airframe: &Airframe, alt_m: f64) -> Result<GlideTrim, TrimError> {
    let (lo_deg, hi_deg) = (-20.0_f64, 30.0_f64);
    let coeffs = |alpha_rad: f64| {
        let flow = FlowState {
            airspeed_mps: 10.0,
            alpha_rad,
            beta_rad: 0.0,
            rates_rps: [0.0; 3],
            alpha_dot_rps: 0.0,
        };
        coefficients(
            &airframe.aero,
            &airframe.geometry,
            &flow,
            &Controls::default(),
        )
    };
    // Scan for the first stable balance (Cm falling through zero), then bisect.
    let n = 500;
    let step = (hi_deg - lo_deg) / n as f64;
    let mut bracket = None;
    for i in 0..n {
        let a0 = (lo_deg + step * i as f64).to_radians();
        let a1 = (lo_deg + step * (i + 1) as f64).to_radians();
        if coeffs(a0).cm >= 0.0 && coeffs(a1).cm < 0.0 {
            bracket = Some((a0, a1));
            break;
        }
    }
    let (mut a0, mut a1) = bracket.ok_or(TrimError::NoPitchBalance { lo_deg, hi_deg })?;
    for _ in 0..60 {
        let mid = 0.5 * (a0 + a1);
        if coeffs(mid).cm >= 0.0 {
            a0 = mid;
        } else {
            a1 = mid;
        }
    }
    let alpha = 0.5 * (a0 + a1);
    let c = coeffs(alpha);
    let (cl, cd) = lift_drag(c.cx, c.cz, alpha);
    if cl <= 0.0 {
        return Err(TrimError::NoLift { cl });
    }
    let gamma = (cd / cl).atan();
    let rho = density_clamped_kg_m3(alt_m);
    let wing_loading = airframe.mass.mass_kg * G0_MPS2 / airframe.geometry.area_m2;
    let airspeed = (2.0 / rho * wing_loading * gamma.cos() / cl).sqrt();
    Ok(GlideTrim {
        alpha_rad: alpha,
        gamma_rad: gamma,
        airspeed_mps: airspeed,
        cl,
        cd,
    })
}

/// The planner's canopy identified from an airframe: its sea-level glide trim (eq. 2.8/2.9)
/// as horizontal airspeed and sink, density-scaled (the trim holds its dynamic pressure).
/// Planner, simulator, demo and console all take a parafoil's speeds from here.
pub fn canopy_performance(airframe: &Airframe) -> Result<CanopyPerformance, TrimError> {
    let t = glide_trim(airframe, 0.0)?;
    Ok(CanopyPerformance {
        airspeed_mps: t.horizontal_speed_mps(),
        sink_mps: t.sink_mps(),
        density_scaled: true,
    })
}

/// The state given by the airframe's `[trim]` reference condition, heading north.
pub fn reference_trim_state(airframe: &Airframe) -> Result<BodyState, TrimError> {
    let t = airframe.trim.as_ref().ok_or(TrimError::NoTrimCondition)?;
    let a = t.alpha_deg.to_radians();
    Ok(BodyState {
        pos_ned_m: Vec3::new(0.0, 0.0, -t.alt_m),
        attitude: Quat::from_euler(0.0, t.pitch_deg.to_radians(), 0.0),
        vel_body_mps: Vec3::new(t.speed_mps * a.cos(), 0.0, t.speed_mps * a.sin()),
        rates_body_rps: Vec3::ZERO,
    })
}

/// Default origin for simulations that don't name one (the thesis's flights were
/// over Illinois; the position only matters to a wind field that varies with it).
pub fn default_frame() -> LocalFrame {
    LocalFrame::new(40.0, -88.0)
}
