//! Finding decay-rate evidence (untrusted: every result goes through the kernel's exact
//! check, [`crate::kernel::rate`]).
//!
//! *A fixed matrix* `x' = A x`: the best quadratic rate is the spectral abscissa
//! `-max Re eig(A)` (closed form, no SDP). cfbs takes `alpha` just below it (0.9999 of it,
//! to 8 significant digits) and solves the Lyapunov equation
//! `(A + alpha I)^T P + P (A + alpha I) = -I` *exactly* in rationals, so that `P` needs no
//! rounding and `-(A^T P + P A + 2 alpha P) = I`.
//!
//! *A behavior's whole error system on an envelope*: for fixed `eps` and `tau` the bounded
//! LMI is `M0 + 2 alpha P~ <= 0` (see [`crate::kernel::rate`]), whose largest `alpha` is
//! `-lambda_max(L^-1 M0 L^-T) / 2` with `P~ = L L^T` (a generalized eigenvalue, closed
//! form); cfbs maximizes it over `(eps, tau)` by a log-spaced grid and a local pattern
//! search, in floating point, then rounds `alpha` down and lets the kernel decide.

// Matrix code indexes rows and columns together; index loops read better here.
#![allow(clippy::needless_range_loop)]

use crate::kernel::envelope::Envelope;
use crate::kernel::rate;
use crate::kernel::rational::{self, QMatrix, Q};
use crate::kernel::structure::ErrorStructure;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Mat, Par, Side};
use num_traits::{One, Signed, Zero};

/// What a rate search found, before the kernel's check.
#[derive(Clone, Debug)]
pub struct RateSearch {
    /// The rate (rounded down), exact.
    pub alpha: Q,
    /// `P`, exact.
    pub p: QMatrix,
    /// `-max Re(eig A)` in floating point.
    pub abscissa: f64,
}

/// `-max Re(eig a)` (faer's dense eigenvalues); NaN when they cannot be computed.
pub fn spectral_abscissa(a: &[Vec<f64>]) -> f64 {
    let n = a.len();
    let m = Mat::from_fn(n, n, |i, j| a[i][j]);
    match m.eigenvalues() {
        Ok(eig) => -eig.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max),
        Err(_) => f64::NAN,
    }
}

/// The exact `P` with `B^T P + P B = -I`, `B = a + alpha I` (`None` if singular).
pub fn lyapunov_exact(a: &QMatrix, alpha: &Q) -> Option<QMatrix> {
    let n = a.len();
    let mut bm = a.clone();
    for i in 0..n {
        bm[i][i] += alpha;
    }
    // unknowns: P[i][j], i <= j
    let idx: Vec<(usize, usize)> = (0..n).flat_map(|i| (i..n).map(move |j| (i, j))).collect();
    let pos = |i: usize, j: usize| idx.iter().position(|&x| x == (i.min(j), i.max(j))).unwrap_or(0);
    let mut m = rational::zeros(idx.len(), idx.len());
    let mut rhs = vec![Q::zero(); idx.len()];
    for (row, &(i, j)) in idx.iter().enumerate() {
        // (B^T P + P B)_{ij} = sum_k B_ki P_kj + P_ik B_kj
        for k in 0..n {
            m[row][pos(k, j)] += &bm[k][i];
            m[row][pos(i, k)] += &bm[k][j];
        }
        if i == j {
            rhs[row] = -Q::one();
        }
    }
    let x = crate::linsolve::solve(m, rhs)?;
    let mut p = rational::zeros(n, n);
    for (v, &(i, j)) in x.into_iter().zip(&idx) {
        p[i][j] = v.clone();
        p[j][i] = v;
    }
    Some(p)
}

/// Evidence for the rate of `x' = a x`: `alpha` just below the spectral abscissa, `P` from
/// the exact Lyapunov equation, backed off until the kernel's check passes. `None` when
/// `a` is not Hurwitz.
pub fn linear(a: &QMatrix) -> Option<RateSearch> {
    let af: Vec<Vec<f64>> = a.iter().map(|r| r.iter().map(rational::to_f64).collect()).collect();
    let abscissa = spectral_abscissa(&af);
    if !abscissa.is_finite() || abscissa <= 0.0 {
        return None;
    }
    let mut fraction = 0.9999;
    for _ in 0..20 {
        let alpha = rational::round(fraction * abscissa, 8);
        if alpha.is_positive() {
            if let Some(p) = lyapunov_exact(a, &alpha) {
                if rate::verify(a, &p, &alpha).is_ok() {
                    return Some(RateSearch { alpha, p, abscissa });
                }
            }
        }
        fraction *= 0.99;
    }
    None
}

