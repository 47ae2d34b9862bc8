//! The second-order example's closed loop (ch. 2): plant (2.1)-(2.2), behaviors B1 and B2,
//! and the reset of Theorem 2.
//!
//! State layout: `[x1, x2, e, x1c, x1c', x2c, x2c', xi1]`.
//!
//! The reset sets `x1c = x1`, `x1c' = f1(x1) + x2` (the state's own derivative, so that
//! `x2c_o = x2c` at the switch), `x2c = x2`, `x2c' = 0` (x2' would need the control),
//! `xi1 = 0`, and keeps `e`: then `nu1 = nu2 = 0` and `V = 1/2 Ki p2 e^2` at every start.

use crate::kernel::structure::ErrorStructure;
use crate::planner::signal::Signal;
use crate::proof::constant::read;
use crate::real::Real;
use crate::system::ClosedLoop;
use crate::vehicles::second_order::controller::{ControlOutput, ControllerState, SecondOrderController};
use crate::vehicles::second_order::plant::SecondOrderPlant;

/// A second-order behavior with the planner's command for it.
#[derive(Clone, Debug, PartialEq)]
pub enum SecondOrderMode {
    /// B1 tracking `x1c_o(t)`.
    B1 {
        /// The command `x1c_o`.
        x1c: Signal,
    },
    /// B2 tracking `x2c_o(t)`.
    B2 {
        /// The command `x2c_o`.
        x2c: Signal,
    },
}

/// Plant and controller of chapter 2.
#[derive(Clone, Debug, PartialEq)]
pub struct SecondOrderLoop {
    /// The true plant.
    pub plant: SecondOrderPlant,
    /// The controller (with its own model of f1, f2).
    pub controller: SecondOrderController,
}

crate::vehicle::state_layout!(X1, X2, E, X1C, X1C_D, X2C, X2C_D, XI1);

fn unpack<T: Real>(z: &[T]) -> (T, T, ControllerState<T>) {
    (
        z[X1],
        z[X2],
        ControllerState {
            e: z[E],
            x1c: (z[X1C], z[X1C_D]),
            x2c: (z[X2C], z[X2C_D]),
            xi1: z[XI1],
        },
    )
}

/// The second-order example's behaviors (ch. 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SecondOrderBehavior {
    /// Track `x1c` (sec. 2.1).
    B1,
    /// Track `x2c` (sec. 2.2).
    B2,
}

impl crate::system::Behavior for SecondOrderBehavior {
    const ALL: &'static [Self] = &[SecondOrderBehavior::B1, SecondOrderBehavior::B2];

