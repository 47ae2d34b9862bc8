//! Behaviors B1 and B2 of the second-order example (ch. 2), with their Lyapunov functions.
//!
//! B1 (sec. 2.1) tracks `x1c`:
//! ```text
//! x2c_o = -f1 - K1 x1b + x1c'                      (2.6)  -> filter -> x2c, x2c'
//! xi1'  = -K1 xi1 + (x2c - x2c_o)                  (2.10), xi2 = 0 (2.11)
//! nu1 = x1b - xi1, nu2 = x2b                       (2.8), (2.9)
//! u = -f2 - K2 x2b - Ki e + x2c' - nu1/p2          (2.13), (2.23)
//! V_b1 = 1/2 nu1^2 + 1/2 (Ki p2 e^2 + p2 nu2^2),   V_b1' = -K1 nu1^2 - K2 p2 nu2^2   (2.24)
//! ```
//! B2 (sec. 2.2) tracks `x2c` only: `u = -f2 - K2 x2b - Ki e + x2c'` (2.17),
//! `V_b2 = 1/2 (Ki p2 e^2 + p2 nu2^2)`, `V_b2' = -K2 p2 nu2^2` (2.25).
//! `P = diag(Ki p2, p2)` is Appendix C's choice, which makes `PA + A^T P = diag(0, -2 K2 p2)`.

use crate::derivations::second_order::{RawSoB1, RawSoB2};
use crate::filter::CommandFilter;
use crate::kernel::rational::to_f64;
use crate::kernel::FieldError;
use crate::poly::Poly;
use crate::real::Real;

/// Gains and filters of behavior B1.
#[derive(Clone, Debug, PartialEq)]
pub struct B1Gains {
    /// `K1` (x1 loop).
    pub k1: f64,
    /// `K2` (x2 loop).
    pub k2: f64,
    /// `Ki` (integral error).
    pub ki: f64,
    /// `p2` of `P = diag(Ki p2, p2)`.
    pub p2: f64,
    /// Filter producing `x1c, x1c'` from the planner's `x1c_o`.
    pub x1c_filter: CommandFilter,
    /// Filter producing `x2c, x2c'` from `x2c_o` (2.6).
    pub x2c_filter: CommandFilter,
}

/// Gains and filter of behavior B2.
#[derive(Clone, Debug, PartialEq)]
pub struct B2Gains {
    /// `K2`.
    pub k2: f64,
    /// `Ki`.
    pub ki: f64,
    /// `p2`.
    pub p2: f64,
    /// Filter producing `x2c, x2c'` from the planner's `x2c_o`.
    pub x2c_filter: CommandFilter,
}

/// The controller's states: the shared integral error and each behavior's filters and `xi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerState<T> {
    /// Integral error `e` (2.5), shared by both behaviors.
    pub e: T,
    /// `x1c` filter position and rate.
    pub x1c: (T, T),
    /// `x2c` filter position and rate.
    pub x2c: (T, T),
    /// `xi1` (2.10).
    pub xi1: T,
}

/// A behavior's control and the time derivative of the controller states.
#[derive(Clone, Copy, Debug)]
pub struct ControlOutput<T> {
    /// Control `u`.
    pub u: T,
    /// Derivative of each controller state.
    pub d: ControllerState<T>,
    /// `x2c_o`, the input of the `x2c` filter.
    pub x2c_o: T,
}

/// The controller's model of the plant and both behaviors' gains.
#[derive(Clone, Debug, PartialEq)]
pub struct SecondOrderController {
    /// The controller's model of `f1`.
    pub f1: Poly,
    /// The controller's model of `f2`.
    pub f2: Poly,
    /// B1's gains.
    pub b1: B1Gains,
    /// B2's gains.
    pub b2: B2Gains,
    /// Fault `drop-backstepping`: leave `-nu1/p2` out of (2.13).
    pub drop_backstepping: bool,
    /// Fault `drop-integral`: leave `-Ki e` out of (2.13) and (2.17); `e` is still integrated.
    pub drop_integral: bool,
}

impl SecondOrderController {
    /// The integral gain the control law applies: `ki`, or 0 under `drop-integral`.
    fn integral<T: Real>(&self, ki: f64) -> T {
        if self.drop_integral {
            T::zero()
        } else {
            T::c(ki)
        }
    }