fn to_f64_matrix(m: &QMatrix) -> Mat<f64> {
    let n = m.len();
    Mat::from_fn(n, n, |i, j| rational::to_f64(&m[i][j]))
}

/// The parts of the bounded LMI that do not change with `(eps, tau)`, in floating point.
struct RobustParts {
    /// `A(c)^T P + P A(c)`.
    base_p: Mat<f64>,
    /// `A(c)^T E + E A(c)`.
    base_e: Mat<f64>,
    /// `P`.
    p: Mat<f64>,
    /// `E`.
    e: Mat<f64>,
    /// `(r_j, S_j^T E + E S_j)` for each coefficient with a nonzero radius.
    spread: Vec<(f64, Mat<f64>)>,
    /// Whether each coordinate is an integral error.
    integral: Vec<bool>,
}

impl RobustParts {
    fn new(s: &ErrorStructure, env: &Envelope) -> Self {
        let n = s.p.len();
        let p = to_f64_matrix(&rate::augmented_p(s, &Q::zero()));
        let e = to_f64_matrix(&rate::augmented_p(s, &Q::one())) - &p;
        let mut a = to_f64_matrix(&s.constant);
        for i in 0..n {
            a[(i, i)] -= rational::to_f64(&s.k[i]);
        }
        for ((_, sj), (c, _)) in s.sigma.iter().zip(&env.boxes) {
            a = &a + to_f64_matrix(sj) * faer::Scale(rational::to_f64(c));
        }
        let spread = s
            .sigma
            .iter()
            .zip(&env.boxes)
            .filter(|(_, (_, r))| !r.is_zero())
            .map(|((_, sj), (_, r))| {
                let sj = to_f64_matrix(sj);
                (rational::to_f64(r), sj.transpose() * &e + &e * &sj)
            })
            .collect();
        Self {
            base_p: a.transpose() * &p + &p * &a,
            base_e: a.transpose() * &e + &e * &a,
            p,
            e,
            spread,
            integral: s.names.iter().map(|x| x.starts_with("e_")).collect(),
        }
    }

    /// The largest `alpha` of the bounded LMI at `(eps, tau)` (floating point), or `None`
    /// when `P~` is not positive definite.
    fn best_alpha(&self, eps: f64, tau: f64) -> Option<f64> {
        let n = self.p.nrows();
        let pt = &self.p + &self.e * faer::Scale(eps);
        let mut m = &self.base_p + &self.base_e * faer::Scale(eps);
        for (r, nj) in &self.spread {
            for a in 0..n {
                m[(a, a)] += r * eps * nj[(a, a)].abs();
                for b in (a + 1)..n {
                    let v = (r * eps * nj[(a, b)]).abs();
                    if v == 0.0 {
                        continue;
                    }
                    let (ta, tb) = match (self.integral[a], self.integral[b]) {
                        (true, false) => (tau, 1.0 / tau),
                        (false, true) => (1.0 / tau, tau),
                        _ => (1.0, 1.0),
                    };
                    m[(a, a)] += v * ta;
                    m[(b, b)] += v * tb;
                }
            }
        }
        // C = L^-1 M L^-T with P~ = L L^T: L^-1 (L^-1 M)^T, M symmetric
        let llt = pt.llt(Side::Lower).ok()?;
        let l = llt.L();
        solve_lower_triangular_in_place(l, m.as_mut(), Par::Seq);
        let mut c = m.transpose().to_owned();
        solve_lower_triangular_in_place(l, c.as_mut(), Par::Seq);
        let c = (&c + c.transpose()) * faer::Scale(0.5);
        let top = c
            .self_adjoint_eigenvalues(Side::Lower)
            .ok()?
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max);
        Some(-top / 2.0)
    }
}

