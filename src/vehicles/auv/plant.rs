//! The CETUS II AUV of chapter 3: kinematics (3.1)-(3.2) with (3.7)-(3.8), the reduced
//! dynamics (3.13)-(3.18) with Table 3.1, and the five thrusters (3.5)-(3.6).
//!
//! Conventions: NED tangent frame (`d` positive down), body x forward, y starboard, z down;
//! angles in radians. Thrust in newtons inside the model; percent only at the thruster
//! limit.

use crate::real::Real;
use crate::vehicles::auv::attitude::{Rotation, Tilt};
use nalgebra::{Matrix5, Vector5};
use serde::{Deserialize, Serialize};

/// Table 3.1, plus the sway drag `Xv`, `Xvv` the table does not give.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AuvParams {
    /// Mass (kg).
    pub m: f64,
    /// Weight (N).
    pub weight: f64,
    /// Buoyancy (N).
    pub buoyancy: f64,
    /// Surge drag, linear and quadratic.
    pub xu: f64,
    /// Quadratic surge drag.
    pub xuu: f64,
    /// Sway drag (not in Table 3.1; chosen, see the vehicle file).
    pub xv: f64,
    /// Quadratic sway drag (chosen).
    pub xvv: f64,
    /// Heave drag.
    pub zw: f64,
    /// Quadratic heave drag.
    pub zww: f64,
    /// Centre of buoyancy x (m).
    pub xb: f64,
    /// Centre of buoyancy y (m).
    pub yb: f64,
    /// Centre of buoyancy z (m).
    pub zb: f64,
    /// Roll inertia.
    pub ixx: f64,
    /// Roll drag.
    pub kp: f64,
    /// Quadratic roll drag.
    pub kpp: f64,
    /// Pitch inertia.
    pub iyy: f64,
    /// Pitch drag.
    pub mq: f64,
    /// Quadratic pitch drag.
    pub mqq: f64,
    /// Yaw inertia.
    pub izz: f64,
    /// Yaw drag.
    pub nr: f64,
    /// Quadratic yaw drag.
    pub nrr: f64,
    /// x-distance CG to the forward vertical thrusters T1, T3 (m).
    pub lrx: f64,
    /// y-distance CG to T1, T3 (m).
    pub lry: f64,
    /// x-distance CG to the rear vertical thruster T4 (m).
    pub lfx: f64,
    /// y-distance CG to the horizontal thrusters T0, T2 (m).
    pub lby: f64,
    /// Full thrust of a horizontal thruster (N): 23 * 4.45.
    pub full_horizontal: f64,
    /// Full thrust of a vertical thruster (N): 12 * 4.45.
    pub full_vertical: f64,
}

impl AuvParams {
    /// The 5x5 allocation matrix: `[Fu, Fw, tau_p, tau_q, tau_r] = L T`, T in newtons,
    /// (3.11)-(3.12) with the roll row signed as in (3.15): `tau_p = Lry (T1 - T3)`.
    pub fn allocation(&self) -> Matrix5<f64> {
        let (lrx, lry, lfx, lby) = (self.lrx, self.lry, self.lfx, self.lby);
        Matrix5::new(
            1.0, 0.0, 1.0, 0.0, 0.0, // Fu
            0.0, 1.0, 0.0, 1.0, 1.0, // Fw
            0.0, lry, 0.0, -lry, 0.0, // tau_p
            0.0, -lrx, 0.0, -lrx, lfx, // tau_q
            lby, 0.0, -lby, 0.0, 0.0, // tau_r
        )
    }

