//! One Monte Carlo draw of forecast error applied to any wind field: every wind vector's
//! speed changed by a bias and its direction turned, the form of the thesis's
//! robustness errors (±5 mph, ±10°).

use crate::geo::{LocalFrame, Ne};
use crate::wind::{Wind, WindField};

pub struct PerturbedWind<'a, W: ?Sized> {
    pub base: &'a W,
    pub speed_bias_mps: f64,
    sin_turn: f64,
    cos_turn: f64,
}

impl<'a, W: WindField + ?Sized> PerturbedWind<'a, W> {
    /// `turn_deg` turns the wind clockwise (a wind from 270° becomes one from 280°).
    pub fn new(base: &'a W, speed_bias_mps: f64, turn_deg: f64) -> Self {
        let (sin_turn, cos_turn) = turn_deg.to_radians().sin_cos();
        Self {
            base,
            speed_bias_mps,
            sin_turn,
            cos_turn,
        }
    }
}

impl<W: ?Sized> PerturbedWind<'_, W> {
    /// The draw applied to one wind vector of the base field.
    #[inline]
    pub fn perturb(&self, w: Wind) -> Wind {
        // A nil draw (the realistic preset's) gives the same vector, up to the sign of a
        // zero component, without the square root and division of every model step.
        if self.speed_bias_mps == 0.0 && self.sin_turn == 0.0 && self.cos_turn == 1.0 {
            return w;
        }
        // sqrt rather than hypot: no overflow risk at wind speeds, and hypot is slow.
        let speed = (w.east_mps * w.east_mps + w.north_mps * w.north_mps).sqrt();
        if speed == 0.0 {
            return w;
        }
        let k = (speed + self.speed_bias_mps).max(0.0) / speed;
        let (s, c) = (self.sin_turn, self.cos_turn);
        // Clockwise (compass) rotation of the (east, north) vector.
        Wind {
            east_mps: k * (w.east_mps * c + w.north_mps * s),
            north_mps: k * (w.north_mps * c - w.east_mps * s),
        }
    }
}

impl<W: WindField + ?Sized> WindField for PerturbedWind<'_, W> {
    fn wind_at(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind {
        self.perturb(self.base.wind_at(t_s, lat_deg, lon_deg, alt_m))
    }

    fn wind_at_local(&self, t_s: f64, frame: &LocalFrame, ne: Ne, alt_m: f64) -> Wind {
        self.perturb(self.base.wind_at_local(t_s, frame, ne, alt_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wind::ConstantWind;

    #[test]
    fn adds_speed_and_turns_the_direction_clockwise() {
        // From the west at 10 m/s (blowing east), +2 m/s and turned 90°: from the north,
        // blowing south at 12 m/s.
        let base = ConstantWind(Wind {
            east_mps: 10.0,
            north_mps: 0.0,
        });
        let w = PerturbedWind::new(&base, 2.0, 90.0).wind_at(0.0, 0.0, 0.0, 0.0);
        assert!(w.east_mps.abs() < 1e-9 && (w.north_mps + 12.0).abs() < 1e-9);
    }

    #[test]
    fn a_nil_draw_leaves_every_vector_as_the_full_computation_does() {
        for k in 1..1000 {
            let a = k as f64 * 0.37;
            let w = Wind {
                east_mps: a.sin() * 30.0,
                north_mps: a.cos() * 0.01 * k as f64,
            };
            let base = ConstantWind(w);
            let nil = PerturbedWind::new(&base, 0.0, 0.0).wind_at(0.0, 0.0, 0.0, 0.0);
            // What the bias and rotation give for it: k = speed/speed = 1, cos 0 = 1.
            let speed = (w.east_mps * w.east_mps + w.north_mps * w.north_mps).sqrt();
            let full = speed / speed * (w.east_mps * 1.0 + w.north_mps * 0.0);
            assert_eq!(nil, w);
            assert_eq!(nil.east_mps, full);
        }
    }

    #[test]
    fn a_negative_bias_never_reverses_the_wind() {
        let base = ConstantWind(Wind {
            east_mps: 1.0,
            north_mps: 0.0,
        });
        let w = PerturbedWind::new(&base, -3.0, 0.0).wind_at(0.0, 0.0, 0.0, 0.0);
        assert_eq!((w.east_mps, w.north_mps), (0.0, 0.0));
    }
}
