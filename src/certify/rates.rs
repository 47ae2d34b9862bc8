//! Decay-rate certificates.
//!
//! *Quadratic rate of a fixed matrix* (`x' = A x`): the largest `alpha` with `P >= I` and
//! `A^T P + P A <= -2 alpha P`, found by bisection on SDP feasibility (clarabel), then the
//! rate is rounded down (0.999 of the bisection's value, to 6 decimals), `P` is solved for
//! the largest margin at that rate, rounded to 12 significant digits, and the claim is
//! re-verified exactly: `P > 0` and `-(A^T P + P A + 2 alpha P) >= 0` by exact LDL^T.
//!
//! *Robust rate of a behavior's whole error system* on an envelope (`nu' = (-K + S(sigma)) nu`,
//! `sigma` in a box): `P~ = P + eps E`, `E` pairing each inner loop's `nu_k` with its
//! integral error `e_k` (the Lyapunov function's own `P` gives only `V' <= 0`). Since
//! `P S_j + S_j^T P = 0`, the part of `A(sigma)^T P~ + P~ A(sigma)` that varies with `sigma`
//! is `eps sum_j sigma_j N_j`, `N_j = E S_j + S_j^T E`; each off-diagonal pair `n (e_a e_b^T
//! + e_b e_a^T)` of `N_j` is bounded by `|n| (tau e_a e_a^T + e_b e_b^T / tau)` (tau on the
//! integral-error side), so `M(c) + sum_j r_j G_j <= 0` at the box centre `c` with radii `r`
//! proves `M(sigma) <= 0` on the whole box. The verifier rebuilds every matrix from the gains.

// Matrix code indexes rows and columns together; index loops read better here.
#![allow(clippy::needless_range_loop)]

use crate::controller::structure::ErrorStructure;
use crate::exact::{self, definiteness, Definiteness, QMatrix, Q};
use crate::sdp::{bisect, MatExpr, Sdp};
use num_traits::{One, Signed, Zero};

/// What a rate search found (floating point, before the exact check).
#[derive(Clone, Debug)]
pub struct RateSearch {
    /// The certified rate (rounded down), exact.
    pub alpha: Q,
    /// `P` rounded to rationals.
    pub p: QMatrix,
    /// SDP solves.
    pub solves: usize,
    /// Total solver seconds.
    pub seconds: f64,
    /// The spectral abscissa bound `-max Re(eig A)` (floating).
    pub abscissa: f64,
}

fn lyapunov_sdp(a: &[Vec<f64>], alpha: f64) -> (Sdp, crate::sdp::SymVar, usize) {
    let n = a.len();
    let mut sdp = Sdp::new();
    let p = sdp.symmetric(n);
    let t = sdp.scalar();
    let mut pos = MatExpr::zero(n);
    let mut cap = MatExpr::zero(n);
    let mut lyap = MatExpr::zero(n);
    for i in 0..n {
        for j in i..n {
            pos.add_term(p.index[i][j], i, j, 1.0);
            cap.add_term(p.index[i][j], i, j, -1.0);
            // -(A^T P + P A + 2 alpha P)_{ij} - t delta_ij
            for (k, row) in a.iter().enumerate() {
                lyap.add_term(p.index[k][j], i, j, -row[i]);
                lyap.add_term(p.index[i][k], i, j, -row[j]);
            }
            lyap.add_term(p.index[i][j], i, j, -2.0 * alpha);
        }
        pos.add_constant(i, i, -1.0);
        cap.add_constant(i, i, 1e4);
        lyap.add_term(t, i, i, -1.0);
    }
    sdp.lmi(pos);
    sdp.lmi(cap);
    sdp.lmi(lyap);
    let mut bound = MatExpr::zero(1);
    bound.add_constant(0, 0, 1.0);
    bound.add_term(t, 0, 0, -1.0);
    sdp.lmi(bound);
    sdp.minimize(&[(t, -1.0)]);
    (sdp, p, t)
}

/// `-max Re(eig a)`.
pub fn spectral_abscissa(a: &[Vec<f64>]) -> f64 {
    let n = a.len();
    let m = nalgebra::DMatrix::from_fn(n, n, |i, j| a[i][j]);
    -m.complex_eigenvalues().iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
}

