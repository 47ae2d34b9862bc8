//! The REMUS 100's equations of motion (proofs/remus100.md, eqs. M1-M8): Fossen's model of
//! the vehicle as his Marine Systems Simulator gives it (Python Vehicle Simulator,
//! `vehicles/remus100.py`; Fossen 2021, sec. 8.4.2), in the vector form
//!
//! ```text
//! eta' = J(eta) nu                                                           (M1)
//! M nu_r' + C(nu_r) nu_r + D(U_r) nu_r + g(eta) = tau + tau_ld + tau_cf       (M2)
//! nu' = nu_r' + [r v_c, -r u_c, 0, 0, 0, 0]                                   (M3)
//! delta' = (delta_c - sat(delta)) / T_delta,  n' = (n_c - sat(n)) / T_n        (M8)
//! ```
//!
//! with `nu_r = nu - [u_c, v_c, 0, 0, 0, 0]` the velocity relative to a horizontal current
//! of speed `V_c` from direction `beta_c` (`u_c = V_c cos(beta_c - psi)`,
//! `v_c = V_c sin(beta_c - psi)`); `M` the rigid body of a prolate spheroid about its
//! centre, with Lamb's added mass; `C` both Coriolis matrices with the Munk moments taken
//! out; `D` linear damping from time constants and damping ratios; `tau_ld` the hull's
//! lift and drag at the angle of attack, `tau_cf` the cross-flow drag by strip theory;
//! `tau` the propeller (M5), the rudder and the stern planes (M6); and the actuators'
//! first-order dynamics (M8).

use crate::real::Real;
use nalgebra::{Matrix6, SMatrix};
use serde::Deserialize;

/// The vehicle file's numbers (SI units, angles in degrees where the name says so).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RemusParams {
    /// Length `L` (m).
    pub length: f64,
    /// Hull diameter (m).
    pub diameter: f64,
    /// Water density (kg/m^3).
    pub density: f64,
    /// Gravity (m/s^2).
    pub gravity: f64,
    /// Centre of gravity from the body origin (the hull's centre) (m).
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub gravity_centre: [f64; 3],
    /// Centre of buoyancy from the body origin (m).
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub buoyancy_centre: [f64; 3],
    /// The hull's drag coefficient on its frontal area.
    pub drag_coefficient: f64,
    /// Added inertia in roll over the rigid body's `Ix`.
    pub roll_added_inertia: f64,
    /// Time constants of the linear damping in surge, sway (and heave) and yaw (s).
    pub damping_time_constants: [f64; 3],
    /// Relative damping in roll and pitch.
    pub damping_ratios: [f64; 2],
    /// One fin's area (m^2); the rudder and the stern planes are two fins each.
    pub fin_area: f64,
    /// Lift coefficients of the rudder and of the stern planes (per rad).
    pub fin_lift: [f64; 2],
    /// The fins' largest deflection (deg).
    pub fin_limit_deg: f64,
    /// The fins' time constant (s).
    pub fin_time_constant: f64,
    /// The propeller.
    pub propeller: Propeller,
}

/// The propeller (Allen et al. 2000; Wageningen B-series coefficients).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Propeller {
    /// Diameter (m).
    pub diameter: f64,
    /// Thrust deduction `t`.
    pub thrust_deduction: f64,
    /// `1 - w`, the advance speed over the vehicle's speed.
    pub advance_ratio: f64,
    /// `K_T` and `K_Q` at advance number 0.
    pub kt_kq_zero: [f64; 2],
    /// `K_T` and `K_Q` at `j_max`.
    pub kt_kq_max: [f64; 2],
    /// The advance number of the linear fits' far end.
    pub j_max: f64,
    /// The propeller's roll moment as the model applies it, over `rho D^5 K_Q n|n|`.
    pub roll_moment_scale: f64,
    /// Largest revolutions (rpm).
    pub max_rpm: f64,
    /// Time constant of the revolutions (s).
    pub time_constant: f64,
}

