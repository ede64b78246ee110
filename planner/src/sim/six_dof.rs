//! 6-DOF rigid-body flight model (thesis eq. 2.16–2.33) with quaternion attitude
//! (eq. 2.34–2.38, renormalised every step) and fixed-step RK4.
//!
//! Frames: position is north/east/down in metres from a [`LocalFrame`] origin, with
//! down = −(altitude above MSL); velocities and rates are body axes (x forward, y
//! right, z down). Wind comes from a [`WindField`], density from the US76 atmosphere.

use super::aero::{coefficients, Controls, FlowState};
use super::airframe::Airframe;
use super::apparent_mass::ApparentMass;
use super::geo::LocalFrame;
use super::vec3::{Quat, Vec3};
use crate::atmosphere::{density_clamped_kg_m3, G0_MPS2};
use crate::wind::WindField;

/// Below this airspeed the aerodynamic angles are undefined and the forces negligible.
const MIN_AIRSPEED_MPS: f64 = 0.1;

/// The rigid body's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// North, east, down, m; down = −altitude MSL.
    pub pos_ned_m: Vec3,
    pub attitude: Quat,
    /// Inertial velocity in body axes (u, v, w), m/s.
    pub vel_body_mps: Vec3,
    /// Body rates (p, q, r), rad/s.
    pub rates_body_rps: Vec3,
}

impl BodyState {
    pub fn alt_m(&self) -> f64 {
        -self.pos_ned_m.z
    }

    /// Roll, pitch, yaw in degrees (3-2-1).
    pub fn euler_deg(&self) -> (f64, f64, f64) {
        let (r, p, y) = self.attitude.to_euler();
        (r.to_degrees(), p.to_degrees(), y.to_degrees())
    }
}

/// Model switches and the integration step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixDofOptions {
    pub step_s: f64,
    /// Off: gravity only (free-fall check).
    pub aerodynamics: bool,
    /// Canopy apparent mass/inertia; needs `[apparent_mass]` in the airframe.
    pub apparent_mass: bool,
}

impl Default for SixDofOptions {
    fn default() -> Self {
        Self {
            step_s: 0.01,
            aerodynamics: true,
            apparent_mass: false,
        }
    }
}

/// The 6-DOF simulation of one airframe.
#[derive(Debug, Clone)]
pub struct SixDof {
    pub airframe: Airframe,
    pub options: SixDofOptions,
    pub frame: LocalFrame,
    pub t_s: f64,
    pub state: BodyState,
    pub controls: Controls,
}

#[derive(Debug, Clone, Copy)]
struct Derivative {
    pos: Vec3,
    att: Quat,
    vel: Vec3,
    rates: Vec3,
}

impl SixDof {
    pub fn new(
        airframe: Airframe,
        options: SixDofOptions,
        frame: LocalFrame,
        state: BodyState,
    ) -> Self {
        Self {
            airframe,
            options,
            frame,
            t_s: 0.0,
            state,
            controls: Controls::default(),
        }
    }

    /// Set the controls, clamped to the airframe's travel.
    pub fn set_controls(&mut self, c: Controls) {
        let lim = &self.airframe.controls;
        self.controls = Controls {
            da: c.da.clamp(-lim.da_max, lim.da_max),
            de_rad: c.de_rad.clamp(-lim.de_max, lim.de_max),
            dr_rad: c.dr_rad.clamp(-lim.dr_max, lim.dr_max),
        };
    }

    /// Advance one RK4 step, controls held over the step.
    pub fn step<W: WindField + ?Sized>(&mut self, wind: &W) {
        let h = self.options.step_s;
        let s0 = self.state;
        let t0 = self.t_s;
        let k1 = self.derivative(t0, &s0, wind);
        let k2 = self.derivative(t0 + 0.5 * h, &advance(&s0, &k1, 0.5 * h), wind);
        let k3 = self.derivative(t0 + 0.5 * h, &advance(&s0, &k2, 0.5 * h), wind);
        let k4 = self.derivative(t0 + h, &advance(&s0, &k3, h), wind);
        let sum = Derivative {
            pos: k1.pos + (k2.pos + k3.pos) * 2.0 + k4.pos,
            att: k1
                .att
                .add_scaled(k2.att, 2.0)
                .add_scaled(k3.att, 2.0)
                .add_scaled(k4.att, 1.0),
            vel: k1.vel + (k2.vel + k3.vel) * 2.0 + k4.vel,
            rates: k1.rates + (k2.rates + k3.rates) * 2.0 + k4.rates,
        };
        let mut s = advance(&s0, &sum, h / 6.0);
        s.attitude = s.attitude.normalized();
        self.state = s;
        self.t_s = t0 + h;
    }

    /// Air-relative velocity in body axes, and the wind in body axes.
    fn air_velocity<W: WindField + ?Sized>(
        &self,
        t_s: f64,
        s: &BodyState,
        wind: &W,
    ) -> (Vec3, Vec3) {
        let (lat, lon) = self.frame.to_geodetic(s.pos_ned_m.x, s.pos_ned_m.y);
        let w = wind.wind_at(t_s, lat, lon, s.alt_m());
        let wind_body = s
            .attitude
            .rotate_inverse(Vec3::new(w.north_mps, w.east_mps, 0.0));
        (s.vel_body_mps - wind_body, wind_body)
    }