    fn name(self) -> &'static str {
        match self {
            SecondOrderBehavior::B1 => "B1",
            SecondOrderBehavior::B2 => "B2",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

impl SecondOrderLoop {
    /// The integral-error equilibrium `e* = A / Ki` of a behavior under Remark 2's model
    /// error `A` (0 for a perfect model).
    pub fn integral_equilibrium<T: Real>(&self, behavior: SecondOrderBehavior) -> T {
        let ki = match behavior {
            SecondOrderBehavior::B1 => self.controller.b1.ki,
            SecondOrderBehavior::B2 => self.controller.b2.ki,
        };
        T::c(self.plant.model_error) / T::c(ki)
    }

    fn control<T: Real>(&self, mode: &SecondOrderMode, t: f64, z: &[T]) -> ControlOutput<T> {
        let (x1, x2, s) = unpack(z);
        match mode {
            SecondOrderMode::B1 { x1c } => self.controller.behavior1(x1, x2, &s, x1c.eval(t)),
            SecondOrderMode::B2 { x2c } => self.controller.behavior2(x1, x2, &s, x2c.eval(t)),
        }
    }
}

impl ClosedLoop for SecondOrderLoop {
    type Mode = SecondOrderMode;
    type Behavior = SecondOrderBehavior;

    fn state_names(&self) -> Vec<String> {
        ["x1", "x2", "e", "x1c", "x1c_dot", "x2c", "x2c_dot", "xi1"]
            .map(String::from)
            .to_vec()
    }

    fn behavior_of(&self, mode: &SecondOrderMode) -> SecondOrderBehavior {
        match mode {
            SecondOrderMode::B1 { .. } => SecondOrderBehavior::B1,
            SecondOrderMode::B2 { .. } => SecondOrderBehavior::B2,
        }
    }

    fn field<T: Real>(&self, mode: &SecondOrderMode, t: f64, z: &[T], dz: &mut [T]) {
        let out = self.control(mode, t, z);
        let (dx1, dx2) = self.plant.derivative(z[X1], z[X2], out.u);
        dz[X1] = dx1;
        dz[X2] = dx2;
        dz[E] = out.d.e;
        dz[X1C] = out.d.x1c.0;
        dz[X1C_D] = out.d.x1c.1;
        dz[X2C] = out.d.x2c.0;
        dz[X2C_D] = out.d.x2c.1;
        dz[XI1] = out.d.xi1;
    }

    fn reset(&self, mode: &SecondOrderMode, _t: f64, z: &mut [f64]) {
        let c = &self.controller;
        let filter = match mode {
            SecondOrderMode::B1 { .. } => {
                let x1_dot = c.f1.eval(&[z[X1]]) + z[X2]; // (2.1) with the controller's model
                (z[X1C], z[X1C_D]) = c.b1.x1c_filter.reset_state(z[X1], x1_dot);
                z[XI1] = 0.0;
                &c.b1.x2c_filter
            }
            SecondOrderMode::B2 { .. } => &c.b2.x2c_filter,
        };
        (z[X2C], z[X2C_D]) = filter.reset_state(z[X2], 0.0); // x2' needs the control: start at rest
    }

    fn lyapunov<T: Real>(&self, behavior: SecondOrderBehavior, z: &[T]) -> T {
        let (x1, x2, s) = unpack(z);
        let e_star = self.integral_equilibrium::<T>(behavior);
        match behavior {
            SecondOrderBehavior::B1 => self.controller.v_b1(x1, x2, &s, e_star),
            SecondOrderBehavior::B2 => self.controller.v_b2(x2, &s, e_star),
        }
    }

    fn decrease<T: Real>(&self, behavior: SecondOrderBehavior, z: &[T]) -> T {
        let (x1, x2, s) = unpack(z);
        match behavior {
            SecondOrderBehavior::B1 => self.controller.w_b1(x1, x2, &s),
            SecondOrderBehavior::B2 => self.controller.w_b2(x2, &s),
        }
    }

    fn output_names(&self) -> Vec<String> {
        ["x1c_o", "x2c_o", "u", "x1b", "x2b", "nu1", "nu2"].map(String::from).to_vec()
    }

    fn outputs(&self, mode: &SecondOrderMode, t: f64, z: &[f64]) -> Vec<f64> {
        let out = self.control(mode, t, z);
        let x1c_o = match mode {
            SecondOrderMode::B1 { x1c } => x1c.eval(t),
            SecondOrderMode::B2 { .. } => f64::NAN,
        };
        let x1b = z[X1] - z[X1C];
        let x2b = z[X2] - z[X2C];
        vec![x1c_o, out.x2c_o, out.u, x1b, x2b, x1b - z[XI1], x2b]
    }

    fn lyapunov_note(&self) -> Option<String> {
        (self.plant.model_error != 0.0).then(|| {
            format!(
                "V is evaluated in the shifted integral coordinate e - e* (Remark 2), e* = A/Ki = {:.6} (B1), {:.6} (B2), with model error A = {}",
                self.integral_equilibrium::<f64>(SecondOrderBehavior::B1),
                self.integral_equilibrium::<f64>(SecondOrderBehavior::B2),
                self.plant.model_error
            )
        })
    }
}

impl crate::system::Structured for SecondOrderLoop {
    fn structure(&self, behavior: SecondOrderBehavior) -> ErrorStructure {
        match behavior {
            SecondOrderBehavior::B1 => {
                let g = &self.controller.b1;
                crate::derivations::second_order::b1(&read(g.k1), &read(g.k2), &read(g.ki), &read(g.p2))
            }
            SecondOrderBehavior::B2 => {
                let g = &self.controller.b2;
                crate::derivations::second_order::b2(&read(g.k2), &read(g.ki), &read(g.p2))
            }
        }
    }

    fn errors<T: Real>(&self, behavior: SecondOrderBehavior, z: &[T]) -> Vec<T> {
        let e = z[E] - self.integral_equilibrium::<T>(behavior);
        let nu2 = z[X2] - z[X2C];
        match behavior {
            SecondOrderBehavior::B1 => vec![z[X1] - z[X1C] - z[XI1], nu2, e],
            SecondOrderBehavior::B2 => vec![nu2, e],
        }
    }

    fn sigma<T: Real>(&self, _behavior: SecondOrderBehavior, _z: &[T]) -> Vec<T> {
        Vec::new()
    }

    fn nominal(&self) -> Self {
        SecondOrderLoop {
            plant: SecondOrderPlant {
                f1: self.controller.f1.clone(),
                f2: self.controller.f2.clone(),
                model_error: 0.0,
            },
            controller: self.controller.clone(),
        }
    }
}
