//! The heave vehicle's closed loop: depth `z`, heave speed `w`, quadratic drag, a thruster
//! with a limit, an optional vertical current, and two CFBS behaviors (B1 hold a depth, B2
//! hold a heave speed), written through cfbs's public traits.
//!
//! The error dynamics are those of a strict-feedback second-order loop with integral action
//! (`z' = w`, `w' = f(w) + u`): with `nu1 = z - z_c - xi`, `nu2 = w - w_c`, `e' = nu2`, the
//! control `u = -f(w) - K2 nu2 - Ki e + w_c' - nu1 / p2` gives `nu' = (-K + S) nu` with
//! `P S + S^T P = 0` for `P = diag(1, p2, Ki p2)`: the kernel's `second_order_b1`
//! structure, which is why its certificate needs nothing new.

use cfbs::filter::CommandFilter;
use cfbs::kernel::structure::ErrorStructure;
use cfbs::proof::constant::read;
use cfbs::real::{clip, Real};
use cfbs::system::{Behavior, ClosedLoop, Structured};

/// The vehicle: mass (with added mass), drag, thruster limit, and what the controller
/// believes the drag is.
#[derive(Clone, Debug)]
pub struct HeaveVehicle {
    /// kg.
    pub mass: f64,
    /// Quadratic drag coefficient of the plant (N s^2 / m^2).
    pub drag: f64,
    /// The controller's drag coefficient (its model).
    pub model_drag: f64,
    /// Thruster limit (N).
    pub thrust_limit: f64,
    /// Vertical current (m/s, down positive), added to `z'`.
    pub current: f64,
    /// Gains `K1, K2, Ki, p2` and the two command filters.
    pub k1: f64,
    pub k2: f64,
    pub ki: f64,
    pub p2: f64,
    pub z_filter: CommandFilter,
    pub w_filter: CommandFilter,
    /// A planted defect: the backstepping term `-nu1 / p2` left out.
    pub drop_backstepping: bool,
}

/// A behavior and its command.
#[derive(Clone, Debug, PartialEq)]
pub enum HeaveMode {
    /// B1: hold depth `z` (m).
    Depth(f64),
    /// B2: hold heave speed `w` (m/s).
    Speed(f64),
}

/// State layout: plant, integral error, filters, `xi`.
const Z: usize = 0;
const W: usize = 1;
const E: usize = 2;
const ZC: usize = 3;
const ZC_D: usize = 4;
const WC: usize = 5;
const WC_D: usize = 6;
const XI: usize = 7;

impl HeaveVehicle {
    /// Thrust per unit mass the controller asks for, and the raw speed command.
    fn control<T: Real>(&self, mode: &HeaveMode, z: &[T]) -> (T, T) {
        let drag = |w: T| -T::c(self.model_drag) / T::c(self.mass) * w * w.abs();
        let (wc, wc_d) = (z[WC], z[WC_D]);
        let nu2 = z[W] - wc;
        match mode {
            HeaveMode::Depth(_) => {
                let zb = z[Z] - z[ZC];
                let w_c_o = -T::c(self.k1) * zb + z[ZC_D];
                let nu1 = zb - z[XI];
                let bs = if self.drop_backstepping { T::zero() } else { nu1 / T::c(self.p2) };
                (-drag(z[W]) - T::c(self.k2) * nu2 - T::c(self.ki) * z[E] + wc_d - bs, w_c_o)
            }
            HeaveMode::Speed(w) => (-drag(z[W]) - T::c(self.k2) * nu2 - T::c(self.ki) * z[E] + wc_d, T::c(*w)),
        }
    }
}

/// The vehicle's behaviors: B1 holds a depth, B2 a heave speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeaveBehavior {
    /// Depth (B1).
    Depth,
    /// Heave speed (B2).
    Speed,
}

impl Behavior for HeaveBehavior {
    const ALL: &'static [Self] = &[HeaveBehavior::Depth, HeaveBehavior::Speed];

