//! Fast point-mass parafoil for ensembles: airspeed and glide angle from the trim,
//! density-scaled with altitude and raised by the load factor of a banked turn, and a
//! first-order turn-rate response to the deflection; wind adds to the ground velocity. Its parameters are identified from
//! the 6-DOF model, so the two agree in the linear turn range.

use super::aero::Controls;
use super::airframe::Airframe;
use super::flight_model::FlightModel;
use super::six_dof::{SixDof, SixDofOptions};
use super::trim::{glide_trim, TrimError};
use super::vec3::Vec3;
use crate::atmosphere::{density_clamped_kg_m3, G0_MPS2};
use crate::geo::{LocalFrame, Ne};
use crate::wind::WindField;

/// Sea-level density of the US76 atmosphere, kg/m³.
const RHO0: f64 = 1.225;

/// Deflection used to identify the turn response: small enough to stay linear.
const IDENT_DA: f64 = 0.1;
/// Deflection used to identify the banked-turn sink: the default servo linkage's full
/// travel ([`super::sitl::ServoLinkage`]).
pub const IDENT_BANKED_DA: f64 = 0.15;
const IDENT_ALT_M: f64 = 1000.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicParams {
    /// Trim airspeed at sea level (equivalent airspeed at any altitude), m/s.
    pub airspeed_sl_mps: f64,
    /// Glide-path angle below the horizon, rad.
    pub glide_angle_rad: f64,
    /// Steady turn rate per unit deflection at the sea-level airspeed, rad/s.
    pub turn_rate_per_da_sl: f64,
    /// Time constant of the turn-rate response, s.
    pub turn_time_s: f64,
    /// Sink rate grows as 1 + k·tan²(bank) in a steady turn (the 6-DOF canopy's α drops
    /// as it banks, so this is far more than the load factor alone).
    pub sink_per_tan2_bank: f64,
    /// Horizontal airspeed grows as 1 + k·tan²(bank).
    pub speed_per_tan2_bank: f64,
    pub step_s: f64,
}

impl KinematicParams {
    /// Identify from an airframe: trim by eq. 2.8/2.9; turn rate and its time constant
    /// from a small deflection step flown by the 6-DOF model at 1000 m; how much faster
    /// it sinks and flies when banked from a steady turn at [`IDENT_BANKED_DA`].
    pub fn identify(airframe: &Airframe) -> Result<KinematicParams, TrimError> {
        let trim_sl = glide_trim(airframe, 0.0)?;
        let trim = glide_trim(airframe, IDENT_ALT_M)?;
        let small = steady_turn(airframe, IDENT_DA)?;
        let banked = steady_turn(airframe, IDENT_BANKED_DA)?;
        let rise = small
            .rates
            .iter()
            .find(|r| r.1 >= (1.0 - (-1.0f64).exp()) * small.turn_rate_rps)
            .map_or(1.0, |r| r.0);
        let tan2 = (trim.airspeed_mps * banked.turn_rate_rps / G0_MPS2).powi(2);
        Ok(KinematicParams {
            airspeed_sl_mps: trim_sl.airspeed_mps,
            glide_angle_rad: trim.gamma_rad,
            turn_rate_per_da_sl: small.turn_rate_rps / IDENT_DA * trim_sl.airspeed_mps
                / trim.airspeed_mps,
            turn_time_s: rise,
            sink_per_tan2_bank: (banked.sink_mps / trim.sink_mps() - 1.0) / tan2,
            speed_per_tan2_bank: (banked.horizontal_mps / trim.horizontal_speed_mps() - 1.0) / tan2,
            step_s: 0.25,
        })
    }
}

/// A 6-DOF steady turn in calm air at [`IDENT_ALT_M`]: the turn-rate history, and the
/// turn rate, sink and horizontal speed averaged over its last 10 s.
struct SteadyTurn {
    rates: Vec<(f64, f64)>,
    turn_rate_rps: f64,
    sink_mps: f64,
    horizontal_mps: f64,
}