    /// Airspeed, α, β, rates for the current state (α̇ left 0): for outputs.
    pub fn flow<W: WindField + ?Sized>(&self, wind: &W) -> FlowState {
        let (va, _) = self.air_velocity(self.t_s, &self.state, wind);
        flow_of(va, self.state.rates_body_rps, 0.0)
    }

    fn derivative<W: WindField + ?Sized>(&self, t_s: f64, s: &BodyState, wind: &W) -> Derivative {
        let af = &self.airframe;
        let m = af.mass.mass_kg;
        let omega = s.rates_body_rps;
        let v = s.vel_body_mps;
        let (va, wind_body) = self.air_velocity(t_s, s, wind);
        let rho = density_clamped_kg_m3(s.alt_m());
        let gravity_body = s.attitude.rotate_inverse(Vec3::new(0.0, 0.0, G0_MPS2));

        let am = match (&af.apparent_mass, self.options.apparent_mass) {
            (Some(shape), true) => Some(ApparentMass::estimate(
                shape,
                af.geometry.span_m,
                af.geometry.chord_m,
                rho,
            )),
            _ => None,
        };
        let added = am.map_or(Vec3::ZERO, |a| a.mass_kg);
        let added_inertia = am.map_or(Vec3::ZERO, |a| a.inertia_kg_m2);

        // Everything except the aerodynamic force, per eq. 2.24–2.26 plus added-mass terms.
        let mut force = gravity_body * m - omega.cross(v) * m + Vec3::new(af.thrust_n, 0.0, 0.0);
        let added_momentum = hadamard(added, va);
        force = force - omega.cross(added_momentum) - hadamard(added, omega.cross(wind_body));
        let mass_eff = Vec3::new(m, m, m) + added;

        let airspeed = va.norm();
        let aero_on = self.options.aerodynamics && airspeed > MIN_AIRSPEED_MPS;
        let (accel, moment) = if aero_on {
            let qbar_s = 0.5 * rho * airspeed * airspeed * af.geometry.area_m2;
            let mut flow = flow_of(va, omega, 0.0);
            // First pass without α̇, then α̇ from the resulting acceleration (the forces
            // depend on α̇ only through CL_α̇, so one refinement pass is enough).
            let c0 = coefficients(&af.aero, &af.geometry, &flow, &self.controls);
            let a0 = divide(force + Vec3::new(c0.cx, c0.cy, c0.cz) * qbar_s, mass_eff);
            let va_dot = a0 + omega.cross(wind_body);
            let uw2 = va.x * va.x + va.z * va.z;
            flow.alpha_dot_rps = if uw2 > 0.0 {
                (va.x * va_dot.z - va.z * va_dot.x) / uw2
            } else {
                0.0
            };
            let c = coefficients(&af.aero, &af.geometry, &flow, &self.controls);
            let a = divide(force + Vec3::new(c.cx, c.cy, c.cz) * qbar_s, mass_eff);
            let g = &af.geometry;
            (
                a,
                Vec3::new(c.cl * g.span_m, c.cm * g.chord_m, c.cn * g.span_m) * qbar_s,
            )
        } else {
            (divide(force, mass_eff), Vec3::ZERO)
        };

        // Rotational dynamics (eq. 2.30–2.32), the inertia tensor with −Ixz off-diagonal.
        let mp = &af.mass;
        let i_omega = Vec3::new(
            mp.ixx_kg_m2 * omega.x - mp.ixz_kg_m2 * omega.z,
            mp.iyy_kg_m2 * omega.y,
            mp.izz_kg_m2 * omega.z - mp.ixz_kg_m2 * omega.x,
        ) + hadamard(added_inertia, omega);
        let rhs = moment - omega.cross(i_omega) - va.cross(added_momentum);
        let ixx = mp.ixx_kg_m2 + added_inertia.x;
        let iyy = mp.iyy_kg_m2 + added_inertia.y;
        let izz = mp.izz_kg_m2 + added_inertia.z;
        let ixz = mp.ixz_kg_m2;
        let gamma = ixx * izz - ixz * ixz;
        let rates_dot = Vec3::new(
            (izz * rhs.x + ixz * rhs.z) / gamma,
            rhs.y / iyy,
            (ixz * rhs.x + ixx * rhs.z) / gamma,
        );

        Derivative {
            pos: s.attitude.rotate(v),
            att: s.attitude.derivative(omega),
            vel: accel,
            rates: rates_dot,
        }
    }
}

/// Airspeed, α, β of an air-relative body velocity.
fn flow_of(va: Vec3, rates: Vec3, alpha_dot_rps: f64) -> FlowState {
    let airspeed = va.norm();
    FlowState {
        airspeed_mps: airspeed,
        alpha_rad: va.z.atan2(va.x),
        beta_rad: if airspeed > 0.0 {
            (va.y / airspeed).clamp(-1.0, 1.0).asin()
        } else {
            0.0
        },
        rates_rps: [rates.x, rates.y, rates.z],
        alpha_dot_rps,
    }
}

fn hadamard(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(a.x * b.x, a.y * b.y, a.z * b.z)
}

fn divide(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(a.x / b.x, a.y / b.y, a.z / b.z)
}

fn advance(s: &BodyState, d: &Derivative, h: f64) -> BodyState {
    BodyState {
        pos_ned_m: s.pos_ned_m + d.pos * h,
        attitude: s.attitude.add_scaled(d.att, h),
        vel_body_mps: s.vel_body_mps + d.vel * h,
        rates_body_rps: s.rates_body_rps + d.rates * h,
    }
}
