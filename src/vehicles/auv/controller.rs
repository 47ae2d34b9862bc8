//! The AUV controller of chapter 4: the shared speed and angular-rate loops with integral
//! errors (4.49)-(4.50), the attitude loop (4.41)-(4.45), thrust allocation, and the outer
//! loops of behaviors B1 (3-D trajectory, sec. 4.3), B2 (depth, attitude and speed,
//! sec. 4.4) and B3 (surface following, sec. 4.1.3: B1 with the depth command and the
//! roll/pitch commands taken from the surface).
//!
//! Every law is written once, generic over [`Real`], so that the checks differentiate the
//! code the simulator runs.

use crate::filter::CommandFilter;
use crate::real::{clip, Real};
use crate::vehicles::auv::attitude::{Rotation, Tilt};
use crate::vehicles::auv::plant::{drift, AuvParams, AuvState};
use nalgebra::{Matrix5, Vector5};

/// Gains of the AUV behaviors (ch. 5 uses one set for every behavior), in `f64`.
pub type AuvGains = crate::derivations::auv::gains::AuvLoopGains<f64>;

/// The command filters of every loop.
#[derive(Clone, Debug, PartialEq)]
pub struct AuvFilters {
    /// North and east position.
    pub ne: CommandFilter,
    /// Depth.
    pub d: CommandFilter,
    /// Altitude (B3's depth channel).
    pub a: CommandFilter,
    /// Roll, pitch, yaw.
    pub att: [CommandFilter; 3],
    /// Surge and heave speed.
    pub vel: [CommandFilter; 2],
    /// Roll, pitch and yaw rate.
    pub rate: [CommandFilter; 3],
}

/// The controller's states: filters (position, rate), `xi` signals, integral errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AuvCtlState<T> {
    /// `n_c, e_c, d_c` filters.
    pub pos: [(T, T); 3],
    /// `phi_c, theta_c, psi_c` filters.
    pub att: [(T, T); 3],
    /// `u_c, w_c` filters.
    pub vel: [(T, T); 2],
    /// `p_c, q_c, r_c` filters.
    pub rate: [(T, T); 3],
    /// `xi_n, xi_e, xi_d`.
    pub xi_ned: [T; 3],
    /// `xi_phi, xi_theta, xi_psi`.
    pub xi_att: [T; 3],
    /// `e_u, e_w, e_p, e_q, e_r`.
    pub e: [T; 5],
}

/// What a behavior's outer loop asks of the shared loops.
#[derive(Clone, Copy, Debug)]
pub enum OuterLoop<T> {
    /// B1 / B3: track `p_c_o` (B3: its depth from the surface), with roll and pitch
    /// commands; yaw, surge and heave commands from (4.21)-(4.23).
    Trajectory {
        /// `n_c_o, e_c_o, d_c_o`.
        p_c_o: [T; 3],
        /// `phi_c_o, theta_c_o`.
        att_c_o: [T; 2],
        /// Take the yaw solution with `u_c_o < 0`.
        reverse: bool,
        /// Use the altitude gain and filter for the depth channel (B3).
        altitude: bool,
    },
    /// B2: depth, attitude and speed commands.
    Depth {
        /// `d_c_o`.
        d_c_o: T,
        /// `phi_c_o, theta_c_o, psi_c_o`.
        att_c_o: [T; 3],
        /// `u_c_o`.
        u_c_o: T,
    },
}

/// The AUV's behaviors (ch. 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AuvBehavior {
    /// 3-D trajectory tracking (sec. 4.3).
    B1,
    /// Depth, attitude and speed (sec. 4.4).
    B2,
    /// Surface following at an altitude (sec. 4.5).
    B3,
}

impl crate::system::Behavior for AuvBehavior {
    const ALL: &'static [Self] = &[AuvBehavior::B1, AuvBehavior::B2, AuvBehavior::B3];

