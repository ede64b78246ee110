//! What the software-in-the-loop runner needs from a vehicle model, so the 6-DOF and
//! the kinematic model fly the same loop.

use super::six_dof::SixDof;
use super::vec3::Vec3;
use crate::wind::WindField;

pub trait FlightModel {
    fn time_s(&self) -> f64;
    /// North, east (m, from the frame origin) and altitude (m MSL).
    fn position(&self) -> Vec3;
    /// Ground velocity north, east, down, m/s.
    fn velocity_ned(&self) -> Vec3;
    /// Asymmetric deflection actually applied (after the servo).
    fn set_deflection(&mut self, da: f64);
    /// One fixed integration step.
    fn step<W: WindField + ?Sized>(&mut self, wind: &W);
    /// The deploy relay fired (models that are always flying ignore it).
    fn deploy(&mut self) {}
    fn deployed(&self) -> bool {
        true
    }
}

impl FlightModel for SixDof {
    fn time_s(&self) -> f64 {
        self.t_s
    }

    fn position(&self) -> Vec3 {
        let p = self.state.pos_ned_m;
        Vec3::new(p.x, p.y, -p.z)
    }

    fn velocity_ned(&self) -> Vec3 {
        self.state.attitude.rotate(self.state.vel_body_mps)
    }

    fn set_deflection(&mut self, da: f64) {
        let c = super::aero::Controls {
            da,
            ..self.controls
        };
        self.set_controls(c);
    }

    fn step<W: WindField + ?Sized>(&mut self, wind: &W) {
        SixDof::step(self, wind);
    }
}
