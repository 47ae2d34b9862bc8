//! What a refuted proof names, from `f64` evaluations at the proof point: the size of
//! `V' + W` there, and the entry of the structure the code's dynamics differ in, with both
//! values.

use crate::checks::lyapunov_derivative::derivative_at;
use crate::system::Structured;
use cfbs_kernel::structure::ErrorStructure;
use nalgebra::{DMatrix, DVector};
use num_dual::{Dual64, HyperDual64};

/// Relative residuals at or below this, at the proof point and around it, are the size
/// of the rounding of a constant formed in `f64`, not of a defect (the sampled derivative
/// check's tolerance is ten times larger).
pub const ROUNDING_LEVEL: f64 = 1e-10;

/// The states around a proof point that the rounding-level test also evaluates: the point
/// moved by a tenth of the loop's perturbation scale, three seeded draws.
fn around<S: crate::system::ClosedLoop>(sys: &S, at: &[f64]) -> Vec<Vec<f64>> {
    let scale: Vec<f64> = sys.perturbation_scale().iter().map(|s| 0.1 * s).collect();
    (0..3)
        .map(|k| crate::checks::perturbation::perturbed_state(at, &scale, 0x726f_756e + k))
        .collect()
}

/// A refuted identity's reason, and whether the refutation is at the size of rounding
/// (the `f64` residual at the proof point and around it within [`ROUNDING_LEVEL`]).
pub fn identity_failure<S: crate::system::ClosedLoop>(sys: &S, mode: &S::Mode, t: f64, at: &[f64]) -> (String, bool) {
    let s = derivative_at(sys, mode, t, at);
    // (around the point only: at a visited state the errors may be at the rounding level of
    // the state itself, and so their relative residual)
    let worst = around(sys, at)
        .iter()
        .map(|z| derivative_at(sys, mode, t, z).residual)
        .fold(0.0, f64::max);
    let rounding = worst <= ROUNDING_LEVEL;
    let why = if rounding {
        format!(
            "V' + W is not identically 0 on this path, but by at most {worst:.1e} relative at the proof point and around it: the size of rounding. A constant the identity needs exactly is formed in f64 (for example T::c(a * b)); formed in the scalar (T::c(a) * T::c(b)) it proves"
        )
    } else {
        format!(
            "V' + W is not identically 0 on this path (exactly, at a random point); at the proof point V' = {:.6e}, -W = {:.6e}, relative residual {:.2e}",
            s.vdot, -s.w, s.residual
        )
    };
    (why, rounding)
}