    fn name(self) -> &'static str {
        match self {
            AuvBehavior::B1 => "B1",
            AuvBehavior::B2 => "B2",
            AuvBehavior::B3 => "B3",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

impl<T> OuterLoop<T> {
    /// The behavior this outer loop belongs to.
    pub fn behavior(&self) -> AuvBehavior {
        match self {
            OuterLoop::Trajectory { altitude: false, .. } => AuvBehavior::B1,
            OuterLoop::Depth { .. } => AuvBehavior::B2,
            OuterLoop::Trajectory { altitude: true, .. } => AuvBehavior::B3,
        }
    }
}

/// The control, the controller derivatives and the raw commands of one evaluation.
#[derive(Clone, Copy, Debug)]
pub struct AuvControl<T> {
    /// Requested wrench `[Fu, Fw, tau_p, tau_q, tau_r]`.
    pub wrench: Vector5<T>,
    /// Derivatives of the controller states.
    pub d: AuvCtlState<T>,
    /// Raw commands `[n, e, d, phi, theta, psi, u, w, p, q, r]_c^o` (NaN where undefined).
    pub raw: [f64; 11],
    /// The yaw equation (4.21) had no exact solution and was clipped, or the desired
    /// horizontal speed was below Assumption 1's bound and the heading was held.
    pub yaw_fallback: bool,
}

/// Forms of the control law as the dissertation prints them, where they differ from the
/// forms that make the Lyapunov algebra close (`proofs/ERRATA.md`). All `false` in normal
/// use; the errata tests switch one on to show the printed form breaks `V' = -W`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PrintedForms {
    /// (4.5)-(4.6): `F = M(F_n - ...)`, the drift force scaled by the mass.
    pub force_law: bool,
    /// (4.62): `w_bs = (Omega^T nu_Theta)_3 / p2w` instead of `B^T nu_ned / p2w`.
    pub w_backstep: bool,
    /// (4.67)/(4.69): `xi_d' = -Kd xi_d + (w - w_c_o)` instead of `c(theta)c(phi)(w_c - w_c_o)`.
    pub xi_d: bool,
    /// Notation section: `T_nc` with the filtered `phi_c, theta_c` instead of the measured angles.
    pub t_nc_commanded: bool,
}

/// Assumption 1's bound on the desired horizontal speed `|(a, b)|` in (4.21) (m/s): below
/// it the heading is held. At a leg start the desired speed ramps up from 0, and at large
/// roll a small lateral drift would otherwise swing the yaw command by tens of degrees.
pub const MIN_HORIZONTAL_SPEED: f64 = 0.05;

/// The AUV controller: model, gains, filters, allocation.
#[derive(Clone, Debug, PartialEq)]
pub struct AuvController {
    /// The controller's model of the vehicle.
    pub model: AuvParams,
    /// Gains of B1, B2, B3 (chapter 5 uses one set for all three).
    pub gains: [AuvGains; 3],
    /// Filters.
    pub filters: AuvFilters,
    /// Fault `drop-backstepping`: leave out the psi, u, w and omega backstepping terms.
    pub drop_backstepping: bool,
    /// Fault `drop-integral`: the control law leaves out its integral action (the
    /// `-Ki e` terms of (4.49)-(4.50)); `e` is still integrated.
    pub drop_integral: bool,
    /// Fault `flip-roll-sign`: allocate with the roll row of (3.12) instead of (3.15)'s.
    pub flip_roll_sign: bool,
    /// The dissertation's printed forms (errata), all off by default.
    pub printed: PrintedForms,
}

/// `g(psib) = [(cos psib - 1)/psib, sin psib / psib]` from `psib` and its sine and cosine
/// `(s, c)`, with its series near 0.
pub fn g_of<T: Real>(x: T, (s, c): (T, T)) -> [T; 2] {
    if x.value().abs() < 1e-4 {
        T::approximation("the series of g(psib) for |psib| < 1e-4");
        let x2 = x * x;
        [
            -x / T::c(2.0) + x * x2 / T::c(24.0),
            T::one() - x2 / T::c(6.0) + x2 * x2 / T::c(120.0),
        ]
    } else {
        [(c - T::one()) / x, s / x]
    }
}

impl AuvController {
    /// The allocation matrix the controller inverts (the plant's, or under the fault the
    /// printed (3.12) roll row).
    pub fn allocation(&self) -> Matrix5<f64> {
        let mut l = self.model.allocation();
        if self.flip_roll_sign {
            l[(2, 1)] = -l[(2, 1)];
            l[(2, 3)] = -l[(2, 3)];
        }
        l
    }

