//! Apparent (added) mass and inertia of a ram-air canopy: the air it drags along.
//! Estimates after Lissaman & Brown (1993) for a canopy of span b, chord c, thickness
//! t and arc height a; diagonal, about the body axes, acting at the canopy (the
//! airframe's `offset_m` from the CG; see `SixDof` for the coupled equations). Off by
//! default, as in the thesis (Ch. 6).
//!
//! On the thesis parafoil it turns a straight glide into a stall (α ≈ 35°, 5 m/s)
//! within seconds: the Munk moment of the canopy's normal added mass, (C − A)·V² ≈
//! 66 N·m/rad at 1 km, outweighs the App. E tables' pitch stiffness, q̄·S·c·|Cm_α| ≈
//! 48 N·m/rad. That is the thesis's own finding ("removing the apparent mass part …
//! resulted in the expected results"): the AVL tables are too weakly stable to carry it.

use super::airframe::CanopyShape;
use super::vec3::Vec3;

/// Added masses (kg) along body x, y, z and added inertias (kg·m²) about them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApparentMass {
    pub mass_kg: Vec3,
    pub inertia_kg_m2: Vec3,
}

impl ApparentMass {
    /// For air of density `rho_kg_m3`.
    pub fn estimate(shape: &CanopyShape, span_m: f64, chord_m: f64, rho_kg_m3: f64) -> Self {
        let (b, c) = (span_m, chord_m);
        let t = shape.thickness_ratio * c;
        let ts = shape.thickness_ratio;
        let a2 = shape.arc_ratio * shape.arc_ratio;
        let ar = b / c;
        let k = ar / (1.0 + ar);
        let a = 0.666 * (1.0 + 8.0 / 3.0 * a2) * t * t * b;
        let bm = 0.267 * (1.0 + 2.0 * a2 / (ts * ts) * ar * ar * (1.0 - ts * ts)) * t * t * c;
        let cm = 0.785 * (1.0 + 2.0 * a2 * (1.0 - ts * ts)).sqrt() * k * c * c * b;
        let p = 0.055 * k * c * c * b.powi(3);
        let q = 0.0308
            * k
            * (1.0 + std::f64::consts::PI / 6.0 * (1.0 + ar) * ar * a2 * ts * ts)
            * c.powi(4)
            * b;
        let r = 0.0555 * (1.0 + 8.0 * a2) * t * t * b.powi(3);
        ApparentMass {
            mass_kg: Vec3::new(a, bm, cm) * rho_kg_m3,
            inertia_kg_m2: Vec3::new(p, q, r) * rho_kg_m3,
        }
    }
}
