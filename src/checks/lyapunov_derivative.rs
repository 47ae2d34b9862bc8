//! `V_i'` along the implemented closed loop, exactly, against the theorem's `-W_i`.
//!
//! At a state `z` in mode `m` (behavior `i`), the vector field `F(z)` is the simulator's
//! own [`ClosedLoop::field`]; each partial derivative `dV_i/dz_k` is computed by a dual
//! number through [`ClosedLoop::lyapunov`] (forward-mode automatic differentiation: exact
//! up to floating-point rounding, no step size). Then `V_i' = sum_k dV_i/dz_k F_k` and the
//! residual `|V_i' + W_i|` is measured relative to `scale = sum_k |dV_i/dz_k F_k|`, the size
//! of the terms that must cancel (or `W_i` when larger).

use super::{num, CheckResult, DERIVATIVE_TOLERANCE};
use crate::system::ClosedLoop;
use num_dual::Dual64;

/// `V'`, `W` and the relative residual at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DerivativeSample {
    /// Time.
    pub t: f64,
    /// `V_i'` along the closed loop.
    pub vdot: f64,
    /// `W_i`.
    pub w: f64,
    /// `sum_k |dV/dz_k F_k|`.
    pub scale: f64,
    /// `|V' + W| / max(scale, W)` (0 where both are 0).
    pub residual: f64,
}

/// The exact derivative of `V` of `mode`'s behavior at `(t, z)`.
pub fn derivative_at<S: ClosedLoop>(sys: &S, mode: &S::Mode, t: f64, z: &[f64]) -> DerivativeSample {
    let b = sys.behavior_of(mode);
    let n = z.len();
    let mut f = vec![0.0; n];
    sys.field(mode, t, z, &mut f);
    let mut zd: Vec<Dual64> = z.iter().map(|&x| Dual64::from_re(x)).collect();
    let (mut vdot, mut scale) = (0.0, 0.0);
    for k in 0..n {
        if f[k] == 0.0 {
            continue;
        }
        zd[k].eps = 1.0;
        let term = sys.lyapunov(b, &zd).eps * f[k];
        zd[k].eps = 0.0;
        vdot += term;
        scale += term.abs();
    }
    let w = sys.decrease::<f64>(b, z);
    let denom = scale.max(w.abs());
    let residual = if denom > 0.0 { (vdot + w).abs() / denom } else { 0.0 };
    DerivativeSample {
        t,
        vdot,
        w,
        scale,
        residual,
    }
}

/// Whether one sample satisfies the theorem: `V' = -W` to [`DERIVATIVE_TOLERANCE`]
/// relative, and `V'` not positive beyond rounding of the same size.
pub fn sample_holds(s: &DerivativeSample) -> bool {
    s.residual <= DERIVATIVE_TOLERANCE && s.vdot <= DERIVATIVE_TOLERANCE * s.scale.max(s.w)
}

/// The check over `samples` of one behavior named `behavior`.
pub fn check(behavior: &str, samples: &[DerivativeSample], context: &str) -> CheckResult {
    let worst = samples.iter().copied().max_by(|a, b| a.residual.total_cmp(&b.residual));
    let max_vdot = samples.iter().map(|s| s.vdot).fold(f64::NEG_INFINITY, f64::max);
    let failures = samples.iter().filter(|s| !sample_holds(s)).count();
    let passed = failures == 0 && !samples.is_empty();
    let max_res = worst.map_or(f64::NAN, |s| s.residual);
    let summary = if samples.is_empty() {
        format!("no states of {behavior} were sampled")
    } else if passed {
        format!(
            "V' = -W at all {} {context}: largest relative residual {max_res:.2e} (tolerance {DERIVATIVE_TOLERANCE:.0e})",
            samples.len()
        )
    } else {
        let w = worst.expect("nonempty");
        format!(
            "V' = -W fails at {failures} of {} {context}: relative residual {:.2e} at t = {:.6} s (V' = {:.6e}, -W = {:.6e})",
            samples.len(),
            w.residual,
            w.t,
            w.vdot,
            -w.w
        )
    };
    CheckResult::new(
        "lyapunov_derivative",
        Some(behavior.to_string()),
        passed,
        summary,
        vec![
            ("samples", samples.len().into()),
            ("failures", failures.into()),
            ("max_relative_residual", num(max_res)),
            ("max_vdot", num(max_vdot)),
            ("worst_t", num(worst.map_or(f64::NAN, |s| s.t))),
            ("tolerance", num(DERIVATIVE_TOLERANCE)),
        ],
    )
}