/// The best quadratic decay rate of `x' = a x`, with `P`, by SDP bisection.
pub fn search(a: &[Vec<f64>]) -> Option<RateSearch> {
    let abscissa = spectral_abscissa(a);
    if abscissa.is_nan() || abscissa <= 0.0 {
        return None;
    }
    let (mut solves, mut seconds) = (0, 0.0);
    let mut feasible = |alpha: f64| {
        let (sdp, _, t) = lyapunov_sdp(a, alpha);
        let sol = sdp.solve();
        solves += 1;
        seconds += sol.seconds;
        sol.solved && sol.x[t] > 1e-9
    };
    let found = bisect(0.0, abscissa, 1e-6 * abscissa, &mut feasible)?;
    let alpha = exact::floor_decimal(&exact::from_f64(0.999 * found), 6);
    let (sdp, p, _) = lyapunov_sdp(a, exact::to_f64(&alpha));
    let sol = sdp.solve();
    solves += 1;
    seconds += sol.seconds;
    let pv = p.value(&sol.x);
    let n = a.len();
    let mut pq = exact::zeros(n, n);
    for i in 0..n {
        for j in i..n {
            let v = exact::round(pv[i][j], 12);
            pq[i][j] = v.clone();
            pq[j][i] = v;
        }
    }
    Some(RateSearch {
        alpha,
        p: pq,
        solves,
        seconds,
        abscissa,
    })
}

/// Exact check that `V = x^T P x` decays at rate `alpha` along `x' = a x`: `P > 0` and
/// `-(a^T P + P a + 2 alpha P) >= 0`. `Err` carries the reason (with a witness).
pub fn verify(a: &QMatrix, p: &QMatrix, alpha: &Q) -> Result<String, String> {
    if p.len() != a.len() || p.iter().any(|r| r.len() != a.len()) {
        return Err("P has the wrong size".into());
    }
    match definiteness(p) {
        Definiteness::PositiveDefinite { .. } => {}
        Definiteness::NotSymmetric(i, j) => return Err(format!("P is not symmetric at ({i}, {j})")),
        d => return Err(format!("P is not positive definite: {}", describe(&d))),
    }
    let at = exact::transpose(a);
    let lhs = exact::add_scaled(
        &exact::add_scaled(&exact::mul(&at, p), &exact::mul(p, a), &Q::one()),
        p,
        &(Q::from_integer(2.into()) * alpha),
    );
    let m: QMatrix = lhs.iter().map(|r| r.iter().map(|x| -x).collect()).collect();
    match definiteness(&m) {
        Definiteness::PositiveDefinite { min_pivot } => Ok(format!(
            "exact LDL^T: P > 0, -(A^T P + P A + 2 alpha P) > 0 (smallest pivot {:.3e})",
            exact::to_f64(&min_pivot)
        )),
        Definiteness::PositiveSemidefinite => Ok("exact LDL^T: P > 0, -(A^T P + P A + 2 alpha P) >= 0 (singular)".into()),
        d => Err(format!("-(A^T P + P A + 2 alpha P) is not PSD: {}", describe(&d))),
    }
}

/// A sentence for a failed definiteness test.
pub fn describe(d: &Definiteness) -> String {
    match d {
        Definiteness::Indefinite { witness, value } => format!(
            "witness v = [{}] gives v^T M v = {} < 0",
            witness.iter().map(exact::to_string).collect::<Vec<_>>().join(", "),
            exact::to_string(value)
        ),
        Definiteness::NotSymmetric(i, j) => format!("not symmetric at ({i}, {j})"),
        other => format!("{other:?}"),
    }
}

/// A box of coefficient values: centre and radius of each `sigma_j`.
#[derive(Clone, Debug, PartialEq)]
pub struct Envelope {
    /// `(centre, radius)` per coefficient, in the structure's order.
    pub boxes: Vec<(Q, Q)>,
    /// Where the bounds come from.
    pub statement: String,
}

/// Whether coordinate `i` of the structure is an integral error (`e_...`).
fn is_integral(s: &ErrorStructure, i: usize) -> bool {
    s.names[i].starts_with("e_")
}

/// `P~ = P + eps E`.
pub fn augmented_p(s: &ErrorStructure, eps: &Q) -> QMatrix {
    let n = s.p.len();
    let mut p = exact::zeros(n, n);
    for (i, pi) in s.p.iter().enumerate() {
        p[i][i] = pi.clone();
    }
    for (i, name) in s.names.iter().enumerate() {
        if let Some(loop_name) = name.strip_prefix("e_") {
            if let Some(j) = s.names.iter().position(|x| x == &format!("nu_{loop_name}")) {
                p[i][j] = eps.clone();
                p[j][i] = eps.clone();
            }
        }
    }
    p
}