    /// The wrench `[Fu, Fw, tau_p, tau_q, tau_r]` of thrusts `[T0..T4]` (N): the
    /// allocation (3.5)-(3.6) applied term by term in its columns' order, so the numbers
    /// of `allocation() * thrust` without building the matrix at every evaluation.
    pub fn wrench<T: Real>(&self, t: &Vector5<T>) -> Vector5<T> {
        let c = T::c;
        let (lrx, lry, lfx, lby) = (self.lrx, self.lry, self.lfx, self.lby);
        Vector5::new(
            t[0] + t[2],
            t[1] + t[3] + t[4],
            c(lry) * t[1] + c(-lry) * t[3],
            c(-lrx) * t[1] + c(-lrx) * t[3] + c(lfx) * t[4],
            c(lby) * t[0] + c(-lby) * t[2],
        )
    }

    /// Whether thruster `k` is one of the horizontal pair (T0, T2).
    pub fn is_horizontal(k: usize) -> bool {
        k == 0 || k == 2
    }

    /// Full thrust of thruster `k` (N): T0, T2 horizontal, T1, T3, T4 vertical.
    pub fn full_thrust(&self, k: usize) -> f64 {
        if Self::is_horizontal(k) {
            self.full_horizontal
        } else {
            self.full_vertical
        }
    }

    /// Names and values of every field, for validation.
    pub fn fields(&self) -> [(&'static str, f64); 27] {
        [
            ("m", self.m),
            ("weight", self.weight),
            ("buoyancy", self.buoyancy),
            ("xu", self.xu),
            ("xuu", self.xuu),
            ("xv", self.xv),
            ("xvv", self.xvv),
            ("zw", self.zw),
            ("zww", self.zww),
            ("xb", self.xb),
            ("yb", self.yb),
            ("zb", self.zb),
            ("ixx", self.ixx),
            ("kp", self.kp),
            ("kpp", self.kpp),
            ("iyy", self.iyy),
            ("mq", self.mq),
            ("mqq", self.mqq),
            ("izz", self.izz),
            ("nr", self.nr),
            ("nrr", self.nrr),
            ("lrx", self.lrx),
            ("lry", self.lry),
            ("lfx", self.lfx),
            ("lby", self.lby),
            ("full_horizontal", self.full_horizontal),
            ("full_vertical", self.full_vertical),
        ]
    }

    /// Every drag coefficient (linear and quadratic) times `factor`, the rest unchanged.
    pub fn drag_scaled(&self, factor: f64) -> Self {
        let s = self.scaled(factor);
        Self {
            buoyancy: self.buoyancy,
            ..s
        }
    }

    /// Each field scaled by `factor` where it is a hydrodynamic or mass property (drag,
    /// inertia, buoyancy offset): the model error of a plant that differs from the model.
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            xu: self.xu * factor,
            xuu: self.xuu * factor,
            xv: self.xv * factor,
            xvv: self.xvv * factor,
            zw: self.zw * factor,
            zww: self.zww * factor,
            kp: self.kp * factor,
            kpp: self.kpp * factor,
            mq: self.mq * factor,
            mqq: self.mqq * factor,
            nr: self.nr * factor,
            nrr: self.nrr * factor,
            buoyancy: self.weight - (self.weight - self.buoyancy) * factor,
            ..self.clone()
        }
    }
}

/// `x |x|`, differentiable (derivative `2|x|`).
#[inline]
pub fn sq_abs<T: Real>(x: T) -> T {
    x * x.abs()
}

/// The plant's state, by name.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AuvState<T> {
    /// Position `[n, e, d]` (m).
    pub p: [T; 3],
    /// Attitude `[phi, theta, psi]` (rad).
    pub att: [T; 3],
    /// Body velocity `[u, v, w]` (m/s).
    pub vel: [T; 3],
    /// Body rates `[p, q, r]` (rad/s).
    pub rate: [T; 3],
}

impl<T: Real> AuvState<T> {
    /// From the first 12 entries of a state vector.
    pub fn from_slice(z: &[T]) -> Self {
        let z: &[T; 12] = z[..12].try_into().expect("the state holds the plant's 12");
        Self {
            p: [z[0], z[1], z[2]],
            att: [z[3], z[4], z[5]],
            vel: [z[6], z[7], z[8]],
            rate: [z[9], z[10], z[11]],
        }
    }
}

