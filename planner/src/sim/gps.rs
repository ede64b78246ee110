//! Simulated GPS receiver: fix rate, latency, position/velocity noise and the fault
//! the thesis flights met (the EM-406A froze its altitude near 23.7 km).

use super::random::{normal, normal_pair};
use super::vec3::Vec3;
use rand_core::RngCore;

/// Receiver model. Noise: horizontal position error per axis is a first-order
/// Gauss–Markov process (GPS errors wander slowly rather than jump), vertical and
/// velocity errors likewise/white.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpsModel {
    pub rate_hz: f64,
    /// Time from measurement to the autopilot seeing the fix.
    pub latency_s: f64,
    /// 1-σ horizontal position error per axis, m.
    pub horizontal_sigma_m: f64,
    /// 1-σ vertical error, m.
    pub vertical_sigma_m: f64,
    /// Correlation time of the position errors, s.
    pub error_time_s: f64,
    /// 1-σ white velocity error per axis, m/s.
    pub velocity_sigma_mps: f64,
    pub fault: GpsFault,
}

impl Default for GpsModel {
    /// A 1 Hz receiver like the thesis's Garmin GPS 18 (≤ 15 m 95 %: ≈ 3 m σ per axis
    /// with WAAS), 0.2 s of NMEA-at-4800-baud latency.
    fn default() -> Self {
        Self {
            rate_hz: 1.0,
            latency_s: 0.2,
            horizontal_sigma_m: 3.0,
            vertical_sigma_m: 5.0,
            error_time_s: 60.0,
            velocity_sigma_mps: 0.1,
            fault: GpsFault::None,
        }
    }
}

impl GpsModel {
    /// No noise, no delay: for tests that isolate the guidance.
    pub fn perfect(rate_hz: f64) -> Self {
        Self {
            rate_hz,
            latency_s: 0.0,
            horizontal_sigma_m: 0.0,
            vertical_sigma_m: 0.0,
            error_time_s: 60.0,
            velocity_sigma_mps: 0.0,
            fault: GpsFault::None,
        }
    }
}

/// Injected receiver faults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GpsFault {
    None,
    /// EM-406A style: above `alt_m` the reported altitude sticks at the last value
    /// reported below it (position and velocity stay good).
    AltitudeFreezeAbove {
        alt_m: f64,
    },
    /// The reported altitude sticks at its value at `start_s` for `duration_s`.
    AltitudeFreezeWindow {
        start_s: f64,
        duration_s: f64,
    },
}

/// What the receiver reports; position as north/east metres in the simulation's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpsFix {
    /// When the fix was measured.
    pub time_s: f64,
    pub north_m: f64,
    pub east_m: f64,
    pub alt_m: f64,
    /// Course over ground, degrees true, [0, 360).
    pub course_deg: f64,
    pub ground_speed_mps: f64,
    pub climb_mps: f64,
}

/// Receiver state: error processes and the frozen altitude.
#[derive(Debug, Clone)]
pub struct GpsReceiver {
    pub model: GpsModel,
    err_n: f64,
    err_e: f64,
    err_u: f64,
    last_t: Option<f64>,
    frozen_alt: Option<f64>,
    last_reported_alt: Option<f64>,
    phi_gap_s: f64,
    phi: f64,
    phi_k: f64,
}

impl GpsReceiver {
    pub fn new(model: GpsModel, rng: &mut impl RngCore) -> Self {
        Self {
            model,
            err_n: model.horizontal_sigma_m * normal(rng),
            err_e: model.horizontal_sigma_m * normal(rng),
            err_u: model.vertical_sigma_m * normal(rng),
            last_t: None,
            frozen_alt: None,
            last_reported_alt: None,
            phi_gap_s: f64::NAN,
            phi: 0.0,
            phi_k: 0.0,
        }
    }