/// `M = A(c)^T P~ + P~ A(c) + 2 alpha P~ + sum_j r_j G_j` (must be <= 0).
pub fn robust_matrix(s: &ErrorStructure, env: &Envelope, eps: &Q, tau: &Q, alpha: &Q) -> QMatrix {
    let n = s.p.len();
    let pt = augmented_p(s, eps);
    // A(c) = -K + S0 + sum c_j S_j
    let mut a = s.constant.clone();
    for i in 0..n {
        a[i][i] -= &s.k[i];
    }
    for ((_, sj), (c, _)) in s.sigma.iter().zip(&env.boxes) {
        a = exact::add_scaled(&a, sj, c);
    }
    let at = exact::transpose(&a);
    let mut m = exact::add_scaled(
        &exact::add_scaled(&exact::mul(&at, &pt), &exact::mul(&pt, &a), &Q::one()),
        &pt,
        &(Q::from_integer(2.into()) * alpha),
    );
    for ((_, sj), (_, r)) in s.sigma.iter().zip(&env.boxes) {
        if r.is_zero() {
            continue;
        }
        let nj = exact::add_scaled(&exact::mul(&exact::transpose(sj), &pt), &exact::mul(&pt, sj), &Q::one());
        for a_ in 0..n {
            if !nj[a_][a_].is_zero() {
                m[a_][a_] += r * nj[a_][a_].abs();
            }
            for b in (a_ + 1)..n {
                let v = &nj[a_][b];
                if v.is_zero() {
                    continue;
                }
                let (ta, tb) = match (is_integral(s, a_), is_integral(s, b)) {
                    (true, false) => (tau.clone(), Q::one() / tau),
                    (false, true) => (Q::one() / tau, tau.clone()),
                    _ => (Q::one(), Q::one()),
                };
                m[a_][a_] += r * v.abs() * ta;
                m[b][b] += r * v.abs() * tb;
            }
        }
    }
    m
}

/// Exact check of a robust rate: `P~ > 0` and `-M >= 0`.
pub fn verify_robust(s: &ErrorStructure, env: &Envelope, eps: &Q, tau: &Q, alpha: &Q) -> Result<String, String> {
    if !tau.is_positive() {
        return Err("tau must be positive".into());
    }
    match definiteness(&augmented_p(s, eps)) {
        Definiteness::PositiveDefinite { .. } => {}
        d => return Err(format!("P~ is not positive definite: {}", describe(&d))),
    }
    let m = robust_matrix(s, env, eps, tau, alpha);
    let neg: QMatrix = m.iter().map(|r| r.iter().map(|x| -x).collect()).collect();
    match definiteness(&neg) {
        Definiteness::PositiveDefinite { min_pivot } => Ok(format!(
            "exact LDL^T: P~ > 0 and the bounded LMI holds on the whole box (smallest pivot {:.3e})",
            exact::to_f64(&min_pivot)
        )),
        Definiteness::PositiveSemidefinite => Ok("exact LDL^T: P~ > 0 and the bounded LMI holds on the whole box (singular)".into()),
        d => Err(format!("the bounded LMI fails: {}", describe(&d))),
    }
}

/// The largest eigenvalue of a rational symmetric matrix, in floating point (for the search).
fn max_eig(m: &QMatrix) -> f64 {
    let n = m.len();
    let d = nalgebra::DMatrix::from_fn(n, n, |i, j| exact::to_f64(&m[i][j]));
    d.symmetric_eigen().eigenvalues.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Searches `eps`, `tau` and the largest `alpha` for the robust rate (floating point on
/// the exact matrices), then rounds `alpha` down; `None` when no positive rate was found.
pub fn search_robust(s: &ErrorStructure, env: &Envelope) -> Option<(Q, Q, Q)> {
    let mut best: Option<(f64, Q, Q)> = None;
    for eps_s in ["1/10", "1/20", "1/50", "1/100", "1/200", "1/500"] {
        for tau_s in ["1", "1/2", "1/5", "1/10", "1/20", "1/50"] {
            let (eps, tau) = (exact::parse(eps_s)?, exact::parse(tau_s)?);
            let feasible = |alpha: f64| max_eig(&robust_matrix(s, env, &eps, &tau, &exact::from_f64(alpha))) < 0.0;
            if !feasible(0.0) {
                continue;
            }
            let hi = 10.0;
            if let Some(a) = bisect(0.0, hi, 1e-6, feasible) {
                if best.as_ref().is_none_or(|(b, _, _)| a > *b) {
                    best = Some((a, eps, tau));
                }
            }
        }
    }
    let (a, eps, tau) = best?;
    let alpha = exact::floor_decimal(&exact::from_f64(0.99 * a), 6);
    alpha.is_positive().then_some((alpha, eps, tau))
}
