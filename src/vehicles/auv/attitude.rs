//! The trigonometry of an attitude, taken once per evaluation and shared by the kinematics
//! (3.7)-(3.8), the restoring terms of the drift (3.13)-(3.18) and the control law
//! (4.17)-(4.63), which would otherwise each take the sines and cosines of the same angles.

use crate::real::Real;

/// Roll and pitch as `Omega(phi, theta)` (3.8) and the restoring terms use them: their
/// sines and cosines, and `tan theta`, `sec theta`.
#[derive(Clone, Copy, Debug)]
pub struct Tilt<T> {
    /// `sin phi`.
    pub sf: T,
    /// `cos phi`.
    pub cf: T,
    /// `sin theta`.
    pub st: T,
    /// `cos theta`.
    pub ct: T,
    /// `tan theta`.
    pub tt: T,
    /// `sec theta`.
    pub sec: T,
}

impl<T: Real> Tilt<T> {
    /// The tilt of roll `phi`, pitch `theta`.
    pub fn new(phi: T, theta: T) -> Self {
        let (sf, cf) = phi.sincos();
        let (st, ct) = theta.sincos();
        let sec = T::one() / ct;
        Tilt {
            sf,
            cf,
            st,
            ct,
            tt: st * sec,
            sec,
        }
    }

    /// `Omega(phi, theta) w` (3.8): body rates to Euler-angle rates.
    pub fn omega_times(&self, w: [T; 3]) -> [T; 3] {
        let Tilt { sf, cf, tt, sec, .. } = *self;
        [
            w[0] + sf * tt * w[1] + cf * tt * w[2],
            cf * w[1] - sf * w[2],
            sf * sec * w[1] + cf * sec * w[2],
        ]
    }

    /// `Omega^T x`.
    pub fn omega_transpose_times(&self, x: [T; 3]) -> [T; 3] {
        let Tilt { sf, cf, tt, sec, .. } = *self;
        [
            x[0],
            sf * tt * x[0] + cf * x[1] + sf * sec * x[2],
            cf * tt * x[0] - sf * x[1] + cf * sec * x[2],
        ]
    }

    /// `Omega^-1 x`: Euler-angle rates to body rates.
    pub fn omega_inverse_times(&self, x: [T; 3]) -> [T; 3] {
        let Tilt { sf, cf, st, ct, .. } = *self;
        [x[0] - st * x[2], cf * x[1] + sf * ct * x[2], -sf * x[1] + cf * ct * x[2]]
    }
}

/// A whole attitude: a tilt and a heading's sine and cosine, for `R(phi, theta, psi)` (3.7).
#[derive(Clone, Copy, Debug)]
pub struct Rotation<T> {
    /// Roll and pitch.
    pub tilt: Tilt<T>,
    /// `sin psi`.
    pub sp: T,
    /// `cos psi`.
    pub cp: T,
}

impl<T: Real> Rotation<T> {
    /// The rotation of `[phi, theta, psi]`.
    pub fn new(att: [T; 3]) -> Self {
        Rotation::with_heading(Tilt::new(att[0], att[1]), att[2])
    }

    /// `tilt` turned to heading `psi`.
    pub fn with_heading(tilt: Tilt<T>, psi: T) -> Self {
        let (sp, cp) = psi.sincos();
        Rotation { tilt, sp, cp }
    }

    /// `R v` (3.7): body to NED.
    pub fn body_to_ned(&self, v: [T; 3]) -> [T; 3] {
        let Tilt { sf, cf, st, ct, .. } = self.tilt;
        let (sp, cp) = (self.sp, self.cp);
        [
            ct * cp * v[0] + (cp * st * sf - cf * sp) * v[1] + (cf * cp * st + sf * sp) * v[2],
            ct * sp * v[0] + (cf * cp + st * sf * sp) * v[1] + (-cp * sf + cf * st * sp) * v[2],
            -st * v[0] + ct * sf * v[1] + ct * cf * v[2],
        ]
    }

    /// `R^T x`: NED to body.
    pub fn ned_to_body(&self, x: [T; 3]) -> [T; 3] {
        let Tilt { sf, cf, st, ct, .. } = self.tilt;
        let (sp, cp) = (self.sp, self.cp);
        [
            ct * cp * x[0] + ct * sp * x[1] - st * x[2],
            (cp * st * sf - cf * sp) * x[0] + (cf * cp + st * sf * sp) * x[1] + ct * sf * x[2],
            (cf * cp * st + sf * sp) * x[0] + (-cp * sf + cf * st * sp) * x[1] + ct * cf * x[2],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shared trigonometry gives the rotation and `Omega` of their definitions:
    /// `R^T R = I`, `Omega^-1 Omega = I`, and `R` against the product of the three
    /// elementary rotations.
    #[test]
    fn rotation_and_omega_are_their_definitions() {
        let mut worst = 0.0f64;
        for k in 0..50 {
            let a = [0.03 * k as f64 - 0.7, 0.025 * k as f64 - 0.6, 0.13 * k as f64 - 3.0];
            let r = Rotation::new(a);
            let v = [0.3, -1.1, 0.7];
            let back = r.ned_to_body(r.body_to_ned(v));
            let q = nalgebra::Rotation3::from_euler_angles(a[0], a[1], a[2]);
            let reference = q * nalgebra::Vector3::from(v);
            let rates = r.tilt.omega_inverse_times(r.tilt.omega_times(v));
            let t = r.tilt.omega_transpose_times(v);
            let m = nalgebra::Matrix3::from_fn(|i, j| {
                let mut e = [0.0; 3];
                e[j] = 1.0;
                r.tilt.omega_times(e)[i]
            });
            let t_ref = m.transpose() * nalgebra::Vector3::from(v);
            for i in 0..3 {
                worst = worst
                    .max((back[i] - v[i]).abs())
                    .max((r.body_to_ned(v)[i] - reference[i]).abs())
                    .max((rates[i] - v[i]).abs())
                    .max((t[i] - t_ref[i]).abs());
            }
        }
        assert!(worst < 1e-12, "largest defect {worst:e}");
    }
}