    /// B1's control and controller dynamics at plant state `(x1, x2)` with raw command
    /// `x1c_o`. The `x1c` filter, `x2c` filter, `xi1` and `e` evolve; nothing is frozen.
    pub fn behavior1<T: Real>(&self, x1: T, x2: T, s: &ControllerState<T>, x1c_o: f64) -> ControlOutput<T> {
        let g = &self.b1;
        let (x1c, x1c_d) = s.x1c;
        let (x2c, x2c_d) = s.x2c;
        let x1b = x1 - x1c;
        let x2b = x2 - x2c;
        let x2c_o = -self.f1.eval(&[x1]) - T::c(g.k1) * x1b + x1c_d; // (2.6)
        let nu1 = x1b - s.xi1;
        let backstep = if self.drop_backstepping {
            T::zero()
        } else {
            nu1 / T::c(g.p2) // (2.23)
        };
        let u = -self.f2.eval(&[x1, x2]) - T::c(g.k2) * x2b - self.integral::<T>(g.ki) * s.e + x2c_d - backstep; // (2.13)
        let (d_x1c, d_x1c_d) = g.x1c_filter.derivative(x1c, x1c_d, T::c(x1c_o));
        let (d_x2c, d_x2c_d) = g.x2c_filter.derivative(x2c, x2c_d, x2c_o);
        ControlOutput {
            u,
            x2c_o,
            d: ControllerState {
                e: x2b,
                x1c: (d_x1c, d_x1c_d),
                x2c: (d_x2c, d_x2c_d),
                xi1: -T::c(g.k1) * s.xi1 + (x2c - x2c_o), // (2.10)
            },
        }
    }

    /// B2's control (2.17) and controller dynamics with raw command `x2c_o`; B1's `x1c`
    /// filter and `xi1` are frozen (they are reset when B1 starts again).
    pub fn behavior2<T: Real>(&self, x1: T, x2: T, s: &ControllerState<T>, x2c_o: f64) -> ControlOutput<T> {
        let g = &self.b2;
        let (x2c, x2c_d) = s.x2c;
        let x2b = x2 - x2c;
        let u = -self.f2.eval(&[x1, x2]) - T::c(g.k2) * x2b - self.integral::<T>(g.ki) * s.e + x2c_d;
        let (d_x2c, d_x2c_d) = g.x2c_filter.derivative(x2c, x2c_d, T::c(x2c_o));
        ControlOutput {
            u,
            x2c_o: T::c(x2c_o),
            d: ControllerState {
                e: x2b,
                x1c: (T::zero(), T::zero()),
                x2c: (d_x2c, d_x2c_d),
                xi1: T::zero(),
            },
        }
    }

    /// `V_b1` (sec. 2.3, proof B1), with the integral error shifted by `e_star`.
    pub fn v_b1<T: Real>(&self, x1: T, x2: T, s: &ControllerState<T>, e_star: T) -> T {
        let g = &self.b1;
        let nu1 = x1 - s.x1c.0 - s.xi1;
        let nu2 = x2 - s.x2c.0;
        let e = s.e - e_star;
        T::c(0.5) * (nu1 * nu1 + T::c(g.ki) * T::c(g.p2) * e * e + T::c(g.p2) * nu2 * nu2)
    }

    /// `W_b1 = K1 nu1^2 + K2 p2 nu2^2` (2.24).
    pub fn w_b1<T: Real>(&self, x1: T, x2: T, s: &ControllerState<T>) -> T {
        let g = &self.b1;
        let nu1 = x1 - s.x1c.0 - s.xi1;
        let nu2 = x2 - s.x2c.0;
        T::c(g.k1) * nu1 * nu1 + T::c(g.k2) * T::c(g.p2) * nu2 * nu2
    }

    /// `V_b2` (sec. 2.3, proof B2), with the integral error shifted by `e_star`.
    pub fn v_b2<T: Real>(&self, x2: T, s: &ControllerState<T>, e_star: T) -> T {
        let g = &self.b2;
        let nu2 = x2 - s.x2c.0;
        let e = s.e - e_star;
        T::c(0.5) * (T::c(g.ki) * T::c(g.p2) * e * e + T::c(g.p2) * nu2 * nu2)
    }

    /// `W_b2 = K2 p2 nu2^2` (2.25).
    pub fn w_b2<T: Real>(&self, x2: T, s: &ControllerState<T>) -> T {
        let nu2 = x2 - s.x2c.0;
        T::c(self.b2.k2) * T::c(self.b2.p2) * nu2 * nu2
    }
}

/// The second-order example's B1 for the simulator.
pub fn b1_gains(g: &crate::derivations::second_order::SoB1Gains) -> B1Gains {
    B1Gains {
        k1: to_f64(&g.k1),
        k2: to_f64(&g.k2),
        ki: to_f64(&g.ki),
        p2: to_f64(&g.p2),
        x1c_filter: crate::gains::filter(&g.x1c_filter),
        x2c_filter: crate::gains::filter(&g.x2c_filter),
    }
}

/// The second-order example's B2 for the simulator.
pub fn b2_gains(g: &crate::derivations::second_order::SoB2Gains) -> B2Gains {
    B2Gains {
        k2: to_f64(&g.k2),
        ki: to_f64(&g.ki),
        p2: to_f64(&g.p2),
        x2c_filter: crate::gains::filter(&g.x2c_filter),
    }
}

/// Builds and checks B1's and B2's gains as written in a scenario; `prefix` starts every
/// field name in errors.
pub fn second_order_gains(b1: &RawSoB1, b2: &RawSoB2, prefix: &str) -> Result<(B1Gains, B2Gains), FieldError> {
    let (g1, g2) = crate::derivations::second_order::read(b1, b2, prefix)?;
    Ok((b1_gains(&g1), b2_gains(&g2)))
}
