//! Exogenous command signals `x_c^o(t)` that the mission planner hands to a behavior.

use crate::real::Real;
use serde::{Deserialize, Serialize};

/// A command signal of time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Signal {
    /// `value` for all t.
    Constant {
        /// The value.
        value: f64,
    },
    /// `offset + amplitude * sin(omega t + phase)`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency (rad/s).
        omega: f64,
        /// Phase (rad).
        #[serde(default)]
        phase: f64,
        /// Offset.
        #[serde(default)]
        offset: f64,
    },
    /// `before` until `time`, `after` from then on.
    Step {
        /// Step time (s).
        time: f64,
        /// Value before the step.
        before: f64,
        /// Value from the step on.
        after: f64,
    },
}

impl Signal {
    /// The signal's value at time `t`.
    pub fn eval<T: Real>(&self, t: T) -> T {
        self.derivative(t, 0)
    }

    /// The `order`-th time derivative at `t` (0 = the value). A step's derivatives are 0
    /// away from the step time (it is not differentiable there).
    pub fn derivative<T: Real>(&self, t: T, order: u32) -> T {
        match *self {
            Signal::Constant { value } => {
                if order == 0 {
                    T::c(value)
                } else {
                    T::zero()
                }
            }
            Signal::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => {
                // d^k/dt^k sin(w t + p) = w^k sin(w t + p + k pi/2): the sine or cosine of the
                // one angle, signed, times w^k formed in the scalar (so that the proofs through
                // the code see each derivative as the derivative of the one before)
                let (s, c) = (t * T::c(omega) + T::c(phase)).sincos();
                let turned = match order % 4 {
                    0 => s,
                    1 => c,
                    2 => -s,
                    _ => -c,
                };
                let base = (0..order).fold(T::c(amplitude), |a, _| a * T::c(omega)) * turned;
                if order == 0 {
                    base + T::c(offset)
                } else {
                    base
                }
            }
            Signal::Step { time, before, after } => match order {
                0 if t.value() < time => T::c(before),
                0 => T::c(after),
                _ => T::zero(),
            },
        }
    }

    /// Whether the signal is smooth, so that conventional backstepping may use its
    /// analytic derivatives.
    pub fn is_smooth(&self) -> bool {
        !matches!(self, Signal::Step { .. })
    }

    /// The largest magnitude the signal takes: `|value|`, `|offset| + |amplitude|`, or the
    /// larger of a step's two levels.
    pub fn peak(&self) -> f64 {
        match *self {
            Signal::Constant { value } => value.abs(),
            Signal::Sine { amplitude, offset, .. } => offset.abs() + amplitude.abs(),
            Signal::Step { before, after, .. } => before.abs().max(after.abs()),
        }
    }

    /// The smallest value the signal takes: `value`, `offset - |amplitude|`, or the lower of
    /// a step's two levels.
    pub fn lowest(&self) -> f64 {
        match *self {
            Signal::Constant { value } => value,
            Signal::Sine { amplitude, offset, .. } => offset - amplitude.abs(),
            Signal::Step { before, after, .. } => before.min(after),
        }
    }

    /// Checks every number is finite; names the first that is not.
    pub fn validate(&self) -> Result<(), cfbs_kernel::FieldError> {
        let fields: Vec<(&str, f64)> = match *self {
            Signal::Constant { value } => vec![("value", value)],
            Signal::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => vec![("amplitude", amplitude), ("omega", omega), ("phase", phase), ("offset", offset)],
            Signal::Step { time, before, after } => vec![("time", time), ("before", before), ("after", after)],
        };
        match fields.iter().find(|(_, v)| !v.is_finite()) {
            Some((name, v)) => Err(cfbs_kernel::FieldError::new(*name, format!("must be a finite number, got {v}"))),
            None => Ok(()),
        }
    }
}
