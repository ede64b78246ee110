//! The packed payload before the canopy opens: a drag-limited fall that drifts with the
//! wind (thesis Ch. 1, HALO stage: Vt = √(2mg / ρ·Cd·A)).

use super::vec3::Vec3;
use crate::atmosphere::{density_clamped_kg_m3, G0_MPS2};
use crate::wind::WindField;

use crate::geo::{LocalFrame, Ne};

/// Point mass falling under drag; horizontally it moves with the air.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeFallBody {
    pub t_s: f64,
    /// North, east, altitude MSL.
    pub pos: Vec3,
    /// Sink rate, m/s (positive down).
    pub sink_mps: f64,
    pub mass_kg: f64,
    pub cd_area_m2: f64,
    pub step_s: f64,
    /// Ground velocity north, east, down, from the last step.
    pub vel_ned: Vec3,
}

impl FreeFallBody {
    /// Terminal velocity at an altitude.
    pub fn terminal_mps(&self, alt_m: f64) -> f64 {
        (2.0 * self.mass_kg * G0_MPS2 / (density_clamped_kg_m3(alt_m) * self.cd_area_m2)).sqrt()
    }

    pub fn step<W: WindField + ?Sized>(&mut self, wind: &W, frame: &LocalFrame) {
        let h = self.step_s;
        let rho = density_clamped_kg_m3(self.pos.z);
        let k = 0.5 * rho * self.cd_area_m2 / self.mass_kg;
        // dv/dt = g − k v²: integrated with the midpoint rule (the step is short next to
        // the time to terminal speed, a few seconds).
        let accel = |v: f64| G0_MPS2 - k * v * v.abs();
        let v_mid = self.sink_mps + 0.5 * h * accel(self.sink_mps);
        let v_new = self.sink_mps + h * accel(v_mid);
        let here = Ne {
            north_m: self.pos.x,
            east_m: self.pos.y,
        };
        let w = wind.wind_at_local(self.t_s, frame, here, self.pos.z);
        self.vel_ned = Vec3::new(w.north_mps, w.east_mps, v_mid);
        self.pos = self.pos + Vec3::new(w.north_mps * h, w.east_mps * h, -v_mid * h);
        self.sink_mps = v_new;
        self.t_s += h;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wind::ConstantWind;

    #[test]
    fn settles_at_the_thesis_terminal_velocity_and_drifts_with_the_wind() {
        // DOMAIN.md's example: 12 lb, Cd 0.8, A 0.5 ft², sea level: 160.57 ft/s.
        let mut f = FreeFallBody {
            t_s: 0.0,
            pos: Vec3::new(0.0, 0.0, 100.0),
            sink_mps: 0.0,
            mass_kg: 12.0 * 0.453_592_37,
            cd_area_m2: 0.8 * 0.5 * 0.3048 * 0.3048,
            step_s: 0.01,
            vel_ned: Vec3::ZERO,
        };
        let wind = ConstantWind(crate::wind::Wind {
            east_mps: 3.0,
            north_mps: 0.0,
        });
        let frame = LocalFrame::new(40.0, -88.0);
        // Hold the altitude so the density stays at sea level's.
        for _ in 0..3000 {
            f.step(&wind, &frame);
            f.pos.z = 0.0;
        }
        // The thesis's air is 0.074887 lb/ft³ (1.19958 kg/m³), US76 sea level 1.225:
        // Vt scales as 1/√ρ.
        let expected_fps = 160.57 * (1.19958f64 / 1.225).sqrt();
        let got_fps = f.sink_mps / 0.3048;
        assert!(
            (got_fps - expected_fps).abs() < 0.1,
            "{got_fps} vs {expected_fps}"
        );
        assert!((f.pos.y - 3.0 * f.t_s).abs() < 1e-6);
    }
}