    /// Thrusts (N) for a wrench `[Fu, Fw, tau_p, tau_q, tau_r]`: the inverse of
    /// [`AuvController::allocation`] in closed form (the horizontal pair from `Fu`, `tau_r`;
    /// `T4` from `Fw`, `tau_q`; the forward vertical pair from the rest and `tau_p`), so the
    /// integration hot path inverts no matrix. The vehicle file is checked to make it regular.
    pub fn allocate<T: Real>(&self, wrench: &Vector5<T>) -> Vector5<T> {
        let a = &self.model;
        let two = T::c(2.0);
        let roll_sign = if self.flip_roll_sign { -1.0 } else { 1.0 };
        let [fu, fw, tp, tq, tr] = [wrench[0], wrench[1], wrench[2], wrench[3], wrench[4]];
        let t4 = (tq + T::c(a.lrx) * fw) / (T::c(a.lrx) + T::c(a.lfx));
        let pair = fw - t4; // T1 + T3
        let diff = tp * T::c(roll_sign) / T::c(a.lry); // T1 - T3
        let horizontal = tr / T::c(a.lby); // T0 - T2
        Vector5::new(
            (fu + horizontal) / two,
            (pair + diff) / two,
            (fu - horizontal) / two,
            (pair - diff) / two,
            t4,
        )
    }

