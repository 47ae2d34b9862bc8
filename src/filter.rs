//! The command filter of Appendix A, with the magnitude and rate limits of Remark 3.
//!
//! State `(x1, x2)`, outputs `xc = x1`, `xc' = x2`:
//!
//! ```text
//! x1' = x2
//! x2' = 2 zeta wn ( S_R( wn/(2 zeta) (S_M(xc_o) - x1) ) - x2 )      (Fig. A.1)
//! ```
//!
//! With no limits `S_M`, `S_R` are the identity and this is the linear filter (A.1),
//! `x2' = -2 zeta wn x2 - wn^2 (x1 - xc_o)`, with transfer function
//! `wn^2 / (s^2 + 2 zeta wn s + wn^2)` (unity DC gain). The rate state is a first-order lag
//! of a value inside `[-rate, rate]`, so `|x2| <= rate` holds for all time once it holds
//! at the start (the reset of Theorem 2 sets `x2 = 0`).

use crate::real::{clip, Real};

/// Magnitude and rate limits of a command filter (Remark 3); `None` means unlimited.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterLimits {
    /// Input magnitude range `[min, max]` (the `S_M` saturation).
    pub magnitude: Option<(f64, f64)>,
    /// Largest `|xc'|` (the `S_R` saturation).
    pub rate: Option<f64>,
}

impl FilterLimits {
    /// No limits: the linear filter (A.1).
    pub const NONE: Self = Self {
        magnitude: None,
        rate: None,
    };
}

/// A second-order command filter (Appendix A): its parameters, and the two products of
/// them the field multiplies by, formed once (each evaluation's arithmetic is the same, and
/// the same bits, as forming them there).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandFilter {
    wn: f64,
    zeta: f64,
    limits: FilterLimits,
    /// `2 zeta wn`.
    two_zeta_wn: f64,
    /// `wn / (2 zeta)`.
    rate_gain: f64,
}

/// Why filter parameters were rejected: the parameter's name and the reason.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct FilterError {
    /// `wn`, `zeta`, `magnitude` or `rate`.
    pub field: &'static str,
    /// What is wrong with it.
    pub reason: String,
}

impl CommandFilter {
    /// A filter with the given `wn`, `zeta` and limits, after checking each is valid.
    pub fn new(wn: f64, zeta: f64, limits: FilterLimits) -> Result<Self, FilterError> {
        positive("wn", wn)?;
        positive("zeta", zeta)?;
        if let Some((lo, hi)) = limits.magnitude {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(FilterError {
                    field: "magnitude",
                    reason: format!("needs finite min < max, got [{lo}, {hi}]"),
                });
            }
        }
        if let Some(r) = limits.rate {
            positive("rate", r)?;
        }
        Ok(Self::of_valid(wn, zeta, limits))
    }

    /// A filter of parameters already validated (the exact gains' loader checks them).
    pub(crate) fn of_valid(wn: f64, zeta: f64, limits: FilterLimits) -> Self {
        Self {
            wn,
            zeta,
            limits,
            two_zeta_wn: 2.0 * zeta * wn,
            rate_gain: wn / (2.0 * zeta),
        }
    }

    /// Undamped natural frequency `wn` (rad/s), > 0.
    pub fn wn(&self) -> f64 {
        self.wn
    }

    /// Damping ratio `zeta`, > 0.
    pub fn zeta(&self) -> f64 {
        self.zeta
    }

    /// Magnitude and rate limits.
    pub fn limits(&self) -> FilterLimits {
        self.limits
    }

    /// `(x1', x2')` at filter state `(x1, x2)` with input `xc_o`.
    #[inline]
    pub fn derivative<T: Real>(&self, x1: T, x2: T, input: T) -> (T, T) {
        let target = match self.limits.magnitude {
            Some((lo, hi)) => clip(input, lo, hi),
            None => input,
        };
        let two_zeta_wn = T::c(self.two_zeta_wn);
        let rate_cmd = (target - x1) * T::c(self.rate_gain);
        let rate_cmd = match self.limits.rate {
            Some(r) => clip(rate_cmd, -r, r),
            None => rate_cmd,
        };
        (x2, two_zeta_wn * (rate_cmd - x2))
    }

    /// The state `(x1, x2)` that starts the filter at `value` moving at `rate` (Theorem
    /// 2's reset: the filtered command equals the current state), both within the limits.
    /// Callers pass the state's own derivative where it is known without the control
    /// (kinematics), so the switch is bumpless, and 0 elsewhere.
    pub fn reset_state(&self, value: f64, rate: f64) -> (f64, f64) {
        let v = match self.limits.magnitude {
            Some((lo, hi)) => value.clamp(lo, hi),
            None => value,
        };
        let r = match self.limits.rate {
            Some(r) => rate.clamp(-r, r),
            None => rate,
        };
        (v, r)
    }

    /// Why the filter named `name` cannot start at `value` moving at `rate` (its limits
    /// would clamp [`CommandFilter::reset_state`], so the filtered command would not equal
    /// the state), if it cannot.
    pub fn reset_clamped(&self, name: &str, value: f64, rate: f64) -> Option<String> {
        let out_of_range = self.limits.magnitude.is_some_and(|(lo, hi)| value < lo || value > hi);
        let too_fast = self.limits.rate.is_some_and(|r| rate.abs() > r);
        (out_of_range || too_fast)
            .then(|| format!("the {name} command filter cannot start at {value:.4} moving at {rate:.4} (its limits clamp the reset)"))
    }
}

