//! What the sensors sense: the vehicle's true motion at a sample time, as the plant
//! integrates it.

use super::eskf::Nominal;
use nalgebra::{UnitQuaternion, Vector3};

/// The true motion at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth {
    /// Position (NED, m).
    pub p: Vector3<f64>,
    /// Velocity over ground (NED, m/s).
    pub v: Vector3<f64>,
    /// Attitude, body to NED.
    pub q: UnitQuaternion<f64>,
    /// Acceleration over ground (NED, m/s^2).
    pub accel: Vector3<f64>,
    /// Body rates (rad/s).
    pub omega: Vector3<f64>,
}

impl Truth {
    /// Roll, pitch, yaw (rad) of `q` (ZYX).
    pub fn euler(q: &UnitQuaternion<f64>) -> [f64; 3] {
        let (r, p, y) = q.euler_angles();
        [r, p, y]
    }

    /// The nominal state this truth is, with the IMU's true biases.
    pub fn state(&self, ba: Vector3<f64>, bg: Vector3<f64>) -> Nominal {
        Nominal {
            p: self.p,
            v: self.v,
            q: self.q,
            ba,
            bg,
        }
    }
}

/// Where a ray meets a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray (m).
    pub range: f64,
    /// Unit normal of the surface there (either side).
    pub normal: Vector3<f64>,
}

/// What the range sensors see: the scene's solid surfaces.
pub trait Scene: std::fmt::Debug + Send + Sync {
    /// Where the ray from `origin` along the unit vector `dir` (NED) first meets a solid
    /// surface within `max` m, if it does.
    fn ray(&self, origin: &Vector3<f64>, dir: &Vector3<f64>, max: f64) -> Option<Hit>;

    /// Whether the straight path from `a` to `b` is free of solid surfaces (an acoustic
    /// line of sight).
    fn clear(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
        let d = b - a;
        let len = d.norm();
        len == 0.0 || self.ray(a, &(d / len), len).is_none()
    }
}
