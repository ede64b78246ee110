//! Minimal 3-vectors and unit quaternions: the few operations the rigid-body model needs,
//! kept local so the planner stays dependency-light for wasm.

use std::ops::{Add, Mul, Neg, Sub};

/// A 3-vector in whichever frame its owner names (body, NED).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vec3 {
    pub const ZERO: Vec3 = Vec3::new(0.0, 0.0, 0.0);

    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z }
    }

    pub fn dot(self, o: Vec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    pub fn cross(self, o: Vec3) -> Vec3 {
        Vec3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }

    pub fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    fn add(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl Sub for Vec3 {
    type Output = Vec3;
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl Neg for Vec3 {
    type Output = Vec3;
    fn neg(self) -> Vec3 {
        Vec3::new(-self.x, -self.y, -self.z)
    }
}

impl Mul<f64> for Vec3 {
    type Output = Vec3;
    fn mul(self, k: f64) -> Vec3 {
        Vec3::new(self.x * k, self.y * k, self.z * k)
    }
}

/// Attitude quaternion, scalar first, rotating body-frame vectors into the NED frame.
///
/// This is the thesis's `e` (eq. 2.35) with the scalar part first; its propagation
/// `q̇ = ½ q ⊗ (0, ω)` is eq. 2.38 with the ½ factor the OCR dropped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quat {
    pub w: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Quat {
    pub const IDENTITY: Quat = Quat {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// From 3-2-1 Euler angles (yaw ψ, then pitch θ, then roll φ), radians.
    pub fn from_euler(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> Quat {
        let (sr, cr) = (roll_rad * 0.5).sin_cos();
        let (sp, cp) = (pitch_rad * 0.5).sin_cos();
        let (sy, cy) = (yaw_rad * 0.5).sin_cos();
        Quat {
            w: cr * cp * cy + sr * sp * sy,
            x: sr * cp * cy - cr * sp * sy,
            y: cr * sp * cy + sr * cp * sy,
            z: cr * cp * sy - sr * sp * cy,
        }
    }

    /// 3-2-1 Euler angles (roll φ, pitch θ, yaw ψ), radians; yaw in (−π, π].
    pub fn to_euler(self) -> (f64, f64, f64) {
        let Quat { w, x, y, z } = self;
        let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
        let pitch = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
        let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
        (roll, pitch, yaw)
    }

    pub fn norm(self) -> f64 {
        (self.w * self.w + self.x * self.x + self.y * self.y + self.z * self.z).sqrt()
    }

    /// Back onto the unit sphere (eq. 2.37) after an integration step.
    pub fn normalized(self) -> Quat {
        let n = self.norm();
        Quat {
            w: self.w / n,
            x: self.x / n,
            y: self.y / n,
            z: self.z / n,
        }
    }

    /// Body vector expressed in NED.
    pub fn rotate(self, v: Vec3) -> Vec3 {
        let u = Vec3::new(self.x, self.y, self.z);
        let t = u.cross(v) * 2.0;
        v + t * self.w + u.cross(t)
    }

    /// NED vector expressed in body axes.
    pub fn rotate_inverse(self, v: Vec3) -> Vec3 {
        Quat {
            w: self.w,
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
        .rotate(v)
    }

    /// Time derivative for body rates `omega` (rad/s): `½ q ⊗ (0, ω)`.
    pub fn derivative(self, omega: Vec3) -> Quat {
        let Quat { w, x, y, z } = self;
        let (p, q, r) = (omega.x, omega.y, omega.z);
        Quat {
            w: 0.5 * (-x * p - y * q - z * r),
            x: 0.5 * (w * p + y * r - z * q),
            y: 0.5 * (w * q + z * p - x * r),
            z: 0.5 * (w * r + x * q - y * p),
        }
    }

    /// `self + k·d`, for Runge-Kutta stages (not normalised).
    pub fn add_scaled(self, d: Quat, k: f64) -> Quat {
        Quat {
            w: self.w + d.w * k,
            x: self.x + d.x * k,
            y: self.y + d.y * k,
            z: self.z + d.z * k,
        }
    }
}
