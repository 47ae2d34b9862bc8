//! Vector CFBS with integral action for the fully actuated vehicle (proofs/bluerov2.md,
//! eqs. R7-R14): the pose loop commands a body velocity through command filters, the
//! velocity loop commands the wrench, and the over-actuated allocation turns the wrench
//! into eight thrusts.
//!
//! ```text
//! z1 = eta - eta_c,  alpha = J^-1 (eta_c' - K1 z1)                         (R7)
//! xi' = -K1 xi + J (nu_c - alpha),  nub = z1 - xi                          (R8)
//! z2 = nu - nu_c,  e' = z2                                                 (R9)
//! tau = M (nu_c' - K2 z2 - Ki e - P2^-1 J^T nub) + C(nu) nu + D(nu) nu + g(eta)  (R10)
//! f = B^+ tau                                                              (R11)
//! V = 1/2 |nub|^2 + 1/2 sum p2k z2k^2 + 1/2 sum p2k Kik ek^2                (R12)
//! W = nub^T K1 nub + sum p2k K2k z2k^2,  V' = -W                           (R13)
//! ```

use super::plant::{angular, angular_inverse, hydrodynamics, rotation, times, transpose_times, RovParams};
use crate::filter::CommandFilter;
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// One behavior's gains, over `f64` for the simulator (the exact ones are
/// [`crate::derivations::bluerov2::RovGains`]).
pub type RovGains<T = f64> = crate::derivations::bluerov2::RovGains<T>;

/// The command filters: one per pose coordinate (`eta_c`) and one per body velocity (`nu_c`).
#[derive(Clone, Debug, PartialEq)]
pub struct RovFilters {
    /// Pose commands.
    pub pose: [CommandFilter; 6],
    /// Velocity commands (the filtered virtual control).
    pub velocity: [CommandFilter; 6],
}

/// The controller's states at one instant.
#[derive(Clone, Copy, Debug)]
pub struct CtlState<T> {
    /// `eta_c`.
    pub eta_c: [T; 6],
    /// `eta_c'`.
    pub eta_c_rate: [T; 6],
    /// `nu_c`.
    pub nu_c: [T; 6],
    /// `nu_c'`.
    pub nu_c_rate: [T; 6],
    /// `xi`.
    pub xi: [T; 6],
    /// Integral errors `e`.
    pub e: [T; 6],
}

/// What the control law gives at one instant.
#[derive(Clone, Copy, Debug)]
pub struct Control<T> {
    /// The wrench asked of the thrusters.
    pub tau: [T; 6],
    /// The thrusts allocated to it (before the limits).
    pub thrust: SVector<T, 8>,
    /// `alpha`, the virtual velocity the velocity filters follow.
    pub alpha: [T; 6],
    /// `xi'`.
    pub xi_rate: [T; 6],
    /// `e'`.
    pub e_rate: [T; 6],
}

/// The compensated errors `(nub, z2)` of (R8)-(R9).
pub fn errors<T: Real>(eta: &[T], nu: &[T], c: &CtlState<T>) -> ([T; 6], [T; 6]) {
    let nub = std::array::from_fn(|i| eta[i] - c.eta_c[i] - c.xi[i]);
    let z2 = std::array::from_fn(|i| nu[i] - c.nu_c[i]);
    (nub, z2)
}

/// `J x` and `J^T x` for `J = diag(R, T)`.
fn j_times<T: Real>(eta: &[T], x: [T; 6], transpose: bool) -> [T; 6] {
    let r = rotation(eta[3], eta[4], eta[5]);
    let t = angular(eta[3], eta[4]);
    let (a, b) = ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
    let (p, q) = if transpose {
        (transpose_times(&r, a), transpose_times(&t, b))
    } else {
        (times(&r, a), times(&t, b))
    };
    [p[0], p[1], p[2], q[0], q[1], q[2]]
}

/// The controller: per-behavior gains, filters, its model of the vehicle and the
/// allocation it inverts; and the defects the mutant tests plant.
#[derive(Clone, Debug, PartialEq)]
pub struct RovController {
    /// Station keeping, trajectory tracking.
    pub gains: [RovGains; 2],
    /// Command filters.
    pub filters: RovFilters,
    /// The vehicle as the controller believes it is.
    pub model: RovParams,
    /// `B^+ = B^T (B B^T)^-1` of the model's allocation (R11).
    pub allocation_inverse: AllocationInverse,
    /// Defect: the backstepping term `-P2^-1 J^T nub` left out of (R10).
    pub drop_backstepping: bool,
    /// Defect: the integral action `-Ki e` left out of (R10).
    pub drop_integral: bool,
}

