//! Three command-filtered backstepping chains for the underactuated torpedo
//! (proofs/remus100.md, C1-C9): heading `psi -> r -> delta_r`, depth `z -> zeta = sin(theta)
//! -> q -> delta_s` and speed `u -> n`. Each chain's last step is its actuator's own lag;
//! the velocity level `(r, q, u)` is driven by the three actuators together through the
//! model's accelerations `nu' = a0 + G a` (C5), which the controller inverts. Sway, heave
//! and roll are internal dynamics.
//!
//! ```text
//! z_k = x_k - x_c,k,  nub_k = z_k - xi_k  (k = psi, z, zeta, r, q, u),  z_a = a - a_c   (C1)
//! alpha_r = (psi_c' - k_psi z_psi - T_32 q) / T_33                                     (C2)
//! alpha_zeta = (c_theta (s_phi v + c_phi w) - z_c' + k_z z_z) / u                      (C3)
//! alpha_q = (zeta_c' - k_zeta z_zeta + c_theta s_phi r + (p_z/p_zeta) u nub_z) / (c_theta c_phi)  (C4)
//! alpha_a = G^-1 (v_c' - K_v z_v - Ki e - back - a0)                                   (C5)
//! a_cmd = a + T_a (a_c' - K_a z_a - P_a^-1 G^T P_v nub_v)                              (C6)
//! xi' = -K xi + g (x_c,next - alpha_next) + g xi_next,  e' = nub_v                     (C7)
//! V = 1/2 sum p_k nub_k^2 + 1/2 sum p_a z_a^2 + 1/2 sum p_v Ki e^2                     (C8)
//! ```

use super::plant::RemusPlant;
use crate::filter::CommandFilter;
use crate::real::Real;

/// One behavior's gains, over `f64` for the simulator (the exact ones are
/// [`crate::derivations::remus100::RemusGains`]).
pub type RemusGains<T = f64> = crate::derivations::remus100::RemusGains<T>;

/// The body-velocity entries of the velocity level `(r, q, u)`.
pub const VELOCITY_ROWS: [usize; 3] = [5, 4, 0];

/// The command filters of the nine chain states, in
/// [`crate::derivations::remus100::COORDINATES`] order: heading, depth and `zeta` (the
/// first two the mission's references, `zeta` the depth chain's virtual control); the
/// velocity level's; the actuators'.
#[derive(Clone, Debug, PartialEq)]
pub struct RemusFilters(pub [CommandFilter; 9]);

/// The controller's states at one instant.
#[derive(Clone, Copy, Debug)]
pub struct CtlState<T> {
    /// Each chain state's filtered command `x_c`.
    pub command: [T; 9],
    /// Its rate `x_c'`.
    pub rate: [T; 9],
    /// `xi` of the six states above the actuators.
    pub xi: [T; 6],
    /// The integral errors of `(r, q, u)`.
    pub e: [T; 3],
}

/// What the control law gives at one instant.
#[derive(Clone, Copy, Debug)]
pub struct Control<T> {
    /// The actuator commands `(delta_r, delta_s, n)` (C6), before their limits.
    pub command: [T; 3],
    /// Each chain filter's input: the references for heading, depth and speed, the virtual
    /// controls for the others.
    pub inputs: [T; 9],
    /// `xi'`.
    pub xi_rate: [T; 6],
    /// `e'`.
    pub e_rate: [T; 3],
}

/// The chain states `x = (psi, z, sin theta, r, q, u)` and the actuators `a` at plant
/// state `x`.
pub fn chain_states<T: Real>(x: &[T]) -> ([T; 6], [T; 3]) {
    let (s_theta, _) = x[4].sincos();
    ([x[5], x[2], s_theta, x[11], x[10], x[6]], [x[12], x[13], x[14]])
}

/// The compensated errors `(nub (6), z_a (3))` of (C1).
pub fn errors<T: Real>(x: &[T], c: &CtlState<T>) -> ([T; 6], [T; 3]) {
    let (s, a) = chain_states(x);
    (
        std::array::from_fn(|k| s[k] - c.command[k] - c.xi[k]),
        std::array::from_fn(|j| a[j] - c.command[6 + j]),
    )
}

