//! `V_i'` along the implemented closed loop, exactly, against the theorem's `-W_i`.
//!
//! At a state `z` in mode `m` (behavior `i`), the vector field `F(z)` is the simulator's
//! own [`ClosedLoop::field`]; each partial derivative `dV_i/dz_k` is computed by a dual
//! number through [`ClosedLoop::lyapunov`] (forward-mode automatic differentiation: exact
//! up to floating-point rounding, no step size). Then `V_i' = sum_k dV_i/dz_k F_k` and the
//! residual `|V_i' + W_i|` is measured relative to `scale = sum_k |dV_i/dz_k F_k|`, the size
//! of the terms that must cancel (or `W_i` when larger). The states the loop says `V_i` does
//! not read ([`ClosedLoop::lyapunov_ignores`]) enter as one term, `grad V . F` along them
//! alone by one dual evaluation: 0 when the loop is right, and if it is wrong `V'` is still
//! exact and the scale only smaller.
//!
//! Where `V'` and `W` are themselves at the rounding level (for example `nu ~ 1e-8` of the
//! state's size, so that `nu = x - x_c` carries a relative rounding error of 1e-8), a fixed
//! relative tolerance would call rounding a failure. For such samples the residual is also
//! compared with its *rounding floor*: `64 eps sum_j (|dV'/dz_j| + |dW/dz_j|) |z_j|`, the
//! first-order effect on each side of the identity of rounding the state entries (which is
//! what the cancellation `x - x_c` amplifies), computed exactly with hyper-dual numbers. A sample
//! holds when its residual is within 1e-9 relative or within that floor.

use super::result::Figure;
use super::result::{num, CheckId, CheckResult, DERIVATIVE_TOLERANCE};
use crate::system::ClosedLoop;
use num_dual::{Dual64, HyperDual64};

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
    /// `|V' + W|` below which the residual is rounding (see the module docs); computed
    /// only for samples outside the relative tolerance, else 0, and only as far as it
    /// covers `|V' + W|` and `V'` ([`rounding_floor_to`]).
    pub rounding_floor: f64,
}

/// `64 eps sum_j (|dV'/dz_j| + |dW/dz_j|) |z_j|`, and at least the second-order floor
/// `(1e3 eps (1 + max_j |z_j|))^2` (where the first-order terms vanish). For each `j`, one dual evaluation of the field
/// gives `F` and `dF/dz_j`; a hyper-dual evaluation of `V` at
/// `z + e1 F + e2 u_j + e1 e2 dF/dz_j` then gives `d(grad V . F)/dz_j` exactly.
pub fn rounding_floor<S: ClosedLoop>(sys: &S, mode: &S::Mode, t: f64, z: &[f64]) -> f64 {
    rounding_floor_to(sys, mode, t, z, f64::INFINITY)
}

/// [`rounding_floor`] summed only until it reaches `needed`, the states with the largest
/// `|z_j|` first: the floor itself when it is below `needed`, else a part of its sum that
/// is at least `needed` (each term costs an evaluation of the field, and a sample only
/// asks whether the floor covers its residual).
pub fn rounding_floor_to<S: ClosedLoop>(sys: &S, mode: &S::Mode, t: f64, z: &[f64], needed: f64) -> f64 {
    let b = sys.behavior_of(mode);
    let n = z.len();
    let second_order = (1e3 * f64::EPSILON * (1.0 + z.iter().fold(0.0f64, |m, x| m.max(x.abs())))).powi(2);
    if second_order >= needed {
        return second_order;
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &c| z[c].abs().total_cmp(&z[a].abs()));
    let mut zd: Vec<Dual64> = z.iter().map(|&x| Dual64::from_re(x)).collect();
    let mut fd = vec![Dual64::from_re(0.0); n];
    let mut sum = 0.0;
    for j in order {
        zd[j].eps = 1.0;
        sys.field(mode, t, &zd, &mut fd);
        let zh: Vec<HyperDual64> = (0..n)
            .map(|k| HyperDual64::new(z[k], fd[k].re, if k == j { 1.0 } else { 0.0 }, fd[k].eps))
            .collect();
        let d_vdot = sys.lyapunov(b, &zh).eps1eps2;
        let d_w = sys.decrease(b, &zd).eps;
        zd[j].eps = 0.0;
        sum += (d_vdot.abs() + d_w.abs()) * z[j].abs();
        if 64.0 * f64::EPSILON * sum >= needed {
            break;
        }
    }
    (64.0 * f64::EPSILON * sum).max(second_order)
}

/// The exact derivative of `V` of `mode`'s behavior at `(t, z)`.
pub fn derivative_at<S: ClosedLoop>(sys: &S, mode: &S::Mode, t: f64, z: &[f64]) -> DerivativeSample {
    let mut f = vec![0.0; z.len()];
    sys.field(mode, t, z, &mut f);
    derivative_along(sys, mode, t, z, &f)
}