/// The drift terms `f` of `x' = f + control/inertia` for `u, w, p, q, r` and the sway
/// acceleration `v'` (3.13)-(3.18), at state `s` (of tilt `tilt`) with parameters `a`.
pub fn drift<T: Real>(a: &AuvParams, s: &AuvState<T>, tilt: &Tilt<T>) -> ([T; 5], T) {
    let [u, v, w] = s.vel;
    let [p, q, r] = s.rate;
    let Tilt { sf, cf, st, ct, .. } = *tilt;
    let wb = T::c(a.weight) - T::c(a.buoyancy);
    let b = T::c(a.buoyancy);
    let m = T::c(a.m);
    let fu = (-T::c(a.xu) * u - T::c(a.xuu) * sq_abs(u) - wb * st) / m;
    let fw = (-T::c(a.zw) * w - T::c(a.zww) * sq_abs(w) + wb * ct * cf) / m;
    let fp = (-T::c(a.kp) * p - T::c(a.kpp) * sq_abs(p) - T::c(a.yb) * b * ct * cf + T::c(a.zb) * b * ct * sf) / T::c(a.ixx);
    let fq = (-T::c(a.mq) * q - T::c(a.mqq) * sq_abs(q) + T::c(a.zb) * b * st + T::c(a.xb) * b * ct * cf) / T::c(a.iyy);
    let fr = (-T::c(a.nr) * r - T::c(a.nrr) * sq_abs(r) - T::c(a.xb) * b * ct * sf - T::c(a.yb) * b * st) / T::c(a.izz);
    let dv = (-T::c(a.xv) * v - T::c(a.xvv) * sq_abs(v) + wb * ct * sf) / m;
    ([fu, fw, fp, fq, fr], dv)
}

/// The plant: parameters, thruster limit, current.
#[derive(Clone, Debug, PartialEq)]
pub struct AuvPlant {
    /// The true parameters.
    pub params: AuvParams,
    /// Thruster limit in percent of full thrust (100 by default, 80 in the field tests).
    pub thrust_limit_pct: f64,
}

impl AuvPlant {
    /// Thrusts (N) after saturation at the limit, from requested thrusts (N).
    pub fn saturate<T: Real>(&self, t: Vector5<T>) -> Vector5<T> {
        // the two thruster kinds' limits, each formed once
        let limit = |full: f64| full * self.thrust_limit_pct / 100.0;
        let (horizontal, vertical) = (limit(self.params.full_horizontal), limit(self.params.full_vertical));
        Vector5::from_fn(|k, _| {
            let lim = if AuvParams::is_horizontal(k) { horizontal } else { vertical };
            crate::real::clip(t[k], -lim, lim)
        })
    }

    /// The 12 plant derivatives at state `s` (`rot`: its attitude's [`Rotation`]) under
    /// applied thrusts `thrust` (N) and NED current `current` (m/s).
    pub fn derivative<T: Real>(&self, s: &AuvState<T>, rot: &Rotation<T>, thrust: &Vector5<T>, current: [T; 3], out: &mut [T]) {
        let a = &self.params;
        let wrench = a.wrench(thrust);
        let pd = rot.body_to_ned(s.vel);
        let att_d = rot.tilt.omega_times(s.rate);
        let (f, dv) = drift(a, s, &rot.tilt);
        let m = T::c(a.m);
        out[0] = pd[0] + current[0];
        out[1] = pd[1] + current[1];
        out[2] = pd[2] + current[2];
        out[3..6].copy_from_slice(&att_d);
        out[6] = f[0] + wrench[0] / m;
        out[7] = dv;
        out[8] = f[1] + wrench[1] / m;
        out[9] = f[2] + wrench[2] / T::c(a.ixx);
        out[10] = f[3] + wrench[3] / T::c(a.iyy);
        out[11] = f[4] + wrench[4] / T::c(a.izz);
    }
}
