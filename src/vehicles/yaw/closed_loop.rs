//! The land vehicle's yaw loop (sec. 1.2.1), closed by conventional backstepping or by CFBS.
//!
//! State layout: `[psi, r, e_r, psi_c, psi_c', r_c, r_c', xi_psi, clock]`. The clock
//! (`clock' = 1`) makes the BS Lyapunov function, which depends on `psi_c^o(t)`, a function
//! of the state, so that its exact derivative includes the explicit time dependence.

use crate::planner::signal::Signal;
use crate::real::Real;
use crate::system::ClosedLoop;
use crate::vehicles::yaw::controller::{CfbsState, YawController, YawOutput};
use crate::vehicles::yaw::plant::YawPlant;

/// Which yaw controller closes the loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum YawVariant {
    /// Conventional backstepping with analytic command derivatives.
    Backstepping,
    /// Command-filtered backstepping.
    Cfbs,
}

/// The single yaw behavior (its command is [`YawLoop::command`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct YawMode;

/// Plant, controller and variant.
#[derive(Clone, Debug, PartialEq)]
pub struct YawLoop {
    /// The plant.
    pub plant: YawPlant,
    /// The controller.
    pub controller: YawController,
    /// BS or CFBS.
    pub variant: YawVariant,
    /// The command (BS's Lyapunov function needs it).
    pub command: Signal,
}

crate::vehicle::state_layout!(PSI, R, E, PSIC, PSIC_D, RC, RC_D, XI, CLOCK);

impl YawLoop {
    /// The heading and yaw rate `(psi, r)` of state `z`.
    pub fn heading_and_rate(z: &[f64]) -> (f64, f64) {
        (z[PSI], z[R])
    }

    fn control<T: Real>(&self, z: &[T]) -> YawOutput<T> {
        let c = &self.controller;
        match self.variant {
            YawVariant::Backstepping => {
                let t = z[CLOCK];
                let cmd = [0, 1, 2].map(|k| self.command.derivative(t, k));
                c.backstepping(z[PSI], z[R], z[E], cmd)
            }
            YawVariant::Cfbs => {
                let s = CfbsState {
                    psi_c: (z[PSIC], z[PSIC_D]),
                    r_c: (z[RC], z[RC_D]),
                    xi_psi: z[XI],
                };
                c.cfbs(z[PSI], z[R], z[E], &s, self.command.eval(z[CLOCK]))
            }
        }
    }

    /// `(nu_psi, nu_r)`: compensated errors for CFBS, plain tracking errors for BS.
    fn errors<T: Real>(&self, z: &[T]) -> (T, T) {
        match self.variant {
            YawVariant::Backstepping => {
                let out = self.control(z);
                (z[PSI] - self.command.eval(z[CLOCK]), z[R] - out.r_c_o)
            }
            YawVariant::Cfbs => (z[PSI] - z[PSIC] - z[XI], z[R] - z[RC]),
        }
    }
}

/// The yaw study's one behavior: heading tracking (its name in reports is the variant's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum YawBehavior {
    /// Track `psi_c`.
    Heading,
}

impl crate::system::Behavior for YawBehavior {
    const ALL: &'static [Self] = &[YawBehavior::Heading];

    fn name(self) -> &'static str {
        "heading"
    }

    fn index(self) -> usize {
        0
    }
}

impl ClosedLoop for YawLoop {
    type Mode = YawMode;
    type Behavior = YawBehavior;

    fn state_names(&self) -> Vec<String> {
        ["psi", "r", "e_r", "psi_c", "psi_c_dot", "r_c", "r_c_dot", "xi_psi", "clock"]
            .map(String::from)
            .to_vec()
    }

    fn behavior_names(&self) -> Vec<String> {
        vec![match self.variant {
            YawVariant::Backstepping => "BS".into(),
            YawVariant::Cfbs => "CFBS".into(),
        }]
    }

    fn behavior_of(&self, _mode: &YawMode) -> YawBehavior {
        YawBehavior::Heading
    }

    fn field<T: Real>(&self, _mode: &YawMode, _t: f64, z: &[T], dz: &mut [T]) {
        let out = self.control(z);
        let (dpsi, dr) = self.plant.derivative(z[R], out.tau);
        dz[PSI] = dpsi;
        dz[R] = dr;
        dz[E] = out.d_e;
        dz[PSIC..CLOCK].copy_from_slice(&out.d_filters);
        dz[CLOCK] = T::one();
    }

    fn reset(&self, _mode: &YawMode, _t: f64, z: &mut [f64]) {
        if self.variant == YawVariant::Cfbs {
            let f = &self.controller.gains.filter;
            (z[PSIC], z[PSIC_D]) = f.reset_state(z[PSI], z[R]); // psi' = r (1.3)
            (z[RC], z[RC_D]) = f.reset_state(z[R], 0.0); // r' needs the control
            z[XI] = 0.0;
        }
    }

    fn lyapunov<T: Real>(&self, _behavior: YawBehavior, z: &[T]) -> T {
        let (nu_psi, nu_r) = self.errors(z);
        self.controller.lyapunov_and_decrease(nu_psi, nu_r, z[E]).0
    }

    fn decrease<T: Real>(&self, _behavior: YawBehavior, z: &[T]) -> T {
        let (nu_psi, nu_r) = self.errors(z);
        self.controller.lyapunov_and_decrease(nu_psi, nu_r, z[E]).1
    }

    fn perturbation_scale(&self) -> Vec<f64> {
        let mut s = vec![0.5; DIM];
        s[CLOCK] = 0.0;
        s
    }

    fn output_names(&self) -> Vec<String> {
        ["psi_c_o", "r_c_o", "tau"].map(String::from).to_vec()
    }

    fn outputs(&self, _mode: &YawMode, _t: f64, z: &[f64]) -> Vec<f64> {
        let out = self.control(z);
        vec![self.command.eval(z[CLOCK]), out.r_c_o, out.tau]
    }
}