fn steady_turn(airframe: &Airframe, da: f64) -> Result<SteadyTurn, TrimError> {
    let trim = glide_trim(airframe, IDENT_ALT_M)?;
    let mut sim = SixDof::new(
        airframe.clone(),
        SixDofOptions::default(),
        LocalFrame::default(),
        trim.state(IDENT_ALT_M, 0.0),
    );
    sim.set_controls(Controls {
        da,
        ..Controls::default()
    });
    let calm = crate::wind::ConstantWind(Default::default());
    let dt = sim.options.step_s;
    let track = |s: &SixDof| {
        let v = s.velocity_ned();
        v.y.atan2(v.x)
    };
    let mut rates = Vec::new();
    let (mut sink, mut horiz, mut n) = (0.0, 0.0, 0.0);
    let mut last = track(&sim);
    while sim.t_s < 40.0 {
        FlightModel::step(&mut sim, &calm);
        let now = track(&sim);
        let d = (now - last + 3.0 * std::f64::consts::PI) % std::f64::consts::TAU
            - std::f64::consts::PI;
        rates.push((sim.t_s, d / dt));
        last = now;
        if sim.t_s > 30.0 {
            let v = sim.velocity_ned();
            sink += v.z;
            horiz += (v.x * v.x + v.y * v.y).sqrt();
            n += 1.0;
        }
    }
    let tail: Vec<f64> = rates.iter().filter(|r| r.0 > 30.0).map(|r| r.1).collect();
    Ok(SteadyTurn {
        turn_rate_rps: tail.iter().sum::<f64>() / tail.len() as f64,
        rates,
        sink_mps: sink / n,
        horizontal_mps: horiz / n,
    })
}

/// The kinematic vehicle's state.
#[derive(Debug, Clone)]
pub struct Kinematic {
    pub params: KinematicParams,
    pub frame: LocalFrame,
    /// Added to the equivalent airspeed (the Monte Carlo airspeed error), m/s.
    pub airspeed_offset_mps: f64,
    /// Multiplies the sink rate (the Monte Carlo sink error; 1 = as identified).
    pub sink_factor: f64,
    pub t_s: f64,
    /// North, east, altitude MSL.
    pub pos: Vec3,
    /// Heading as a unit vector (sin ψ, cos ψ), turned by a small-angle rotation each
    /// step: a sin/cos per step would be a tenth of an ensemble's run time.
    heading: (f64, f64),
    pub turn_rate_rps: f64,
    pub da: f64,
    vel: Vec3,
    density: DensityBand,
    /// 1 − e^(−dt/τ): the turn-rate filter gain per step.
    turn_gain: f64,
    glide_sin_cos: (f64, f64),
}

/// (sin ψ, cos ψ) turned by `d` radians. Per step |d| < 0.1, where the series to d⁵/d⁶
/// is exact to 2e-12 per step; renormalising keeps the vector unit.
fn turned((s, c): (f64, f64), d: f64) -> (f64, f64) {
    let d2 = d * d;
    let sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0));
    let cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0));
    let (s2, c2) = (s * cd + c * sd, c * cd - s * sd);
    let k = 1.0 / (s2 * s2 + c2 * c2).sqrt();
    (s2 * k, c2 * k)
}

/// √(ρ0/ρ) (true over equivalent airspeed) interpolated across a 20 m altitude band,
/// refreshed when the vehicle leaves it: the US76 evaluation costs more than the rest of a
/// kinematic step, and across 20 m the interpolation error is below 1e-6 (7e-5 in a band
/// across a US76 layer boundary, where the lapse rate changes).
#[derive(Debug, Clone, Copy)]
pub(crate) struct DensityBand {
    lo_m: f64,
    hi_m: f64,
    f_lo: f64,
    f_hi: f64,
}

const BAND_M: f64 = 20.0;

impl DensityBand {
    pub(crate) fn around(alt_m: f64) -> Self {
        let hi_m = alt_m + 1.0;
        let lo_m = hi_m - BAND_M;
        let f = |z: f64| (RHO0 / density_clamped_kg_m3(z)).sqrt();
        Self {
            lo_m,
            hi_m,
            f_lo: f(lo_m),
            f_hi: f(hi_m),
        }
    }

    pub(crate) fn factor(&mut self, alt_m: f64) -> f64 {
        if !(self.lo_m..=self.hi_m).contains(&alt_m) {
            *self = DensityBand::around(alt_m);
        }
        self.f_lo + (self.f_hi - self.f_lo) * (alt_m - self.lo_m) / BAND_M
    }
}