/// The largest relative residual of `nu' = A(sigma) nu` in `f64` at `z`, row by row
/// against the row's own scale.
fn structure_residual<S: Structured>(sys: &S, mode: &S::Mode, t: f64, z: &[f64], st: &ErrorStructure) -> f64 {
    let b = sys.behavior_of(mode);
    let mut f = vec![0.0; z.len()];
    sys.field(mode, t, z, &mut f);
    let zd: Vec<Dual64> = z.iter().zip(&f).map(|(&x, &dx)| Dual64::new(x, dx)).collect();
    let nu_dot: Vec<f64> = sys.errors(b, &zd).iter().map(|d| d.eps).collect();
    let nu = sys.errors(b, z);
    let a = st.matrix_at(&sys.sigma(b, z));
    a.iter()
        .zip(&nu_dot)
        .map(|(row, d)| {
            let predicted: f64 = row.iter().zip(&nu).map(|(x, v)| x * v).sum();
            let scale = d.abs() + row.iter().zip(&nu).map(|(x, v)| (x * v).abs()).sum::<f64>();
            if scale > 0.0 {
                (predicted - d).abs() / scale
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max)
}

/// Whether a refuted structure is refuted at the size of rounding only (see
/// [`identity_failure`]).
pub fn structure_at_rounding<S: Structured>(sys: &S, mode: &S::Mode, t: f64, at: &[f64], st: &ErrorStructure) -> Option<f64> {
    let worst = around(sys, at)
        .iter()
        .map(|z| structure_residual(sys, mode, t, z, st))
        .fold(0.0, f64::max);
    (worst <= ROUNDING_LEVEL).then_some(worst)
}

/// `nu` and its Jacobian `N = d nu / dz` at `z`.
pub(super) fn errors_jacobian<S: Structured>(sys: &S, b: S::Behavior, z: &[f64]) -> (DVector<f64>, DMatrix<f64>) {
    let n = z.len();
    let nu = sys.errors(b, z);
    let mut jac = DMatrix::zeros(nu.len(), n);
    let mut zd: Vec<Dual64> = z.iter().map(|&x| Dual64::from_re(x)).collect();
    for k in 0..n {
        zd[k].eps = 1.0;
        for (i, e) in sys.errors(b, &zd).iter().enumerate() {
            jac[(i, k)] = e.eps;
        }
        zd[k].eps = 0.0;
    }
    (DVector::from_vec(nu), jac)
}

/// The code's matrix `A` with `nu' = A nu` near `at`: at the state `z0` nearest `at` with
/// `nu(z0) = 0` (Gauss-Newton), `d nu' / dz = A N`, so `A = (d nu'/dz) N^T (N N^T)^-1`.
/// Returns `A` and `sigma(z0)`, or `None` where `N` is not of full row rank or no such
/// state is found.
pub(super) fn code_matrix<S: Structured>(sys: &S, mode: &S::Mode, t: f64, at: &[f64]) -> Option<(DMatrix<f64>, Vec<f64>)> {
    let b = sys.behavior_of(mode);
    let mut z = at.to_vec();
    let (mut nu, mut jac) = errors_jacobian(sys, b, &z);
    for _ in 0..4 {
        let gram = &jac * jac.transpose();
        let step = jac.transpose() * gram.lu().solve(&nu)?;
        for (x, d) in z.iter_mut().zip(step.iter()) {
            *x -= d;
        }
        (nu, jac) = errors_jacobian(sys, b, &z);
    }
    let scale = at.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    if nu.amax() > 1e-9 * scale {
        return None;
    }
    let n = z.len();
    let mut jdot = DMatrix::zeros(nu.len(), n);
    let mut zd: Vec<Dual64> = z.iter().map(|&x| Dual64::from_re(x)).collect();
    let mut fd = vec![Dual64::from_re(0.0); n];
    for k in 0..n {
        zd[k].eps = 1.0;
        sys.field(mode, t, &zd, &mut fd);
        zd[k].eps = 0.0;
        let zh: Vec<HyperDual64> = (0..n)
            .map(|j| HyperDual64::new(z[j], fd[j].re, if j == k { 1.0 } else { 0.0 }, fd[j].eps))
            .collect();
        for (i, e) in sys.errors(b, &zh).iter().enumerate() {
            jdot[(i, k)] = e.eps1eps2;
        }
    }
    let gram = &jac * jac.transpose();
    let a = jdot * jac.transpose() * gram.try_inverse()?;
    Some((a, sys.sigma(b, &z)))
}

/// The reason a refuted structure gives: the entry of row `row` (or, failing that, the
/// row) in which the code's dynamics differ from the declaration, with both values.
pub fn structure_failure<S: Structured>(sys: &S, mode: &S::Mode, t: f64, at: &[f64], st: &ErrorStructure, row: usize) -> String {
    let name = |i: usize| st.names.get(i).cloned().unwrap_or_else(|| format!("#{i}"));
    let fallback = format!(
        "the code's {}' is not the declared row of (-K + S(sigma)) nu (exactly, at a random point)",
        name(row)
    );
    let Some((a, sigma)) = code_matrix(sys, mode, t, at) else {
        return fallback;
    };
    let declared = st.matrix_at(&sigma);
    let n = declared.len();
    let mut worst: Option<(usize, usize, f64)> = None;
    for i in (row..n).chain(0..row) {
        for j in 0..n {
            let d = (a[(i, j)] - declared[i][j]).abs();
            if d > 1e-6 * (1.0 + declared[i][j].abs()) && worst.is_none_or(|w| (w.0 != row && i == row) || (w.0 == i && d > w.2)) {
                worst = Some((i, j, d));
            }
        }
        if worst.is_some_and(|w| w.0 == row) {
            break;
        }
    }
    match worst {
        Some((i, j, _)) => format!(
            "entry ({}, {}) of -K + S(sigma): declared {:.6}, the code's {:.6} (at the proof point's nearest state with nu = 0)",
            name(i),
            name(j),
            declared[i][j],
            a[(i, j)]
        ),
        None => fallback,
    }
}