/// The chains' couplings at plant state `x`: `u`, `cos(theta) cos(phi)`, `T_33`, and the
/// actuators' effects `G` on `(r, q, u)` with `a0` (the model's, without current).
pub struct Couplings<T> {
    /// `u` (the depth chain: `z' = -u zeta + ...`).
    pub u: T,
    /// `cos(theta) cos(phi)` (`zeta' = ... q`).
    pub pitch: T,
    /// `T_33 = cos(phi)/cos(theta)` (`psi' = ... r`).
    pub heading: T,
    /// `G[i][j]`: the acceleration of velocity `i` per unit of actuator `j`.
    pub effect: [[T; 3]; 3],
    /// `a0`: the accelerations of everything but the actuators.
    pub rest: [T; 3],
}

/// The couplings of `model` at `x` (C2-C5).
pub fn couplings<T: Real>(model: &RemusPlant, x: &[T]) -> Couplings<T> {
    let (c_phi, c_theta) = (x[3].sincos().1, x[4].sincos().1);
    let f = model.forces(x, (0.0, 0.0));
    let (rest, effect) = model.accelerations(&f, VELOCITY_ROWS);
    Couplings {
        u: x[6],
        pitch: c_theta * c_phi,
        heading: c_phi / c_theta,
        effect,
        rest,
    }
}

