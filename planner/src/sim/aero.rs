//! Aerodynamic coefficients from an airframe's model: body-axis force and moment
//! coefficients for one flow state (thesis eq. 2.12–2.20).

use super::airframe::{AeroModel, AeroTables, Geometry, StabilityDerivatives};

/// Control deflections. `da` is the parafoil's asymmetric trailing-edge deflection
/// (fraction of full, + = right side down, turns right) or an airplane's aileron (rad).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    pub da: f64,
    pub de_rad: f64,
    pub dr_rad: f64,
}

/// The flow seen by the airframe: air-relative, body axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowState {
    pub airspeed_mps: f64,
    pub alpha_rad: f64,
    pub beta_rad: f64,
    /// Body rates p, q, r, rad/s.
    pub rates_rps: [f64; 3],
    pub alpha_dot_rps: f64,
}

/// Body-axis coefficients: forces CX, CY, CZ and moments Cl, Cm, Cn about the CG.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyCoefficients {
    pub cx: f64,
    pub cy: f64,
    pub cz: f64,
    pub cl: f64,
    pub cm: f64,
    pub cn: f64,
}

/// Nondimensional rates (p̂, q̂, r̂) and α̇̂ as the derivatives expect them.
fn hat_rates(geom: &Geometry, flow: &FlowState) -> ([f64; 3], f64) {
    let v2 = 2.0 * flow.airspeed_mps;
    let [p, q, r] = flow.rates_rps;
    (
        [
            p * geom.span_m / v2,
            q * geom.chord_m / v2,
            r * geom.span_m / v2,
        ],
        flow.alpha_dot_rps * geom.chord_m / v2,
    )
}

/// Coefficients for one flow state; `flow.airspeed_mps` must be > 0.
pub fn coefficients(
    model: &AeroModel,
    geom: &Geometry,
    flow: &FlowState,
    controls: &Controls,
) -> BodyCoefficients {
    match model {
        AeroModel::Tables(t) => from_tables(t, geom, flow, controls),
        AeroModel::Derivatives(d) => from_derivatives(d, geom, flow, controls),
    }
}

fn from_tables(
    t: &AeroTables,
    geom: &Geometry,
    flow: &FlowState,
    c: &Controls,
) -> BodyCoefficients {
    let alpha_deg = flow.alpha_rad.to_degrees();
    let at = Interp::new(&t.alpha_deg, alpha_deg);
    let ([ph, qh, rh], _) = hat_rates(geom, flow);
    let beta = flow.beta_rad;
    // Parasite drag along the relative wind, acting through the CG.
    let (sa, ca) = flow.alpha_rad.sin_cos();
    let (sb, cb) = beta.sin_cos();
    BodyCoefficients {
        cx: at.of(&t.CX) + at.of(&t.CX_q) * qh - t.CD_extra * ca * cb,
        cy: at.of(&t.CY_beta) * beta + at.of(&t.CY_p) * ph + at.of(&t.CY_r) * rh + t.CY_da * c.da
            - t.CD_extra * sb,
        cz: at.of(&t.CZ) + at.of(&t.CZ_q) * qh - t.CD_extra * sa * cb,
        cl: at.of(&t.Cl_beta) * beta + at.of(&t.Cl_p) * ph + at.of(&t.Cl_r) * rh + t.Cl_da * c.da,
        cm: at.of(&t.Cm) + at.of(&t.Cm_q) * qh,
        cn: at.of(&t.Cn_beta) * beta + at.of(&t.Cn_p) * ph + at.of(&t.Cn_r) * rh + t.Cn_da * c.da,
    }
}

fn from_derivatives(
    d: &StabilityDerivatives,
    geom: &Geometry,
    flow: &FlowState,
    c: &Controls,
) -> BodyCoefficients {
    let ([ph, qh, rh], adh) = hat_rates(geom, flow);
    let a = flow.alpha_rad;
    let b = flow.beta_rad;
    let cl_lift = d.CL0 + d.CL_alpha * a + d.CL_alpha_dot * adh + d.CL_q * qh + d.CL_de * c.de_rad;
    let dcl = cl_lift - d.CL0;
    let cd = d.CD0 + d.CD_alpha * a + d.CD_k * dcl * dcl;
    let (sa, ca) = a.sin_cos();
    BodyCoefficients {
        // Wind to body axes (eq. 2.17).
        cx: -cd * ca + cl_lift * sa,
        cy: d.CY_beta * b + d.CY_p * ph + d.CY_r * rh + d.CY_da * c.da + d.CY_dr * c.dr_rad,
        cz: -cd * sa - cl_lift * ca,
        cl: d.Cl_beta * b + d.Cl_p * ph + d.Cl_r * rh + d.Cl_da * c.da + d.Cl_dr * c.dr_rad,
        cm: d.Cm0 + d.Cm_alpha * a + d.Cm_alpha_dot * adh + d.Cm_q * qh + d.Cm_de * c.de_rad,
        cn: d.Cn_beta * b + d.Cn_p * ph + d.Cn_r * rh + d.Cn_da * c.da + d.Cn_dr * c.dr_rad,
    }
}

/// Piecewise-linear lookup position in a strictly increasing breakpoint list
/// (clamped at the ends), reused for every column at the same angle.
struct Interp {
    i: usize,
    f: f64,
}

impl Interp {
    fn new(xs: &[f64], x: f64) -> Interp {
        let n = xs.len();
        if x <= xs[0] {
            return Interp { i: 0, f: 0.0 };
        }
        if x >= xs[n - 1] {
            return Interp { i: n - 2, f: 1.0 };
        }
        let i = xs.partition_point(|&b| b <= x).saturating_sub(1).min(n - 2);
        Interp {
            i,
            f: (x - xs[i]) / (xs[i + 1] - xs[i]),
        }
    }

    fn of(&self, ys: &[f64]) -> f64 {
        ys[self.i] + (ys[self.i + 1] - ys[self.i]) * self.f
    }
}

/// Lift and drag coefficients from body-axis CX, CZ at angle of attack α (inverse of eq. 2.17).
pub fn lift_drag(cx: f64, cz: f64, alpha_rad: f64) -> (f64, f64) {
    let (sa, ca) = alpha_rad.sin_cos();
    (cx * sa - cz * ca, -cx * ca - cz * sa)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_between_and_clamps_outside_breakpoints() {
        let xs = [0.0, 10.0, 20.0];
        let ys = [1.0, 3.0, 7.0];
        assert_eq!(Interp::new(&xs, 5.0).of(&ys), 2.0);
        assert_eq!(Interp::new(&xs, 15.0).of(&ys), 5.0);
        assert_eq!(Interp::new(&xs, 10.0).of(&ys), 3.0);
        assert_eq!(Interp::new(&xs, -4.0).of(&ys), 1.0);
        assert_eq!(Interp::new(&xs, 40.0).of(&ys), 7.0);
    }

    #[test]
    fn lift_and_drag_round_trip_through_body_axes() {
        let (cl, cd, a) = (0.6_f64, 0.2_f64, 0.1_f64);
        let cx = -cd * a.cos() + cl * a.sin();
        let cz = -cd * a.sin() - cl * a.cos();
        let (l, d) = lift_drag(cx, cz, a);
        assert!((l - cl).abs() < 1e-12 && (d - cd).abs() < 1e-12);
    }
}