    /// One evaluation: measured plant state `y` (`att`: its attitude's [`Rotation`]),
    /// controller state `s`, outer loop `outer`.
    pub fn control<T: Real>(&self, y: &AuvState<T>, att: &Rotation<T>, s: &AuvCtlState<T>, outer: &OuterLoop<T>) -> AuvControl<T> {
        let tilt = att.tilt;
        let g = &self.gains[outer.behavior() as usize];
        let fl = &self.filters;
        let mut d = AuvCtlState {
            pos: [(T::zero(), T::zero()); 3],
            att: [(T::zero(), T::zero()); 3],
            vel: [(T::zero(), T::zero()); 2],
            rate: [(T::zero(), T::zero()); 3],
            xi_ned: [T::zero(); 3],
            xi_att: [T::zero(); 3],
            e: [T::zero(); 5],
        };
        let mut raw = [f64::NAN; 11];
        let bs = if self.drop_backstepping { T::zero() } else { T::one() };
        let p2 = g.p2.map(T::c);
        let att_c: [T; 3] = s.att.map(|f| f.0);
        let att_c_d: [T; 3] = s.att.map(|f| f.1);
        let mut yaw_fallback = false;

        // Outer loop: attitude commands, speed commands, backstepping terms.
        let (att_c_o, u_c_o, w_c_o, att_bs, u_bs, w_bs) = match *outer {
            OuterLoop::Trajectory {
                p_c_o,
                att_c_o,
                reverse,
                altitude,
            } => {
                let (k_d, f_d) = if altitude { (g.k_a, &fl.a) } else { (g.k_d, &fl.d) };
                let k = [g.k_ne, g.k_ne, k_d];
                let filters = [&fl.ne, &fl.ne, f_d];
                let mut pb = [T::zero(); 3];
                let mut u_ned_d = [T::zero(); 3];
                for i in 0..3 {
                    let (pc, pc_d) = s.pos[i];
                    d.pos[i] = filters[i].derivative(pc, pc_d, p_c_o[i]);
                    pb[i] = y.p[i] - pc;
                    u_ned_d[i] = -T::c(k[i]) * pb[i] + pc_d; // (4.17)
                    raw[i] = p_c_o[i].value();
                }
                let psi_c = att_c[2];
                let heading_c = Rotation::with_heading(tilt, psi_c);
                let (psi_c_o, body, fallback) = yaw_command(&heading_c, psi_c, y.vel[1], u_ned_d, reverse); // (4.21)-(4.23)
                yaw_fallback = fallback;
                let v = y.vel[1];
                let (cg, a_vec, b_vec) = position_coupling(&heading_c, att, y.att[2] - psi_c, y.vel);
                let t_nc = if self.printed.t_nc_commanded {
                    Rotation::new([att_c[0], att_c[1], psi_c])
                } else {
                    heading_c
                };
                let u_ned_c = t_nc.body_to_ned([s.vel[0].0, v, s.vel[1].0]);
                let nu: [T; 3] = std::array::from_fn(|i| pb[i] - s.xi_ned[i]);
                let xi_psi = s.xi_att[2];
                for i in 0..3 {
                    d.xi_ned[i] = -T::c(k[i]) * s.xi_ned[i] + cg[i] * xi_psi + (u_ned_c[i] - u_ned_d[i]);
                    // (4.36)
                }
                let psi_bs = (cg[0] * nu[0] + cg[1] * nu[1]) * bs; // (4.60)
                let u_bs = (a_vec[0] * nu[0] + a_vec[1] * nu[1] + a_vec[2] * nu[2]) / p2[0] * bs; // (4.61)
                let w_bs = if self.printed.w_backstep {
                    let nu_att: [T; 3] = std::array::from_fn(|i| y.att[i] - att_c[i] - s.xi_att[i]);
                    tilt.omega_transpose_times(nu_att)[2] / p2[1] * bs
                } else {
                    (b_vec[0] * nu[0] + b_vec[1] * nu[1] + b_vec[2] * nu[2]) / p2[1] * bs
                    // (4.62) corrected
                };
                (
                    [att_c_o[0], att_c_o[1], psi_c_o],
                    body[0],
                    body[2],
                    [T::zero(), T::zero(), psi_bs],
                    u_bs,
                    w_bs,
                )
            }
            OuterLoop::Depth { d_c_o, att_c_o, u_c_o } => {
                let (dc, dc_d) = s.pos[2];
                d.pos[2] = fl.d.derivative(dc, dc_d, d_c_o);
                raw[2] = d_c_o.value();
                let db = y.p[2] - dc;
                let Tilt { sf, cf, st, ct, .. } = tilt;
                let ctcf = ct * cf;
                let w_c_o = (st * y.vel[0] - ct * sf * y.vel[1] - T::c(g.k_d) * db + dc_d) / ctcf; // (4.66)
                d.xi_ned[2] = if self.printed.xi_d {
                    -T::c(g.k_d) * s.xi_ned[2] + (y.vel[2] - w_c_o)
                } else {
                    -T::c(g.k_d) * s.xi_ned[2] + ctcf * (s.vel[1].0 - w_c_o) // (4.67) corrected
                };
                let nu_d = db - s.xi_ned[2];
                let w_bs = ctcf * nu_d / p2[1] * bs; // (4.82)
                (att_c_o, u_c_o, w_c_o, [T::zero(); 3], T::zero(), w_bs)
            }
        };

        // Attitude loop (4.41)-(4.45), (4.63).
        let mut x = [T::zero(); 3];
        let mut nu_att = [T::zero(); 3];
        for i in 0..3 {
            d.att[i] = fl.att[i].derivative(att_c[i], att_c_d[i], att_c_o[i]);
            let attb = y.att[i] - att_c[i];
            x[i] = -T::c(g.k_att[i]) * attb + att_c_d[i] - att_bs[i];
            nu_att[i] = attb - s.xi_att[i];
            raw[3 + i] = att_c_o[i].value();
        }
        let w_c_o_rates = tilt.omega_inverse_times(x);
        let rate_c: [T; 3] = s.rate.map(|f| f.0);
        let comp = tilt.omega_times(std::array::from_fn(|i| rate_c[i] - w_c_o_rates[i]));
        d.xi_att = std::array::from_fn(|i| -T::c(g.k_att[i]) * s.xi_att[i] + comp[i]); // (4.45)
        let rate_bs = tilt.omega_transpose_times(nu_att).map(|v| v * bs);

        // Speed and rate loops (4.49)-(4.50).
        let (f, _) = drift(&self.model, y, &tilt);
        let vel_c_o = [u_c_o, w_c_o];
        let vel_meas = [y.vel[0], y.vel[2]];
        let vel_bs = [u_bs, w_bs];
        let mut wrench = Vector5::zeros();
        let mass = T::c(self.model.m);
        let ki = |k: usize| if self.drop_integral { T::zero() } else { T::c(g.ki[k]) };
        // (4.49)-(4.50): F = F_n + M(...); printed as F = M(F_n - ...), the drift force times M
        let drift_scale = |inertia: f64| if self.printed.force_law { T::c(inertia) } else { T::one() };
        for i in 0..2 {
            let (vc, vc_d) = s.vel[i];
            d.vel[i] = fl.vel[i].derivative(vc, vc_d, vel_c_o[i]);
            let vb = vel_meas[i] - vc;
            d.e[i] = vb;
            wrench[i] = mass * (-f[i] * drift_scale(self.model.m) - T::c(g.k_vel[i]) * vb - ki(i) * s.e[i] + vc_d - vel_bs[i]);
            raw[6 + i] = vel_c_o[i].value();
        }
        let inertia = [self.model.ixx, self.model.iyy, self.model.izz];
        for i in 0..3 {
            let (rc, rc_d) = s.rate[i];
            d.rate[i] = fl.rate[i].derivative(rc, rc_d, w_c_o_rates[i]);
            let rb = y.rate[i] - rc;
            d.e[2 + i] = rb;
            wrench[2 + i] =
                T::c(inertia[i]) * (-f[2 + i] - T::c(g.k_rate[i]) * rb - ki(2 + i) * s.e[2 + i] + rc_d - rate_bs[i] / p2[2 + i]);
            raw[8 + i] = w_c_o_rates[i].value();
        }
        AuvControl {
            wrench,
            d,
            raw,
            yaw_fallback,
        }
    }

