//! The one integrator: classical Runge–Kutta on (latitude, longitude, altitude) with a
//! fixed step per stage, and the end of a stage located by bisection inside the last step.

use super::{PredictError, Stage, State, Velocity};
use crate::geo::EARTH_MEAN_RADIUS_M;
use crate::wind::WindField;

/// Bisection steps locating a stage's end: 2⁻¹⁴ of a 20 s step is 1.2 ms, a few mm of altitude.
const END_BISECTIONS: u32 = 14;

#[derive(Clone, Copy)]
struct Rates {
    dlat_deg_s: f64,
    dlon_deg_s: f64,
    dalt_m_s: f64,
}

fn rates(v: Velocity, s: &State) -> Rates {
    let r = EARTH_MEAN_RADIUS_M + s.alt_m;
    let cos_lat = s.lat_deg.to_radians().cos().max(1e-9);
    Rates {
        dlat_deg_s: (v.north_mps / r).to_degrees(),
        dlon_deg_s: (v.east_mps / (r * cos_lat)).to_degrees(),
        dalt_m_s: v.up_mps,
    }
}

fn advance(s: &State, k: Rates, dt: f64) -> State {
    State {
        t_s: s.t_s + dt,
        lat_deg: s.lat_deg + k.dlat_deg_s * dt,
        lon_deg: s.lon_deg + k.dlon_deg_s * dt,
        alt_m: s.alt_m + k.dalt_m_s * dt,
    }
}

/// One RK4 step of `dt` seconds.
pub fn rk4_step(stage: &dyn Stage, s: &State, wind: &dyn WindField, dt: f64) -> State {
    let f = |st: &State| rates(stage.velocity(st, wind), st);
    let k1 = f(s);
    let k2 = f(&advance(s, k1, dt / 2.0));
    let k3 = f(&advance(s, k2, dt / 2.0));
    let k4 = f(&advance(s, k3, dt));
    let mix = |a: f64, b: f64, c: f64, d: f64| (a + 2.0 * b + 2.0 * c + d) / 6.0;
    let k = Rates {
        dlat_deg_s: mix(k1.dlat_deg_s, k2.dlat_deg_s, k3.dlat_deg_s, k4.dlat_deg_s),
        dlon_deg_s: mix(k1.dlon_deg_s, k2.dlon_deg_s, k3.dlon_deg_s, k4.dlon_deg_s),
        dalt_m_s: mix(k1.dalt_m_s, k2.dalt_m_s, k3.dalt_m_s, k4.dalt_m_s),
    };
    advance(s, k, dt)
}

/// Altitude tolerance when landing a stage on its end altitude, m.
const END_ALT_TOL_M: f64 = 1e-6;

/// The state within step `dt` from `s` where the altitude reaches `end` (regula falsi,
/// Illinois variant: converges in a handful of RK4 steps).
fn land_on_altitude(
    stage: &dyn Stage,
    s: &State,
    next: &State,
    wind: &dyn WindField,
    dt: f64,
    end: f64,
) -> State {
    let (mut a, mut fa) = (0.0, s.alt_m - end);
    let (mut b, mut fb) = (dt, next.alt_m - end);
    let mut best = *next;
    for _ in 0..40 {
        if fb == fa {
            break;
        }
        let c = (b - fb * (b - a) / (fb - fa)).clamp(0.0, dt);
        let sc = rk4_step(stage, s, wind, c);
        let fc = sc.alt_m - end;
        best = sc;
        if fc.abs() < END_ALT_TOL_M {
            break;
        }
        if (fc < 0.0) != (fb < 0.0) {
            (a, fa) = (b, fb);
        } else {
            fa /= 2.0;
        }
        (b, fb) = (c, fc);
    }
    best
}

/// Integrates one stage from `start` until it reports done; returns every step's state,
/// the first being `start` and the last the state where the stage ended.
pub fn integrate(
    stage: &dyn Stage,
    start: State,
    wind: &dyn WindField,
    limit_s: f64,
) -> Result<Vec<State>, PredictError> {
    let dt = stage.step_s();
    if dt.is_nan() || dt <= 0.0 {
        return Err(PredictError::Invalid(format!(
            "stage {} has step {dt} s",
            stage.name()
        )));
    }
    let mut points = vec![start];
    let mut s = start;
    while !stage.is_done(&s) {
        if s.t_s - start.t_s > limit_s {
            return Err(PredictError::StageDidNotEnd {
                stage: stage.name(),
                limit_s,
            });
        }
        let next = rk4_step(stage, &s, wind, dt);
        if stage.is_done(&next) {
            if let Some(end) = stage.end_alt_m() {
                points.push(land_on_altitude(stage, &s, &next, wind, dt, end));
                break;
            }
            // Bisect the step for the moment the stage ends.
            let (mut lo, mut hi) = (0.0, dt);
            for _ in 0..END_BISECTIONS {
                let mid = 0.5 * (lo + hi);
                if stage.is_done(&rk4_step(stage, &s, wind, mid)) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            s = rk4_step(stage, &s, wind, hi);
            points.push(s);
            break;
        }
        s = next;
        points.push(s);
    }
    Ok(points)
}