/// `B^+` of an allocation, exactly and rounded: the exact pseudo-inverse of the rationals
/// the allocation's entries stand for ([`crate::proof::constant::reading`]), so that
/// `B B^+ = I` holds in the code's exact reading (the proofs through the code,
/// [`crate::real::Real::exactly`]), and its `f64` rounding, which the simulation flies.
#[derive(Clone, Debug, PartialEq)]
pub struct AllocationInverse {
    /// Rounded.
    pub rounded: SMatrix<f64, 8, 6>,
    /// Exact, column-major as `rounded`.
    pub exact: Vec<crate::kernel::rational::Q>,
}

impl AllocationInverse {
    /// `B^+ tau`.
    pub fn times<T: Real>(&self, tau: &[T; 6]) -> SVector<T, 8> {
        SVector::<T, 8>::from_fn(|i, _| {
            (0..6).fold(T::zero(), |acc, j| {
                acc + T::exactly(self.rounded[(i, j)], &self.exact[i + 8 * j]) * tau[j]
            })
        })
    }
}

/// `B^+` of allocation `b` (full row rank: six independent wrench directions), or `None`.
pub fn allocation_inverse(b: &SMatrix<f64, 6, 8>) -> Option<AllocationInverse> {
    use crate::kernel::rational::{to_f64, Q};
    let read: Vec<Vec<Q>> = (0..6)
        .map(|i| {
            (0..8)
                .map(|j| crate::proof::constant::reading(b[(i, j)]))
                .collect::<Option<Vec<Q>>>()
        })
        .collect::<Option<_>>()?;
    let bp = crate::derivations::bluerov2::vehicle::pseudo_inverse(&read)?;
    let exact: Vec<Q> = (0..6).flat_map(|j| bp.iter().map(move |row| row[j].clone())).collect();
    let rounded = SMatrix::<f64, 8, 6>::from_column_slice(&exact.iter().map(to_f64).collect::<Vec<_>>());
    rounded
        .iter()
        .all(|x| x.is_finite())
        .then_some(AllocationInverse { rounded, exact })
}

impl RovController {
    /// The control law (R7)-(R11) of behavior `b` (0 station, 1 track) at plant state
    /// `(eta, nu)` and controller state `c`.
    pub fn control<T: Real>(&self, b: usize, eta: &[T], nu: &[T], c: &CtlState<T>) -> Control<T> {
        let g = &self.gains[b];
        let k1 = g.k1.map(T::c);
        let z1: [T; 6] = std::array::from_fn(|i| eta[i] - c.eta_c[i]);
        let (nub, z2) = errors(eta, nu, c);
        // alpha = J^-1 (eta_c' - K1 z1)
        let want: [T; 6] = std::array::from_fn(|i| c.eta_c_rate[i] - k1[i] * z1[i]);
        let r = rotation(eta[3], eta[4], eta[5]);
        let lin = transpose_times(&r, [want[0], want[1], want[2]]);
        let ang = times(&angular_inverse(eta[3], eta[4]), [want[3], want[4], want[5]]);
        let alpha = [lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]];
        let gap = j_times(eta, std::array::from_fn(|i| c.nu_c[i] - alpha[i]), false);
        let xi_rate = std::array::from_fn(|i| -k1[i] * c.xi[i] + gap[i]);
        let back = j_times(eta, nub, true);
        let md = self.model.mass_diagonal();
        let h = hydrodynamics(&self.model, eta, nu);
        let tau: [T; 6] = std::array::from_fn(|i| {
            let mut a = c.nu_c_rate[i] - T::c(g.k2[i]) * z2[i];
            if !self.drop_integral {
                a -= T::c(g.ki[i]) * c.e[i];
            }
            if !self.drop_backstepping {
                a -= back[i] / T::c(g.p2[i]);
            }
            T::c(md[i]) * a + h[i]
        });
        let thrust = self.allocation_inverse.times(&tau);
        Control {
            tau,
            thrust,
            alpha,
            xi_rate,
            e_rate: z2,
        }
    }

    /// `V` of behavior `b` (R12).
    pub fn lyapunov<T: Real>(&self, b: usize, eta: &[T], nu: &[T], c: &CtlState<T>) -> T {
        let g = &self.gains[b];
        let (nub, z2) = errors(eta, nu, c);
        let half = T::c(0.5);
        (0..6).fold(T::zero(), |acc, i| {
            acc + half * (nub[i] * nub[i] + T::c(g.p2[i]) * z2[i] * z2[i] + T::c(g.p2[i]) * T::c(g.ki[i]) * c.e[i] * c.e[i])
        })
    }

    /// `W` of behavior `b` (R13): `V' = -W` under the theorem's assumptions.
    pub fn decrease<T: Real>(&self, b: usize, eta: &[T], nu: &[T], c: &CtlState<T>) -> T {
        let g = &self.gains[b];
        let (nub, z2) = errors(eta, nu, c);
        (0..6).fold(T::zero(), |acc, i| {
            acc + T::c(g.k1[i]) * nub[i] * nub[i] + T::c(g.p2[i]) * T::c(g.k2[i]) * z2[i] * z2[i]
        })
    }
}