    fn name(self) -> &'static str {
        match self {
            HeaveBehavior::Depth => "B1",
            HeaveBehavior::Speed => "B2",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

impl ClosedLoop for HeaveVehicle {
    type Mode = HeaveMode;
    type Behavior = HeaveBehavior;

    fn state_names(&self) -> Vec<String> {
        ["z", "w", "e", "z_c", "z_c_dot", "w_c", "w_c_dot", "xi"].map(String::from).to_vec()
    }

    fn behavior_of(&self, mode: &HeaveMode) -> HeaveBehavior {
        match mode {
            HeaveMode::Depth(_) => HeaveBehavior::Depth,
            HeaveMode::Speed(_) => HeaveBehavior::Speed,
        }
    }

    fn field<T: Real>(&self, mode: &HeaveMode, _t: f64, z: &[T], dz: &mut [T]) {
        let (u, w_c_o) = self.control(mode, z);
        let thrust = clip(u * T::c(self.mass), -self.thrust_limit, self.thrust_limit);
        dz[Z] = z[W] + T::c(self.current);
        dz[W] = (thrust - T::c(self.drag) * z[W] * z[W].abs()) / T::c(self.mass);
        dz[E] = z[W] - z[WC];
        match mode {
            HeaveMode::Depth(target) => {
                (dz[ZC], dz[ZC_D]) = self.z_filter.derivative(z[ZC], z[ZC_D], T::c(*target));
                dz[XI] = -T::c(self.k1) * z[XI] + (z[WC] - w_c_o);
            }
            HeaveMode::Speed(_) => (dz[ZC], dz[ZC_D], dz[XI]) = (T::zero(), T::zero(), T::zero()),
        }
        (dz[WC], dz[WC_D]) = self.w_filter.derivative(z[WC], z[WC_D], w_c_o);
    }

    fn reset(&self, mode: &HeaveMode, _t: f64, z: &mut [f64]) {
        if let HeaveMode::Depth(_) = mode {
            (z[ZC], z[ZC_D]) = self.z_filter.reset_state(z[Z], z[W]);
            z[XI] = 0.0;
        }
        (z[WC], z[WC_D]) = self.w_filter.reset_state(z[W], 0.0);
    }

    fn lyapunov<T: Real>(&self, behavior: HeaveBehavior, z: &[T]) -> T {
        let nu = self.errors(behavior, z);
        // (products of gains formed in the scalar, so that the proofs through the code read
        // them as the products of the gains, cfbs::proof::constant)
        let (p2, ki_p2) = (T::c(self.p2), T::c(self.ki) * T::c(self.p2));
        let p = match behavior {
            HeaveBehavior::Depth => vec![T::one(), p2, ki_p2],
            HeaveBehavior::Speed => vec![p2, ki_p2],
        };
        nu.iter().zip(p).fold(T::zero(), |v, (x, pi)| v + *x * *x * pi * T::c(0.5))
    }

    fn decrease<T: Real>(&self, behavior: HeaveBehavior, z: &[T]) -> T {
        let nu = self.errors(behavior, z);
        match behavior {
            HeaveBehavior::Depth => nu[0] * nu[0] * T::c(self.k1) + nu[1] * nu[1] * T::c(self.k2) * T::c(self.p2),
            HeaveBehavior::Speed => nu[0] * nu[0] * T::c(self.k2) * T::c(self.p2),
        }
    }

    fn outputs(&self, mode: &HeaveMode, _t: f64, z: &[f64]) -> Vec<f64> {
        vec![self.control(mode, z).0 * self.mass]
    }

    fn output_names(&self) -> Vec<String> {
        vec!["thrust".into()]
    }

    fn outside_assumptions_at(&self, mode: &HeaveMode, _t: f64, z: &[f64]) -> Option<String> {
        ((self.control(mode, z).0 * self.mass).abs() > self.thrust_limit).then(|| "thruster saturation".into())
    }

    fn perturbation_scale(&self) -> Vec<f64> {
        vec![0.2, 0.05, 0.05, 0.2, 0.05, 0.05, 0.05, 0.05]
    }

    fn departures(&self) -> Vec<String> {
        let mut d = Vec::new();
        if self.current != 0.0 {
            d.push("vertical current".to_string());
        }
        if self.drag != self.model_drag {
            d.push("drag differs from the controller's model".to_string());
        }
        d
    }
}

impl Structured for HeaveVehicle {
    fn structure(&self, behavior: HeaveBehavior) -> ErrorStructure {
        crate::gains::structure_of(behavior, &[self.k1, self.k2, self.ki, self.p2].map(read))
    }

    fn errors<T: Real>(&self, behavior: HeaveBehavior, z: &[T]) -> Vec<T> {
        let nu2 = z[W] - z[WC];
        match behavior {
            HeaveBehavior::Depth => vec![z[Z] - z[ZC] - z[XI], nu2, z[E]],
            HeaveBehavior::Speed => vec![nu2, z[E]],
        }
    }

    fn sigma<T: Real>(&self, _behavior: HeaveBehavior, _z: &[T]) -> Vec<T> {
        Vec::new()
    }

    fn nominal(&self) -> Self {
        HeaveVehicle {
            drag: self.model_drag,
            thrust_limit: f64::INFINITY,
            current: 0.0,
            ..self.clone()
        }
    }
}