fn positive(field: &'static str, x: f64) -> Result<(), FilterError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(FilterError {
            field,
            reason: format!("must be a finite number > 0, got {x}"),
        })
    }
}

#[cfg(test)]
#[allow(clippy::disallowed_methods)] // (the platform's functions are the reference here)
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// One classical RK4 step of the filter alone for a constant input.
    fn rk4(f: &CommandFilter, (x1, x2): (f64, f64), input: f64, dt: f64) -> (f64, f64) {
        let d = |a: f64, b: f64| f.derivative(a, b, input);
        let k1 = d(x1, x2);
        let k2 = d(x1 + 0.5 * dt * k1.0, x2 + 0.5 * dt * k1.1);
        let k3 = d(x1 + 0.5 * dt * k2.0, x2 + 0.5 * dt * k2.1);
        let k4 = d(x1 + dt * k3.0, x2 + dt * k3.1);
        (
            x1 + dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
            x2 + dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
        )
    }

    /// Integrates the filter from rest for a constant input: `(t, x1, x2)` at every step.
    fn run(f: &CommandFilter, input: f64, t_end: f64, dt: f64) -> Vec<(f64, f64, f64)> {
        let mut x = (0.0, 0.0);
        let mut out = vec![(0.0, x.0, x.1)];
        for k in 0..(t_end / dt).round() as usize {
            x = rk4(f, x, input, dt);
            out.push(((k + 1) as f64 * dt, x.0, x.1));
        }
        out
    }

    #[test]
    fn unity_dc_gain() {
        let f = CommandFilter::new(3.0, 0.9, FilterLimits::NONE).unwrap();
        let (_, x1, x2) = *run(&f, 2.5, 20.0, 1e-3).last().unwrap();
        assert!((x1 - 2.5).abs() < 1e-9, "x1 = {x1}");
        assert!(x2.abs() < 1e-9);
    }

    #[test]
    fn step_response_matches_analytic_second_order() {
        let (wn, zeta) = (10.0f64, 0.6f64);
        let f = CommandFilter::new(wn, zeta, FilterLimits::NONE).unwrap();
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let mut worst: f64 = 0.0;
        for (t, x1, x2) in run(&f, 1.0, 2.0, 1e-4) {
            let env = (-zeta * wn * t).exp();
            let y = 1.0 - env * (wd * t).cos() - env * zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin();
            let dy = wn / (1.0 - zeta * zeta).sqrt() * env * (wd * t).sin();
            worst = worst.max((x1 - y).abs()).max((x2 - dy).abs() / wn);
        }
        assert!(worst < 1e-10, "largest deviation from the analytic response: {worst:e}");
    }

    #[test]
    fn derivative_output_is_exact_derivative_of_position_output() {
        let f = CommandFilter::new(
            7.0,
            0.8,
            FilterLimits {
                magnitude: Some((-1.0, 2.0)),
                rate: Some(0.5),
            },
        )
        .unwrap();
        for &(x1, x2, u) in &[(0.3, 0.2, 5.0), (-0.7, -0.4, -3.0), (1.9, 0.0, 1.0)] {
            // the position output's time derivative along the filter's vector field
            let (d_pos, _) = f.derivative(x1, x2, u);
            assert_eq!(d_pos, x2);
        }
        // and the integral of the rate output is the position output
        let out = run(&f, 1.5, 5.0, 1e-4);
        let mut integral = 0.0;
        for w in out.windows(2) {
            integral += 0.5 * (w[0].2 + w[1].2) * (w[1].0 - w[0].0);
        }
        let last = out.last().unwrap().1;
        assert!((integral - last).abs() < 1e-7, "{integral} vs {last}");
    }

    #[test]
    fn rejects_bad_parameters_naming_them() {
        assert_eq!(CommandFilter::new(f64::NAN, 0.9, FilterLimits::NONE).unwrap_err().field, "wn");
        assert_eq!(CommandFilter::new(1.0, -1.0, FilterLimits::NONE).unwrap_err().field, "zeta");
        let bad = FilterLimits {
            magnitude: Some((1.0, 0.0)),
            rate: None,
        };
        assert_eq!(CommandFilter::new(1.0, 1.0, bad).unwrap_err().field, "magnitude");
    }

    /// Under damped, the command overshoots its magnitude limit when it reaches it at the
    /// rate limit: by a good part of `rate / (2 zeta wn)`, the bound the saturation margins
    /// take (proofs/bluerov2.md), and by no more.
    #[test]
    fn an_underdamped_command_overshoots_its_limit_by_less_than_rate_over_2_zeta_wn() {
        let (wn, zeta, rate) = (8.0, 0.3, 0.5);
        let f = CommandFilter::new(
            wn,
            zeta,
            FilterLimits {
                magnitude: Some((-1.0, 1.0)),
                rate: Some(rate),
            },
        )
        .unwrap();
        let (mut x1, mut x2, mut most) = (1.0, rate, 1.0_f64);
        for _ in 0..20_000 {
            (x1, x2) = rk4(&f, (x1, x2), 5.0, 1e-4);
            most = most.max(x1);
        }
        let bound = rate / (2.0 * zeta * wn);
        assert!(
            most - 1.0 <= bound && most - 1.0 > 0.3 * bound,
            "overshoot {} of {bound}",
            most - 1.0
        );
    }

    proptest! {
        /// The rate limit holds at every step for any input sequence; the magnitude limit
        /// holds for the well-damped filter (zeta >= 1) started at rest within it.
        #[test]
        fn limits_are_never_exceeded(
            wn in 0.5f64..50.0,
            zeta in 1.0f64..2.0,
            rate in 0.05f64..5.0,
            inputs in prop::collection::vec(-20.0f64..20.0, 1..6),
        ) {
            let f = CommandFilter::new(wn, zeta, FilterLimits { magnitude: Some((-1.0, 3.0)), rate: Some(rate) }).unwrap();
            let dt = 0.05 / wn;
            let (mut x1, mut x2) = f.reset_state(0.0, 0.0);
            for u in inputs {
                for _ in 0..400 {
                    (x1, x2) = rk4(&f, (x1, x2), u, dt);
                    prop_assert!(x2.abs() <= rate * (1.0 + 1e-12), "rate {x2} > {rate}");
                    prop_assert!((-1.0 - 1e-9..=3.0 + 1e-9).contains(&x1), "position {x1}");
                }
            }
        }

        /// At any damping, the command stays within its magnitude limits widened by
        /// `rate / (2 zeta wn)` (past a limit the rate decays at `2 zeta wn` at least).
        #[test]
        fn the_overshoot_is_at_most_rate_over_2_zeta_wn(
            wn in 0.5f64..50.0,
            zeta in 0.2f64..2.0,
            rate in 0.05f64..5.0,
            inputs in prop::collection::vec(-20.0f64..20.0, 1..6),
        ) {
            let f = CommandFilter::new(wn, zeta, FilterLimits { magnitude: Some((-1.0, 3.0)), rate: Some(rate) }).unwrap();
            let slack = rate / (2.0 * zeta * wn) + 1e-9;
            let dt = 0.02 / wn;
            let (mut x1, mut x2) = f.reset_state(0.0, 0.0);
            for u in inputs {
                for _ in 0..1000 {
                    (x1, x2) = rk4(&f, (x1, x2), u, dt);
                    prop_assert!((-1.0 - slack..=3.0 + slack).contains(&x1), "position {x1} beyond the limits by more than {slack}");
                }
            }
        }
    }
}