/// `x` with `G x = b` by Cramer's rule (the determinant is the envelope's to keep from 0).
fn solve<T: Real>(g: &[[T; 3]; 3], b: [T; 3]) -> [T; 3] {
    let det = |m: &[[T; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(g);
    std::array::from_fn(|j| {
        let mut m = *g;
        for (i, row) in m.iter_mut().enumerate() {
            row[j] = b[i];
        }
        det(&m) / d
    })
}

/// The controller: per-behavior gains, filters, its model of the vehicle; and the defects
/// the mutant tests plant.
#[derive(Clone, Debug, PartialEq)]
pub struct RemusController {
    /// Line, turn.
    pub gains: [RemusGains; 2],
    /// Command filters.
    pub filters: RemusFilters,
    /// The vehicle as the controller believes it is, its actuators acting at their states'
    /// values (the loop clips the commands, so that the states stay within the limits).
    pub model: RemusPlant,
    /// Defect: the backstepping terms `-P^-1 g^T P nub` left out of (C4)-(C6).
    pub drop_backstepping: bool,
    /// Defect: the integral action `-Ki e` left out of (C5).
    pub drop_integral: bool,
    /// Defect: the rudder's effect taken with the wrong sign where (C5)-(C7) invert it.
    pub flip_rudder: bool,
}

impl RemusController {
    /// The control law (C2)-(C7) of behavior `b` (0 line, 1 turn) at plant state `x` and
    /// controller state `c`, with the references `(psi, z, u)` of the mission.
    pub fn control<T: Real>(&self, b: usize, x: &[T], c: &CtlState<T>, reference: [f64; 3]) -> Control<T> {
        let g = &self.gains[b];
        let k = g.k.map(T::c);
        let p = g.p.map(T::c);
        let (s, a) = chain_states(x);
        let z: [T; 6] = std::array::from_fn(|i| s[i] - c.command[i]);
        let (nub, za) = errors(x, c);
        let mut cp = couplings(&self.model, x);
        if self.flip_rudder {
            cp.effect.iter_mut().for_each(|row| row[0] = -row[0]);
        }
        let ((s_phi, c_phi), (_, c_theta)) = (x[3].sincos(), x[4].sincos());
        let back = if self.drop_backstepping { T::zero() } else { T::one() };
        // C2: heading
        let t32 = s_phi / c_theta;
        let alpha_r = (c.rate[0] - k[0] * z[0] - t32 * x[10]) / cp.heading;
        // C3: depth, with zeta = sin(theta) its virtual control
        let f_z = c_theta * (s_phi * x[7] + c_phi * x[8]);
        let alpha_zeta = (f_z - c.rate[1] + k[1] * z[1]) / cp.u;
        // C4: zeta' = -c_theta s_phi r + c_theta c_phi q
        let alpha_q = (c.rate[2] - k[2] * z[2] + c_theta * s_phi * x[11] + back * p[1] / p[2] * cp.u * nub[1]) / cp.pitch;
        // C5: the velocity level through the three actuators
        let couple = [cp.heading * p[0] / p[3] * nub[0], cp.pitch * p[2] / p[4] * nub[2], T::zero()];
        let want: [T; 3] = std::array::from_fn(|i| {
            let mut w = c.rate[3 + i] - k[3 + i] * z[3 + i] - back * couple[i] - cp.rest[i];
            if !self.drop_integral {
                w -= T::c(g.ki[i]) * c.e[i];
            }
            w
        });
        let alpha_a = solve(&cp.effect, want);
        // C6: each actuator's command through its lag
        let lags = [
            self.model.params.fin_time_constant,
            self.model.params.fin_time_constant,
            self.model.params.propeller.time_constant,
        ];
        let command = std::array::from_fn(|j| {
            let cross = (0..3).fold(T::zero(), |acc, i| acc + cp.effect[i][j] * p[3 + i] * nub[3 + i]) / p[6 + j];
            a[j] + T::c(lags[j]) * (c.rate[6 + j] - k[6 + j] * za[j] - back * cross)
        });
        // C7: the compensating filters
        let gap = |i: usize, alpha: T| c.command[i] - alpha;
        let xi_rate = [
            -k[0] * c.xi[0] + cp.heading * (gap(3, alpha_r) + c.xi[3]),
            -k[1] * c.xi[1] - cp.u * (gap(2, alpha_zeta) + c.xi[2]),
            -k[2] * c.xi[2] + cp.pitch * (gap(4, alpha_q) + c.xi[4]),
            -k[3] * c.xi[3] + (0..3).fold(T::zero(), |acc, j| acc + cp.effect[0][j] * gap(6 + j, alpha_a[j])),
            -k[4] * c.xi[4] + (0..3).fold(T::zero(), |acc, j| acc + cp.effect[1][j] * gap(6 + j, alpha_a[j])),
            -k[5] * c.xi[5] + (0..3).fold(T::zero(), |acc, j| acc + cp.effect[2][j] * gap(6 + j, alpha_a[j])),
        ];
        Control {
            command,
            inputs: [
                T::c(reference[0]),
                T::c(reference[1]),
                alpha_zeta,
                alpha_r,
                alpha_q,
                T::c(reference[2]),
                alpha_a[0],
                alpha_a[1],
                alpha_a[2],
            ],
            xi_rate,
            e_rate: [nub[3], nub[4], nub[5]],
        }
    }

    /// `V` of behavior `b` (C8).
    pub fn lyapunov<T: Real>(&self, b: usize, x: &[T], c: &CtlState<T>) -> T {
        let g = &self.gains[b];
        let half = T::c(0.5);
        let chains = weighted(&errors(x, c), &g.p);
        let integral =
            c.e.iter()
                .zip(0..3)
                .fold(T::zero(), |acc, (e, j)| acc + T::c(g.p[3 + j] * g.ki[j]) * *e * *e);
        half * (chains + integral)
    }

    /// `W` of behavior `b`: `V' = -W` under the theorem's assumptions (C9).
    pub fn decrease<T: Real>(&self, b: usize, x: &[T], c: &CtlState<T>) -> T {
        let g = &self.gains[b];
        let pk: [f64; 9] = std::array::from_fn(|i| g.p[i] * g.k[i]);
        weighted(&errors(x, c), &pk)
    }
}

/// `sum w_i x_i^2` over the chains' errors `(nub, z_a)`.
fn weighted<T: Real>((nub, za): &([T; 6], [T; 3]), w: &[f64; 9]) -> T {
    nub.iter().chain(za).zip(w).fold(T::zero(), |acc, (x, w)| acc + T::c(*w) * *x * *x)
}