/// The forces at a state, split by what moves them ([`RemusPlant::forces`]).
#[derive(Clone, Copy, Debug)]
pub struct Forces<T> {
    /// Everything but the actuators: lift and drag, cross-flow drag, `-C nu_r`, `-D nu_r`
    /// and `-g(eta)`.
    pub other: [T; 6],
    /// The wrench of the rudder, the stern planes and the propeller per unit of each.
    pub columns: [[T; 6]; 3],
    /// `(delta_r, delta_s, n)`, clipped at their limits.
    pub actuators: [T; 3],
    /// `nu' - nu_r'` in surge and sway: the current's rate in the turning body frame (M3).
    pub current_rate: [T; 2],
}

/// The model the parameters give (M4): masses, restoring forces and damping.
#[derive(Clone, Debug, PartialEq)]
pub struct RemusPlant {
    /// The parameters.
    pub params: RemusParams,
    /// `M_RB` about the body origin.
    pub mrb: Matrix6<f64>,
    /// `M_A` (diagonal).
    pub ma: [f64; 6],
    /// The symmetric parts `(M + M^T)/2` of `M_RB` and `M_A`, of which the Coriolis
    /// matrices are built.
    symmetric: [Matrix6<f64>; 2],
    /// The hull's lift slope `C_La` and induced-drag factor `1 / (pi e AR)` (M7).
    lift: (f64, f64),
    /// `M^-1`, `M = M_RB + M_A`.
    pub m_inv: Matrix6<f64>,
    /// Weight `W` and buoyancy `B` (N): neutral, `B = W`.
    pub weight: f64,
    /// The linear damping's diagonal at zero speed.
    pub damping: [f64; 6],
    /// `S = 0.7 L d`, the hull's reference area for lift and drag (m^2).
    pub area: f64,
    /// `C_D0` on `S`.
    pub cd0: f64,
    /// The 2-D cross-flow drag coefficient (Hoerner's curve at beam over twice the draft 1/2).
    pub cd_2d: f64,
}

/// Hoerner's 2-D cross-flow drag coefficient against `B / 2T`, as digitized in Fossen's
/// toolbox (linear between the points, held past the ends).
const HOERNER: [(f64, f64); 20] = [
    (0.0109, 1.9661),
    (0.1766, 1.9657),
    (0.3530, 1.8976),
    (0.4519, 1.7872),
    (0.4728, 1.5837),
    (0.4929, 1.2786),
    (0.4933, 1.2108),
    (0.5585, 1.0836),
    (0.6464, 0.9986),
    (0.8336, 0.8796),
    (0.9880, 0.8284),
    (1.3081, 0.7599),
    (1.6392, 0.6914),
    (1.8600, 0.6571),
    (2.3129, 0.6307),
    (2.6000, 0.5962),
    (3.0088, 0.5868),
    (3.4508, 0.5859),
    (3.7379, 0.5599),
    (4.0031, 0.5593),
];

/// Hoerner's coefficient at `x = B / 2T`.
pub fn hoerner(x: f64) -> f64 {
    let (first, last) = (HOERNER[0], HOERNER[HOERNER.len() - 1]);
    if x <= first.0 {
        return first.1;
    }
    if x >= last.0 {
        return last.1;
    }
    let k = HOERNER.iter().position(|p| p.0 > x).expect("x is inside the table");
    let ((x0, y0), (x1, y1)) = (HOERNER[k - 1], HOERNER[k]);
    y0 + (x - x0) / (x1 - x0) * (y1 - y0)
}

/// `S(a)`, the cross-product matrix.
fn skew(a: [f64; 3]) -> SMatrix<f64, 3, 3> {
    SMatrix::<f64, 3, 3>::new(0.0, -a[2], a[1], a[2], 0.0, -a[0], -a[1], a[0], 0.0)
}