/// Evidence for a behavior's whole-system rate on `env`: `(alpha, eps, tau)`, `alpha`
/// rounded down and backed off until the kernel's check passes; `None` when no positive
/// rate was found.
pub fn envelope(s: &ErrorStructure, env: &Envelope) -> Option<(Q, Q, Q)> {
    let parts = RobustParts::new(s, env);
    let f = |le: f64, lt: f64| {
        parts
            .best_alpha(libm::pow(10.0, le), libm::pow(10.0, lt))
            .unwrap_or(f64::NEG_INFINITY)
    };
    // log10 eps in [-4, 0], log10 tau in [-3, 1]
    let mut best = (f64::NEG_INFINITY, -2.0, 0.0);
    for i in 0..=16 {
        for j in 0..=16 {
            let (le, lt) = (-4.0 + 0.25 * i as f64, -3.0 + 0.25 * j as f64);
            let v = f(le, lt);
            if v > best.0 {
                best = (v, le, lt);
            }
        }
    }
    let mut step = 0.125;
    while step > 1e-4 {
        let mut moved = false;
        for (de, dt) in [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)] {
            let v = f(best.1 + de, best.2 + dt);
            if v > best.0 {
                best = (v, best.1 + de, best.2 + dt);
                moved = true;
            }
        }
        if !moved {
            step /= 2.0;
        }
    }
    let (a, le, lt) = best;
    if !(a.is_finite() && a > 0.0) {
        return None;
    }
    let eps = rational::round(libm::pow(10.0, le), 6);
    let tau = rational::round(libm::pow(10.0, lt), 6);
    let mut fraction = 0.999;
    for _ in 0..20 {
        let alpha = rational::round(fraction * a, 8);
        if alpha.is_positive() && rate::verify_robust(s, env, &eps, &tau, &alpha).is_ok() {
            return Some((alpha, eps, tau));
        }
        fraction *= 0.98;
    }
    None
}

/// Evidence for a dissipation inequality, before the kernel's check.
#[derive(Clone, Debug)]
pub struct DissipationSearch {
    /// The rate, exact.
    pub alpha: Q,
    /// The gain on `|d|^2`, exact.
    pub gamma: Q,
    /// `gamma / (2 alpha lambda_min(P))`: the squared ultimate bound on `|nu|` per unit
    /// `sup |d|^2`, the figure the search minimizes.
    pub bound_per_disturbance: f64,
}

/// Fractions of the certified rate tried for the dissipation rate `alpha` (a smaller
/// `alpha` leaves more of the decay for the disturbance, so `gamma` falls).
const DISSIPATION_FRACTIONS: [f64; 9] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9];

/// `lambda_max(X^T X)` and `lambda_min(P)` for `X = L^-1 P`, `Q = L L^T` (floating point):
/// the least `gamma` with `[[-Q, P], [P, -gamma I]] <= 0`, and the scale of `V`.
fn least_gamma(q: &Mat<f64>, p: &Mat<f64>) -> Option<(f64, f64)> {
    let llt = q.llt(Side::Lower).ok()?;
    let mut x = p.to_owned();
    solve_lower_triangular_in_place(llt.L(), x.as_mut(), Par::Seq);
    let g = x.transpose() * &x;
    let g = (&g + g.transpose()) * faer::Scale(0.5);
    let top = g
        .self_adjoint_eigenvalues(Side::Lower)
        .ok()?
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
    let low = p
        .self_adjoint_eigenvalues(Side::Lower)
        .ok()?
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    (top.is_finite() && low > 0.0).then_some((top, low))
}

/// `gamma` rounded up to 6 digits with a relative margin, raised until `verify` accepts it.
fn exact_gamma(gamma: f64, verify: impl Fn(&Q) -> bool) -> Option<Q> {
    let mut g = gamma * (1.0 + 1e-5);
    for _ in 0..20 {
        let q = rational::round(g, 6);
        if q.is_positive() && verify(&q) {
            return Some(q);
        }
        g *= 1.01;
    }
    None
}

/// Evidence for `V' <= -2 alpha V + gamma |d|^2` along `x' = a x + d`: for each fraction of
/// the certified rate, `P` from the exact Lyapunov equation (so that
/// `A^T P + P A + 2 alpha P = -I` and the least `gamma` is `lambda_max(P)^2`); the
/// fraction with the smallest ultimate bound per unit disturbance, checked by the kernel.
pub fn linear_dissipation(a: &QMatrix, alpha_rate: &Q) -> Option<(DissipationSearch, QMatrix)> {
    let n = a.len();
    let candidates = DISSIPATION_FRACTIONS.iter().filter_map(|f| {
        let alpha = rational::round(f * rational::to_f64(alpha_rate), 8);
        let p = lyapunov_exact(a, &alpha)?;
        let (top, low) = least_gamma(&Mat::<f64>::identity(n, n), &to_f64_matrix(&p))?;
        Some((alpha, top, low, p))
    });
    best_verified(candidates.collect(), |alpha, g, p| rate::verify_dissipation(a, p, alpha, g).is_ok())
}