    /// Measure the true state (`pos` north/east/alt-up, `vel` north/east/down).
    pub fn measure(
        &mut self,
        t_s: f64,
        pos: Vec3,
        vel_ned: Vec3,
        rng: &mut impl RngCore,
    ) -> GpsFix {
        let m = &self.model;
        let (n1, n2) = normal_pair(rng);
        let (n3, n4) = normal_pair(rng);
        let (n5, n6) = normal_pair(rng);
        if let Some(t0) = self.last_t {
            // Exact discretisation of the Gauss–Markov process over the gap (the
            // factors are cached: fixes come at a steady rate).
            let gap = t_s - t0;
            if gap != self.phi_gap_s {
                self.phi_gap_s = gap;
                self.phi = (-gap / m.error_time_s).exp();
                self.phi_k = (1.0 - self.phi * self.phi).sqrt();
            }
            let (phi, k) = (self.phi, self.phi_k);
            self.err_n = phi * self.err_n + k * m.horizontal_sigma_m * n1;
            self.err_e = phi * self.err_e + k * m.horizontal_sigma_m * n2;
            self.err_u = phi * self.err_u + k * m.vertical_sigma_m * n3;
        }
        self.last_t = Some(t_s);
        let vn = vel_ned.x + m.velocity_sigma_mps * n4;
        let ve = vel_ned.y + m.velocity_sigma_mps * n5;
        let vd = vel_ned.z + m.velocity_sigma_mps * n6;
        let measured_alt = pos.z + self.err_u;
        let alt = match m.fault {
            GpsFault::None => measured_alt,
            GpsFault::AltitudeFreezeAbove { alt_m } => {
                if measured_alt > alt_m {
                    self.last_reported_alt.unwrap_or(alt_m)
                } else {
                    measured_alt
                }
            }
            GpsFault::AltitudeFreezeWindow {
                start_s,
                duration_s,
            } => {
                if t_s >= start_s && t_s < start_s + duration_s {
                    *self.frozen_alt.get_or_insert(measured_alt)
                } else {
                    measured_alt
                }
            }
        };
        self.last_reported_alt = Some(alt);
        GpsFix {
            time_s: t_s,
            north_m: pos.x + self.err_n,
            east_m: pos.y + self.err_e,
            alt_m: alt,
            course_deg: course_deg(ve, vn),
            ground_speed_mps: (vn * vn + ve * ve).sqrt(),
            climb_mps: -vd,
        }
    }
}

/// Course over ground, degrees clockwise from north in [0, 360): `rem_euclid(360.0)` of the
/// atan2 angle without its fmod (the angle is within ±180°, where that is one addition).
fn course_deg(east: f64, north: f64) -> f64 {
    let c = east.atan2(north).to_degrees();
    if c < 0.0 {
        c + 360.0
    } else {
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::random::run_rng;

    #[test]
    fn perfect_receiver_reports_the_truth_and_the_course_clockwise_from_north() {
        let mut rng = run_rng(0, 0);
        let mut gps = GpsReceiver::new(GpsModel::perfect(1.0), &mut rng);
        let fix = gps.measure(
            3.0,
            Vec3::new(10.0, 20.0, 500.0),
            Vec3::new(0.0, -5.0, 2.0),
            &mut rng,
        );
        assert_eq!((fix.north_m, fix.east_m, fix.alt_m), (10.0, 20.0, 500.0));
        assert!((fix.course_deg - 270.0).abs() < 1e-9);
        assert!((fix.ground_speed_mps - 5.0).abs() < 1e-12);
        assert_eq!(fix.climb_mps, -2.0);
    }

    #[test]
    fn course_is_the_wrapped_angle_bit_for_bit() {
        let mut vs: Vec<(f64, f64)> = vec![
            (0.0, 0.0),
            (-0.0, 0.0),
            (0.0, -0.0),
            (-0.0, -0.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (-1e-300, 5.0),
            (-1e-300, -5.0),
            (f64::NAN, 1.0),
        ];
        for k in 0..100_000 {
            let a = k as f64 * 0.000_733;
            vs.push((a.sin() * (1.0 + a), a.cos() * 3.0));
        }
        for (e, n) in vs {
            let want = e.atan2(n).to_degrees().rem_euclid(360.0);
            assert_eq!(course_deg(e, n).to_bits(), want.to_bits(), "{e} {n}");
        }
    }

    #[test]
    fn altitude_freezes_above_the_ceiling_and_recovers_below_it() {
        let mut rng = run_rng(0, 0);
        let model = GpsModel {
            fault: GpsFault::AltitudeFreezeAbove { alt_m: 23_700.0 },
            ..GpsModel::perfect(1.0)
        };
        let mut gps = GpsReceiver::new(model, &mut rng);
        let at = |gps: &mut GpsReceiver, t: f64, alt: f64, rng: &mut _| {
            gps.measure(t, Vec3::new(0.0, 0.0, alt), Vec3::ZERO, rng)
                .alt_m
        };
        assert_eq!(at(&mut gps, 0.0, 23_000.0, &mut rng), 23_000.0);
        assert_eq!(at(&mut gps, 1.0, 25_000.0, &mut rng), 23_000.0);
        assert_eq!(at(&mut gps, 2.0, 27_000.0, &mut rng), 23_000.0);
        assert_eq!(at(&mut gps, 3.0, 22_000.0, &mut rng), 22_000.0);
    }

    #[test]
    fn position_noise_has_the_configured_spread() {
        let mut rng = run_rng(5, 0);
        let model = GpsModel {
            error_time_s: 0.5, // nearly independent fixes at 1 Hz
            ..GpsModel::default()
        };
        let mut gps = GpsReceiver::new(model, &mut rng);
        let n = 20_000;
        let var = (0..n)
            .map(|k| {
                gps.measure(k as f64, Vec3::ZERO, Vec3::ZERO, &mut rng)
                    .north_m
                    .powi(2)
            })
            .sum::<f64>()
            / n as f64;
        assert!((var.sqrt() / 3.0 - 1.0).abs() < 0.03, "σ {}", var.sqrt());
    }
}