impl RemusPlant {
    /// The model of `params` (M4), or `None` if `M` is singular.
    pub fn new(params: RemusParams) -> Option<Self> {
        let p = &params;
        let (a, b) = (p.length / 2.0, p.diameter / 2.0);
        let m = 4.0 / 3.0 * std::f64::consts::PI * p.density * a * b * b;
        let ix = 0.4 * m * b * b;
        let iy = 0.2 * m * (a * a + b * b);
        // M_RB about the origin: H(r_g)^T diag(m, m, m, Ix, Iy, Iy) H(r_g)
        let mut h = Matrix6::<f64>::identity();
        h.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(p.gravity_centre).transpose());
        let mrb = h.transpose() * Matrix6::from_diagonal(&nalgebra::Vector6::new(m, m, m, ix, iy, iy)) * h;
        // Lamb's k-factors of the spheroid
        let e = (1.0 - (b / a) * (b / a)).sqrt();
        let log = libm::log((1.0 + e) / (1.0 - e));
        let alpha0 = 2.0 * (1.0 - e * e) / (e * e * e) * (0.5 * log - e);
        let beta0 = 1.0 / (e * e) - (1.0 - e * e) / (2.0 * e * e * e) * log;
        let k1 = alpha0 / (2.0 - alpha0);
        let k2 = beta0 / (2.0 - beta0);
        let e4 = e * e * e * e;
        let kp = e4 * (beta0 - alpha0) / ((2.0 - e * e) * (2.0 * e * e - (2.0 - e * e) * (beta0 - alpha0)));
        let ma = [m * k1, m * k2, m * k2, p.roll_added_inertia * ix, kp * iy, kp * iy];
        let total = mrb + Matrix6::from_diagonal(&nalgebra::Vector6::from_column_slice(&ma));
        let m_inv = total.try_inverse()?;
        let weight = m * p.gravity;
        let bg = p.gravity_centre[2] - p.buoyancy_centre[2];
        let w_roll = (weight * bg / total[(3, 3)]).sqrt();
        let w_pitch = (weight * bg / total[(4, 4)]).sqrt();
        let [t_surge, t_sway, t_yaw] = p.damping_time_constants;
        let [z_roll, z_pitch] = p.damping_ratios;
        let damping = [
            total[(0, 0)] / t_surge,
            total[(1, 1)] / t_sway,
            total[(2, 2)] / t_sway,
            total[(3, 3)] * 2.0 * z_roll * w_roll,
            total[(4, 4)] * 2.0 * z_pitch * w_pitch,
            total[(5, 5)] / t_yaw,
        ];
        let area = 0.7 * p.length * p.diameter;
        let cd0 = p.drag_coefficient * std::f64::consts::PI * b * b / area;
        let ma_matrix = Matrix6::from_diagonal(&nalgebra::Vector6::from_column_slice(&ma));
        let symmetric = [(mrb + mrb.transpose()) * 0.5, (ma_matrix + ma_matrix.transpose()) * 0.5];
        // the hull as a wing of span d and area S, Oswald efficiency 0.7
        let aspect = p.diameter * p.diameter / area;
        let slope = std::f64::consts::PI * aspect / (1.0 + (1.0 + (aspect / 2.0) * (aspect / 2.0)).sqrt());
        Some(RemusPlant {
            symmetric,
            lift: (slope, 1.0 / (std::f64::consts::PI * 0.7 * aspect)),
            cd_2d: hoerner(0.5),
            mrb,
            ma,
            m_inv,
            weight,
            damping,
            area,
            cd0,
            params,
        })
    }

    /// The fins' limit (rad).
    pub fn fin_limit(&self) -> f64 {
        self.params.fin_limit_deg.to_radians()
    }

    /// `x'` of `x = [eta (6), nu (6), delta_r, delta_s, n]` under the commands
    /// `[delta_r_c, delta_s_c, n_c]` (rad, rad, rpm) and the current `(V_c, beta_c)`
    /// (m/s, rad), into `out` (M1)-(M8).
    pub fn derivative<T: Real>(&self, x: &[T], command: [T; 3], current: (f64, f64), out: &mut [T]) {
        // M1
        let (eta, nu) = (&x[..6], &x[6..12]);
        let rot = crate::vehicles::kinematics::rotation(eta[3], eta[4], eta[5]);
        let ang = crate::vehicles::kinematics::angular(eta[3], eta[4]);
        let lin = crate::vehicles::kinematics::times(&rot, [nu[0], nu[1], nu[2]]);
        let rates = crate::vehicles::kinematics::times(&ang, [nu[3], nu[4], nu[5]]);
        out[..3].copy_from_slice(&lin);
        out[3..6].copy_from_slice(&rates);
        let f = self.forces(x, current);
        // M8: the actuators' lags, from their values clipped where they act
        let taus = [
            self.params.fin_time_constant,
            self.params.fin_time_constant,
            self.params.propeller.time_constant,
        ];
        for j in 0..3 {
            out[12 + j] = (command[j] - f.actuators[j]) / T::c(taus[j]);
        }
        let wrench: [T; 6] = std::array::from_fn(|i| (0..3).fold(f.other[i], |acc, j| acc + f.columns[j][i] * f.actuators[j]));
        for i in 0..6 {
            let mut acc = (0..6).fold(T::zero(), |acc, k| acc + T::c(self.m_inv[(i, k)]) * wrench[k]);
            if i < 2 {
                acc += f.current_rate[i];
            }
            out[6 + i] = acc;
        }
    }

    /// The forces at `x` in the current `(V_c, beta_c)`, split as `M nu_r' = other + sum_j
    /// columns_j a_j` with `a = (delta_r, delta_s, n)` the actuators clipped (M2-M8). Each
    /// column is the wrench of its actuator per unit of it (a fin's drag and the
    /// propeller's `n|n|` carry their own factor), so that a controller that inverts the
    /// columns ([`RemusPlant::accelerations`]) reads the plant's own arithmetic.
    pub fn forces<T: Real>(&self, x: &[T], current: (f64, f64)) -> Forces<T> {
        let p = &self.params;
        let rho = p.density;
        let (eta, nu) = (&x[..6], &x[6..12]);
        // M3: the current in the body frame
        let (speed, from) = current;
        let (sc, cc) = (T::c(from) - eta[5]).sincos();
        let (uc, vc) = (T::c(speed) * cc, T::c(speed) * sc);
        let nr: [T; 6] = [nu[0] - uc, nu[1] - vc, nu[2], nu[3], nu[4], nu[5]];
        let alpha = nr[2].portable_atan2(nr[0]);
        let u_over_ground = (nu[0] * nu[0] + nu[1] * nu[1] + nu[2] * nu[2]).sqrt();
        let ur = (nr[0] * nr[0] + nr[1] * nr[1] + nr[2] * nr[2]).sqrt();
        // M8: the actuators, clipped where they act
        let fin = self.fin_limit();
        let pr = &p.propeller;
        let actuators = [
            crate::real::clip(x[12], -fin, fin),
            crate::real::clip(x[13], -fin, fin),
            crate::real::clip(x[14], -pr.max_rpm, pr.max_rpm),
        ];
        let z = T::zero();
        // M5: the propeller, K_T and K_Q linear in the advance number forward; thrust and
        // torque per rpm
        let rps = actuators[2] / T::c(60.0);
        let d = pr.diameter;
        let (d4, d5) = (rho * d.powi(4) / 60.0, rho * d.powi(5) / 60.0);
        let [kt0, kq0] = pr.kt_kq_zero;
        let [ktm, kqm] = pr.kt_kq_max;
        let revs = rps.abs();
        let (x_prop, k_prop) = if rps.value() > 0.0 {
            let va = T::c(pr.advance_ratio / d) * u_over_ground;
            (
                T::c(d4) * (T::c(kt0) * revs + T::c((ktm - kt0) / pr.j_max) * va),
                T::c(d5) * (T::c(kq0) * revs + T::c((kqm - kq0) / pr.j_max) * va),
            )
        } else {
            (T::c(d4 * kt0) * revs, T::c(d5 * kq0) * revs)
        };
        let propeller = [
            T::c(1.0 - pr.thrust_deduction) * x_prop,
            z,
            z,
            T::c(pr.roll_moment_scale) * k_prop,
            z,
            z,
        ];
        // M6: rudder and stern planes, per radian (their drag with its own angle)
        let urh2 = nr[0] * nr[0] + nr[1] * nr[1];
        let urv2 = nr[0] * nr[0] + nr[2] * nr[2];
        let [clr, cls] = p.fin_lift;
        let y_r = -T::c(0.5 * rho * 2.0 * p.fin_area * clr) * urh2;
        let z_s = -T::c(0.5 * rho * 2.0 * p.fin_area * cls) * urv2;
        let x_fin = -p.length / 2.0;
        let rudder = [y_r * actuators[0], y_r, z, z, z, T::c(x_fin) * y_r];
        let planes = [z_s * actuators[1], z, z_s, z, -T::c(x_fin) * z_s, z];
        // M7: the hull's lift and drag at the angle of attack, and cross-flow drag
        let ld = self.lift_drag(alpha, ur);
        let cf = self.cross_flow(nr[1], nr[5]);
        // M2: C(nu_r) nu_r, D nu_r, g(eta)
        let c = self.coriolis(&nr);
        let decay = (T::c(-3.0) * ur).portable_exp();
        let mut damp: [T; 6] = std::array::from_fn(|i| T::c(self.damping[i]) * nr[i]);
        damp[0] *= decay;
        damp[1] *= decay;
        let g = self.restoring(eta[3], eta[4]);
        Forces {
            other: std::array::from_fn(|i| ld[i] + cf[i] - c[i] - damp[i] - g[i]),
            columns: [rudder, planes, propeller],
            actuators,
            current_rate: [nu[5] * vc, -nu[5] * uc],
        }
    }

    /// The propeller's thrust at `x` (N; M5) as the hull feels it, after the thrust
    /// deduction: its column's surge force times its revolutions.
    pub fn propeller_thrust(&self, x: &[f64]) -> f64 {
        let f = self.forces(x, (0.0, 0.0));
        f.columns[2][0] * f.actuators[2]
    }

    /// [`RemusPlant::propeller_thrust`] at `x` in percent of the thrust at the largest
    /// revolutions at the same speed.
    pub fn thrust_percent(&self, x: &[f64]) -> f64 {
        let mut full = x[..15].to_vec();
        full[14] = self.params.propeller.max_rpm;
        100.0 * self.propeller_thrust(x) / self.propeller_thrust(&full)
    }

    /// The body accelerations `rows` of `nu'` that forces `f` give (M2-M3), split as `a0 +
    /// G a`: `a0` those of everything but the actuators (with the current's rate), `G[i][j]`
    /// row `i`'s per unit of actuator `j` (the rudder, the stern planes, the propeller).
    pub fn accelerations<T: Real>(&self, f: &Forces<T>, rows: [usize; 3]) -> ([T; 3], [[T; 3]; 3]) {
        let row = |i: usize, w: &[T; 6]| (0..6).fold(T::zero(), |acc, k| acc + T::c(self.m_inv[(i, k)]) * w[k]);
        let a0 = rows.map(|i| {
            let a = row(i, &f.other);
            if i < 2 {
                a + f.current_rate[i]
            } else {
                a
            }
        });
        let g = rows.map(|i| std::array::from_fn(|j| row(i, &f.columns[j])));
        (a0, g)
    }

    /// `(C_RB(nu_r) + C_A(nu_r)) nu_r`, with `C_A`'s Munk moment and pitch terms taken out
    /// (as the peer model does: without quadratic rotational damping they destabilize it).
    fn coriolis<T: Real>(&self, nr: &[T; 6]) -> [T; 6] {
        let c_of = |sym: &Matrix6<f64>, munk_out: bool| -> Matrix6<T> {
            let t1: [T; 3] = std::array::from_fn(|i| (0..6).fold(T::zero(), |a, j| a + T::c(sym[(i, j)]) * nr[j]));
            let t2: [T; 3] = std::array::from_fn(|i| (0..6).fold(T::zero(), |a, j| a + T::c(sym[(3 + i, j)]) * nr[j]));
            let neg_skew = |a: [T; 3]| [[T::zero(), a[2], -a[1]], [-a[2], T::zero(), a[0]], [a[1], -a[0], T::zero()]];
            let (s1, s2) = (neg_skew(t1), neg_skew(t2));
            let mut c = Matrix6::<T>::zeros();
            for i in 0..3 {
                for j in 0..3 {
                    c[(i, 3 + j)] = s1[i][j];
                    c[(3 + i, j)] = s1[i][j];
                    c[(3 + i, 3 + j)] = s2[i][j];
                }
            }
            if munk_out {
                for (i, j) in [(4, 0), (0, 4), (4, 2), (2, 4), (5, 0), (0, 5), (5, 1), (1, 5)] {
                    c[(i, j)] = T::zero();
                }
            }
            c
        };
        let c = c_of(&self.symmetric[0], false) + c_of(&self.symmetric[1], true);
        std::array::from_fn(|i| (0..6).fold(T::zero(), |a, j| a + c[(i, j)] * nr[j]))
    }

    /// `g(eta)` about the origin, for weight `W` at `r_g` and buoyancy `B = W` at `r_b`.
    fn restoring<T: Real>(&self, phi: T, theta: T) -> [T; 6] {
        let (w, b) = (self.weight, self.weight);
        let (rg, rb) = (self.params.gravity_centre, self.params.buoyancy_centre);
        let ((sf, cf), (st, ct)) = (phi.sincos(), theta.sincos());
        let m: [f64; 3] = std::array::from_fn(|i| rg[i] * w - rb[i] * b);
        let wb = T::c(w - b);
        [
            wb * st,
            -wb * ct * sf,
            -wb * ct * cf,
            T::c(-m[1]) * ct * cf + T::c(m[2]) * ct * sf,
            T::c(m[2]) * st + T::c(m[0]) * ct * cf,
            T::c(-m[0]) * ct * sf - T::c(m[1]) * st,
        ]
    }

    /// The hull as a wing of span `d` and area `S` at angle of attack `alpha` and relative
    /// speed `U_r`: linear lift and induced drag (Beard and McLain 2012), in the body frame.
    fn lift_drag<T: Real>(&self, alpha: T, ur: T) -> [T; 6] {
        let (slope, induced) = self.lift;
        let cl = T::c(slope) * alpha;
        let cd = T::c(self.cd0) + cl * cl * T::c(induced);
        let q = T::c(0.5 * self.params.density * self.area) * ur * ur;
        let (drag, lift) = (q * cd, q * cl);
        let (sa, ca) = alpha.sincos();
        let z = T::zero();
        [-(ca * drag) + sa * lift, z, -(sa * drag) - ca * lift, z, z, z]
    }

    /// Cross-flow drag in sway and yaw by strip theory over 21 strips of `L / 20`.
    fn cross_flow<T: Real>(&self, v: T, r: T) -> [T; 6] {
        let (l, d) = (self.params.length, self.params.diameter);
        let dx = l / 20.0;
        let k = 0.5 * self.params.density * d * self.cd_2d * dx;
        let (mut y, mut n) = (T::zero(), T::zero());
        let mut xl = -l / 2.0;
        for _ in 0..=20 {
            let s = v + T::c(xl) * r;
            let ucf = s.abs() * s;
            y -= T::c(k) * ucf;
            n -= T::c(k * xl) * ucf;
            xl += dx;
        }
        let z = T::zero();
        [z, y, z, z, z, n]
    }
}