/// The candidate `(alpha, least gamma, lambda_min(P), P)` with the smallest ultimate bound
/// per unit disturbance whose `gamma`, rounded up, the kernel accepts (tried best first, so
/// that only one exact check runs when the best one holds).
fn best_verified<P>(mut candidates: Vec<(Q, f64, f64, P)>, verify: impl Fn(&Q, &Q, &P) -> bool) -> Option<(DissipationSearch, P)> {
    let bound = |alpha: &Q, gamma: f64, low: f64| gamma / (2.0 * rational::to_f64(alpha) * low);
    candidates.sort_by(|x, y| bound(&x.0, x.1, x.2).total_cmp(&bound(&y.0, y.1, y.2)));
    candidates.into_iter().find_map(|(alpha, top, low, p)| {
        let gamma = exact_gamma(top, |g| verify(&alpha, g, &p))?;
        let bound_per_disturbance = bound(&alpha, rational::to_f64(&gamma), low);
        Some((
            DissipationSearch {
                alpha,
                gamma,
                bound_per_disturbance,
            },
            p,
        ))
    })
}

/// Evidence for `V~' <= -2 alpha V~ + gamma |d|^2` of a behavior's error system on `env`,
/// with the `(eps, tau)` of its certified rate `alpha_rate`: for each fraction of that rate,
/// the least `gamma` is `lambda_max(P~ Q^-1 P~)` with `Q = -M` (Schur complement of the
/// bounded LMI); the fraction with the smallest ultimate bound per unit disturbance.
pub fn envelope_dissipation(s: &ErrorStructure, env: &Envelope, alpha_rate: &Q, eps: &Q, tau: &Q) -> Option<DissipationSearch> {
    let pt = to_f64_matrix(&rate::augmented_p(s, eps));
    let candidates = DISSIPATION_FRACTIONS.iter().filter_map(|f| {
        let alpha = rational::round(f * rational::to_f64(alpha_rate), 8);
        let q = to_f64_matrix(&rate::robust_matrix(s, env, eps, tau, &alpha)) * faer::Scale(-1.0);
        let (top, low) = least_gamma(&q, &pt)?;
        Some((alpha, top, low, ()))
    });
    best_verified(candidates.collect(), |alpha, g, _| {
        rate::verify_robust_dissipation(s, env, eps, tau, alpha, g).is_ok()
    })
    .map(|(d, ())| d)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(s: &str) -> Q {
        rational::parse(s).unwrap()
    }

    #[test]
    fn lyapunov_solution_is_exact() {
        let a = vec![vec![q("0"), q("1")], vec![q("-1"), q("-5")]];
        let alpha = q("1/5");
        let p = lyapunov_exact(&a, &alpha).unwrap();
        let mut b = a.clone();
        for (i, row) in b.iter_mut().enumerate() {
            row[i] += &alpha;
        }
        let lhs = rational::add_scaled(&rational::mul(&rational::transpose(&b), &p), &rational::mul(&p, &b), &Q::one());
        assert_eq!(lhs, vec![vec![q("-1"), q("0")], vec![q("0"), q("-1")]]);
    }

    #[test]
    fn linear_rates_sit_just_below_the_abscissa() {
        // s^2 + 5 s + 1: abscissa (5 - sqrt 21)/2
        let a = vec![vec![q("0"), q("1")], vec![q("-1"), q("-5")]];
        let r = linear(&a).unwrap();
        let best = (5.0 - 21f64.sqrt()) / 2.0;
        let alpha = rational::to_f64(&r.alpha);
        assert!(alpha < best && alpha > 0.9998 * best, "{alpha} vs {best}");
        // a slow loop (abscissa about 1e-12) still gets a positive certified rate
        let slow = vec![vec![q("0"), q("1")], vec![q("-1e-12"), q("-1")]];
        let r = linear(&slow).unwrap();
        let alpha = rational::to_f64(&r.alpha);
        assert!(alpha > 0.999e-12 && alpha < 1.0000001e-12, "{alpha}");
        let unstable = vec![vec![q("0"), q("1")], vec![q("1"), q("-1")]];
        assert!(linear(&unstable).is_none());
    }
}