impl Kinematic {
    pub fn new(params: KinematicParams, frame: LocalFrame, pos: Vec3, heading_rad: f64) -> Self {
        Self {
            params,
            frame,
            airspeed_offset_mps: 0.0,
            sink_factor: 1.0,
            t_s: 0.0,
            pos,
            heading: heading_rad.sin_cos(),
            turn_rate_rps: 0.0,
            da: 0.0,
            vel: Vec3::ZERO,
            density: DensityBand::around(pos.z),
            turn_gain: 1.0 - (-params.step_s / params.turn_time_s).exp(),
            glide_sin_cos: params.glide_angle_rad.sin_cos(),
        }
    }

    /// Heading, radians from north, (−π, π].
    pub fn heading_rad(&self) -> f64 {
        self.heading.0.atan2(self.heading.1)
    }

    /// True airspeed at the current altitude.
    pub fn airspeed_mps(&mut self) -> f64 {
        let eas = (self.params.airspeed_sl_mps + self.airspeed_offset_mps).max(0.0);
        eas * self.density.factor(self.pos.z)
    }
}

impl FlightModel for Kinematic {
    fn time_s(&self) -> f64 {
        self.t_s
    }

    fn position(&self) -> Vec3 {
        self.pos
    }

    fn velocity_ned(&self) -> Vec3 {
        self.vel
    }

    fn set_deflection(&mut self, da: f64) {
        self.da = da;
    }

    fn step<W: WindField + ?Sized>(&mut self, wind: &W) {
        // Banked, the canopy sinks and flies faster (identified from the 6-DOF);
        // tan φ = V·ω/g for a coordinated turn.
        let v_level = self.airspeed_mps();
        let tan_bank = v_level * self.turn_rate_rps / G0_MPS2;
        let t2 = tan_bank * tan_bank;
        let p = &self.params;
        let dt = p.step_s;
        let (sg, cg) = self.glide_sin_cos;
        let here = Ne {
            north_m: self.pos.x,
            east_m: self.pos.y,
        };
        let w = wind.wind_at_local(self.t_s, &self.frame, here, self.pos.z);
        let (sh, ch) = self.heading;
        let horizontal = v_level * cg * (1.0 + p.speed_per_tan2_bank * t2);
        let sink = v_level * sg * (1.0 + p.sink_per_tan2_bank * t2) * self.sink_factor;
        self.vel = Vec3::new(
            horizontal * ch + w.north_mps,
            horizontal * sh + w.east_mps,
            sink,
        );
        self.pos = self.pos + Vec3::new(self.vel.x, self.vel.y, -self.vel.z) * dt;
        // First-order turn response, discretised exactly over the step.
        // Eq. 2.11: the steady turn rate grows with the true airspeed.
        let target = p.turn_rate_per_da_sl * self.da * v_level / p.airspeed_sl_mps;
        self.turn_rate_rps += (target - self.turn_rate_rps) * self.turn_gain;
        self.heading = turned(self.heading, self.turn_rate_rps * dt);
        self.t_s += dt;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_density_band_is_the_us76_airspeed_factor_to_a_millionth_within_a_layer() {
        // Where the lapse rate changes (11, 20, 32 km geopotential) the band straddling
        // the kink is off by up to 7e-5; elsewhere by less than a millionth.
        let kinks: Vec<f64> = [11_000.0, 20_000.0, 32_000.0]
            .into_iter()
            .map(crate::atmosphere::geometric_m)
            .collect();
        // A descent from 35 km in steps of 0.7 m and one in 60 m jumps (each leaves the
        // band).
        for step_m in [0.7, 60.0] {
            let mut band = DensityBand::around(35_000.0);
            let mut z: f64 = 35_000.0;
            while z > 0.0 {
                let exact = (RHO0 / density_clamped_kg_m3(z)).sqrt();
                let err = (band.factor(z) / exact - 1.0).abs();
                let near_kink = kinks.iter().any(|k| (z - k).abs() < BAND_M);
                assert!(err < if near_kink { 1e-4 } else { 1e-6 }, "{z}: {err:e}");
                z -= step_m;
            }
        }
    }

    #[test]
    fn small_turns_add_up_to_the_exact_rotation() {
        let mut h = 0.3f64.sin_cos();
        for _ in 0..10_000 {
            h = turned(h, 0.07);
        }
        let expected: f64 = 0.3 + 700.0;
        // 10,000 steps of at most 2e-12 each.
        let err = (h.0 - expected.sin())
            .abs()
            .max((h.1 - expected.cos()).abs());
        assert!(err < 3e-8, "{err}");
    }
}