    /// Compensated errors `[nu_n, nu_e, nu_d]`, `nu_Theta`, and `nu_k` for u, w, p, q, r,
    /// from the true plant state `x` and controller state `s`.
    pub fn compensated<T: Real>(&self, x: &AuvState<T>, s: &AuvCtlState<T>) -> ([T; 3], [T; 3], [T; 5]) {
        let nu_ned = std::array::from_fn(|i| x.p[i] - s.pos[i].0 - s.xi_ned[i]);
        let nu_att = std::array::from_fn(|i| x.att[i] - s.att[i].0 - s.xi_att[i]);
        let meas = [x.vel[0], x.vel[2], x.rate[0], x.rate[1], x.rate[2]];
        let cmd = [s.vel[0].0, s.vel[1].0, s.rate[0].0, s.rate[1].0, s.rate[2].0];
        (nu_ned, nu_att, std::array::from_fn(|i| meas[i] - cmd[i]))
    }

    /// `V` of behavior `b`, with integral errors shifted by `e_star`
    /// (sec. 4.3.5, 4.4.4): `1/2 |nu_pos|^2 + 1/2 |nu_Theta|^2 + 1/2 sum_k p2k (Kik (e_k - e*_k)^2 + nu_k^2)`,
    /// `nu_pos` all of `nu_ned` for B1 and B3 and `nu_d` for B2.
    pub fn lyapunov<T: Real>(&self, b: AuvBehavior, x: &AuvState<T>, s: &AuvCtlState<T>, e_star: &[f64; 5]) -> T {
        self.lyapunov_of(b, &self.compensated(x, s), s, e_star)
    }