/// [`derivative_at`] where the field `f` at `(t, z)` is already known (bit for bit
/// [`ClosedLoop::field`]: a row's recorded field, or one evaluation that also gave the
/// readout).
pub fn derivative_along<S: ClosedLoop>(sys: &S, mode: &S::Mode, t: f64, z: &[f64], f: &[f64]) -> DerivativeSample {
    let b = sys.behavior_of(mode);
    let n = z.len();
    let mut zd: Vec<Dual64> = z.iter().map(|&x| Dual64::from_re(x)).collect();
    let mut ignored = vec![false; n];
    for k in sys.lyapunov_ignores(b) {
        if let Some(i) = ignored.get_mut(k) {
            *i = true;
        }
    }
    let (mut vdot, mut scale) = (0.0, 0.0);
    for k in 0..n {
        if f[k] == 0.0 || ignored[k] {
            continue;
        }
        zd[k].eps = 1.0;
        let term = sys.lyapunov(b, &zd).eps * f[k];
        zd[k].eps = 0.0;
        vdot += term;
        scale += term.abs();
    }
    // the states V is said not to read, along F together: 0 if the hint is right, and
    // their exact part of V' if not (one term in the scale where it would have been many)
    if ignored.contains(&true) {
        for k in (0..n).filter(|&k| ignored[k]) {
            zd[k].eps = f[k];
        }
        let term = sys.lyapunov(b, &zd).eps;
        vdot += term;
        scale += term.abs();
    }
    let w = sys.decrease::<f64>(b, z);
    let denom = scale.max(w.abs());
    let residual = if denom > 0.0 { (vdot + w).abs() / denom } else { 0.0 };
    // the floor only as far as it must reach for the sample to hold
    let rounding_floor = if residual > DERIVATIVE_TOLERANCE {
        rounding_floor_to(sys, mode, t, z, (vdot + w).abs().max(vdot))
    } else {
        0.0
    };
    DerivativeSample {
        t,
        vdot,
        w,
        scale,
        residual,
        rounding_floor,
    }
}

/// Whether one sample satisfies the theorem: `V' = -W` to [`DERIVATIVE_TOLERANCE`]
/// relative or to its rounding floor, and `V'` not positive beyond the same bound.
pub fn sample_holds(s: &DerivativeSample) -> bool {
    let bound = (DERIVATIVE_TOLERANCE * s.scale.max(s.w)).max(s.rounding_floor);
    (s.vdot + s.w).abs() <= bound && s.vdot <= bound
}

/// `W` above which a sample is clear of rounding for the summary's figure.
pub const CLEAR_OF_ROUNDING: f64 = 1e-6;

/// Whether the sample was decided by its rounding floor rather than the relative tolerance.
fn at_rounding_level(s: &DerivativeSample) -> bool {
    s.residual > DERIVATIVE_TOLERANCE && (s.vdot + s.w).abs() <= s.rounding_floor
}

/// The check over `samples` of one behavior named `behavior`.
pub fn check(behavior: &str, samples: &[DerivativeSample], context: &str) -> CheckResult {
    let failures: Vec<&DerivativeSample> = samples.iter().filter(|s| !sample_holds(s)).collect();
    let rounding = samples.iter().filter(|s| at_rounding_level(s)).count();
    let relative = samples.iter().filter(|s| !at_rounding_level(s));
    let max_res = relative.map(|s| s.residual).fold(0.0, f64::max);
    let max_vdot = samples.iter().map(|s| s.vdot).fold(f64::NEG_INFINITY, f64::max);
    let max_res_clear = samples
        .iter()
        .filter(|s| s.w > CLEAR_OF_ROUNDING)
        .map(|s| s.residual)
        .fold(0.0, f64::max);
    let passed = failures.is_empty() && !samples.is_empty();
    let summary = if samples.is_empty() {
        format!("no states of {behavior} were sampled")
    } else if let Some(w) = failures.iter().max_by(|a, b| a.residual.total_cmp(&b.residual)) {
        format!(
            "V' = -W fails at {} of {} {context}: relative residual {:.2e} at t = {:.6} s (V' = {:.6e}, -W = {:.6e})",
            failures.len(),
            samples.len(),
            w.residual,
            w.t,
            w.vdot,
            -w.w
        )
    } else {
        format!(
            "V' = -W at all {} {context}: largest relative residual {max_res_clear:.2e} where W > {CLEAR_OF_ROUNDING:.0e}, {max_res:.2e} overall (tolerance {DERIVATIVE_TOLERANCE:.0e}){}",
            samples.len(),
            if rounding > 0 {
                format!("; {rounding} states within their rounding floor")
            } else {
                String::new()
            }
        )
    };
    let worst_t = failures.first().map_or(f64::NAN, |s| s.t);
    CheckResult::new(
        CheckId::LyapunovDerivative,
        Some(behavior.to_string()),
        passed,
        summary,
        vec![
            (Figure::SAMPLES, samples.len().into()),
            (Figure::FAILURES, failures.len().into()),
            (Figure::ROUNDING_LEVEL_SAMPLES, rounding.into()),
            (Figure::MAX_RELATIVE_RESIDUAL, num(max_res)),
            (Figure::MAX_RELATIVE_RESIDUAL_W_GT_1E_6, num(max_res_clear)),
            (Figure::MAX_VDOT, num(max_vdot)),
            (Figure::FIRST_FAILURE_T, num(worst_t)),
            (Figure::TOLERANCE, num(DERIVATIVE_TOLERANCE)),
        ],
    )
}