    /// [`AuvController::lyapunov`] from the compensated errors `nu` of the state
    /// ([`AuvController::compensated`]), which the behaviors share.
    pub fn lyapunov_of<T: Real>(&self, b: AuvBehavior, nu: &([T; 3], [T; 3], [T; 5]), s: &AuvCtlState<T>, e_star: &[f64; 5]) -> T {
        let full_position = b != AuvBehavior::B2;
        let g = &self.gains[b as usize];
        let (nu_ned, nu_att, nu_k) = *nu;
        let half = T::c(0.5);
        let mut v = if full_position {
            half * (nu_ned[0] * nu_ned[0] + nu_ned[1] * nu_ned[1] + nu_ned[2] * nu_ned[2])
        } else {
            half * nu_ned[2] * nu_ned[2]
        };
        v += half * (nu_att[0] * nu_att[0] + nu_att[1] * nu_att[1] + nu_att[2] * nu_att[2]);
        for k in 0..5 {
            let e = s.e[k] - T::c(e_star[k]);
            v += half * T::c(g.p2[k]) * (T::c(g.ki[k]) * e * e + nu_k[k] * nu_k[k]);
        }
        v
    }

    /// `W` of behavior `b` (B3's depth channel has the altitude gain `Ka`).
    pub fn decrease<T: Real>(&self, b: AuvBehavior, x: &AuvState<T>, s: &AuvCtlState<T>) -> T {
        let full_position = b != AuvBehavior::B2;
        let g = &self.gains[b as usize];
        let k_depth = if b == AuvBehavior::B3 { g.k_a } else { g.k_d };
        let (nu_ned, nu_att, nu_k) = self.compensated(x, s);
        let mut w = T::c(k_depth) * nu_ned[2] * nu_ned[2];
        if full_position {
            w += T::c(g.k_ne) * (nu_ned[0] * nu_ned[0] + nu_ned[1] * nu_ned[1]);
        }
        for (k, nu) in g.k_att.iter().zip(nu_att) {
            w += T::c(*k) * nu * nu;
        }
        let k = [g.k_vel[0], g.k_vel[1], g.k_rate[0], g.k_rate[1], g.k_rate[2]];
        for i in 0..5 {
            w += T::c(k[i]) * T::c(g.p2[i]) * nu_k[i] * nu_k[i];
        }
        w
    }
}

/// The coefficients that couple the position errors to the yaw, surge and heave errors in
/// B1/B3 (appendix B): `C g(psi - psi_c)` (4.36), `A` and `B` (4.61)-(4.62), at the
/// measured roll, pitch and velocity turned to the filtered yaw `psi_c` (`heading_c`), and
/// the yaw error `psi_b = psi - psi_c` of the measured attitude `att` (its sine and cosine
/// by the angle difference, from the two headings'). Returns `(C g, A, B)`.
pub fn position_coupling<T: Real>(heading_c: &Rotation<T>, att: &Rotation<T>, psi_b: T, vel: [T; 3]) -> ([T; 3], [T; 3], [T; 3]) {
    let sin_b = att.sp * heading_c.cp - att.cp * heading_c.sp;
    let cos_b = att.cp * heading_c.cp + att.sp * heading_c.sp;
    let gg = g_of(psi_b, (sin_b, cos_b));
    let Tilt { sf, cf, st, ct, .. } = heading_c.tilt;
    let (sp, cp) = (heading_c.sp, heading_c.cp);
    let [u, v, w] = vel;
    let xv = ct * u + sf * st * v + cf * st * w;
    let yv = -cf * v + sf * w;
    let cmat = [[xv * cp + yv * sp, -xv * sp + yv * cp], [xv * sp - yv * cp, xv * cp + yv * sp]];
    let cg = [
        cmat[0][0] * gg[0] + cmat[0][1] * gg[1],
        cmat[1][0] * gg[0] + cmat[1][1] * gg[1],
        T::zero(),
    ];
    let a = [ct * cp, ct * sp, -st];
    let b = [sf * sp + cf * st * cp, -sf * cp + cf * st * sp, cf * ct];
    (cg, a, b)
}

/// The yaw command of (4.21): the heading at which the desired NED velocity `u_ned_d` is
/// reachable with the measured `phi, theta, v`, the solution with forward (or, when
/// `reverse`, backward) surge nearest the filtered `psi_c` (`heading_c`: the measured tilt
/// turned to `psi_c`), unwrapped next to it. Returns the command, `u_ned_d` in the body
/// frame at the commanded heading (4.22)-(4.23), and whether it fell back (clipped arccos,
/// or Assumption 1's horizontal speed bound).
///
/// The two solutions are `atan2(b, a) +- arccos(c / |(a, b)|)`. Each candidate's sine and
/// cosine come from `(b, a) / |(a, b)|` and the arccos's by the angle sum, and its sine and
/// cosine relative to `psi_c` by the angle difference; the nearer candidate is the one of
/// larger relative cosine (the wrapped distance is in `[0, pi]`, where the cosine falls),
/// and the command is `psi_c + atan2` of the chosen relative sine and cosine: one arc
/// tangent, the candidate's own derivative.
pub fn yaw_command<T: Real>(heading_c: &Rotation<T>, psi_c: T, v: T, u_ned_d: [T; 3], reverse: bool) -> (T, [T; 3], bool) {
    let tilt = heading_c.tilt;
    let Tilt { sf, cf, st, ct, .. } = tilt;
    let a = sf * st * u_ned_d[0] + cf * u_ned_d[1];
    let b = sf * st * u_ned_d[1] - cf * u_ned_d[0];
    let c = v - sf * ct * u_ned_d[2];
    let norm = (a * a + b * b).sqrt();
    if norm.value() < MIN_HORIZONTAL_SPEED {
        return (psi_c, heading_c.ned_to_body(u_ned_d), true);
    }
    let ratio = c / norm;
    let clipped = ratio.value().abs() > 1.0;
    let cos_delta = clip(ratio, -1.0, 1.0);
    // clipped, the arccos is 0 or pi, its sine 0 (and its derivative, as the clip's)
    let sin_delta = if clipped {
        T::zero()
    } else {
        (T::one() - cos_delta * cos_delta).sqrt()
    };
    let (sb, cb) = (b / norm, a / norm);
    // (the relative sine and cosine, the body-frame velocity, the score: larger is nearer)
    let mut best: Option<((T, T), [T; 3], f64)> = None;
    for sign in [T::one(), -T::one()] {
        let rot = Rotation {
            tilt,
            sp: sb * cos_delta + sign * cb * sin_delta,
            cp: cb * cos_delta - sign * sb * sin_delta,
        };
        let body = rot.ned_to_body(u_ned_d);
        let forward = if reverse { -body[0].value() } else { body[0].value() };
        let relative = (
            rot.sp * heading_c.cp - rot.cp * heading_c.sp,
            rot.cp * heading_c.cp + rot.sp * heading_c.sp,
        );
        // a backward solution only where neither is forward (cosines are in [-1, 1])
        let score = if forward > 0.0 {
            relative.1.value()
        } else {
            relative.1.value() - 4.0
        };
        if best.as_ref().is_none_or(|(_, _, s)| score > *s) {
            best = Some((relative, body, score));
        }
    }
    let ((sin_rel, cos_rel), body, _) = best.expect("two candidates");
    (psi_c + sin_rel.portable_atan2(cos_rel), body, clipped)
}

/// The AUV's command filters for the simulator.
pub fn auv_filters(f: &crate::derivations::auv::gains::AuvFilters) -> AuvFilters {
    AuvFilters {
        ne: crate::gains::filter(&f.ne),
        d: crate::gains::filter(&f.d),
        a: crate::gains::filter(&f.a),
        att: f.att.each_ref().map(crate::gains::filter),
        vel: f.vel.each_ref().map(crate::gains::filter),
        rate: f.rate.each_ref().map(crate::gains::filter),
    }
}
