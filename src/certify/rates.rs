//! Finding decay-rate evidence (untrusted: every result goes through the kernel's exact
//! check, [`crate::kernel::rate`]).
//!
//! *A fixed matrix* `x' = A x`: the best quadratic rate is the spectral abscissa
//! `-max Re eig(A)` (closed form, no SDP). cfbs takes `alpha` just below it (0.9999 of it,
//! to 8 significant digits) and solves the Lyapunov equation
//! `(A + alpha I)^T P + P (A + alpha I) = -I` *exactly* in rationals, so that `P` needs no
//! rounding and `-(A^T P + P A + 2 alpha P) = I`.
//!
//! *A behavior's whole error system on an envelope*: for a fixed augmentation (`eps_k`,
//! `tau_k` per loop) the bounded LMI is `M0 + 2 alpha P~ <= 0` (see [`crate::kernel::rate`]),
//! whose largest `alpha` is `-lambda_max(L^-1 M0 L^-T) / 2` with `P~ = L L^T` (a generalized
//! eigenvalue, closed form); cfbs maximizes it by a log-spaced grid of one pair for all
//! loops, then a pattern search of each loop's own pair, in floating point, then rounds
//! `alpha` down and lets the kernel decide.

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
    let x = crate::kernel::rational::solve(m, rhs)?;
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

/// The parts of the bounded LMI that do not change with the augmentation, in floating
/// point.
struct RobustParts {
    /// `A(c)`.
    a: Mat<f64>,
    /// `P`.
    p: Mat<f64>,
    /// Per integral error `k`: `E_k`.
    e: Vec<Mat<f64>>,
    /// `(r_j, S_j)` for each coefficient with a nonzero radius.
    spread: Vec<(f64, Mat<f64>)>,
    /// Per coordinate: the index of its integral error among them, if it is one.
    integral: Vec<Option<usize>>,
}

/// An augmentation in floating point: `log10 eps_k`, then `log10 tau_k`.
type LogAug = Vec<f64>;

impl RobustParts {
    fn new(s: &ErrorStructure, env: &Envelope) -> Self {
        let n = s.p.len();
        let k = rate::integral_coordinates(s).len();
        let zero = rate::Augmentation::uniform(s, &Q::zero(), &Q::one());
        let p = to_f64_matrix(&rate::augmented_p(s, &zero));
        let e = (0..k)
            .map(|i| {
                let mut one = zero.clone();
                one.eps[i] = Q::one();
                to_f64_matrix(&rate::augmented_p(s, &one)) - &p
            })
            .collect();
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
            .map(|((_, sj), (_, r))| (rational::to_f64(r), to_f64_matrix(sj)))
            .collect();
        let integral_at = rate::integral_coordinates(s);
        Self {
            a,
            p,
            e,
            spread,
            integral: (0..n).map(|i| integral_at.iter().position(|&x| x == i)).collect(),
        }
    }

    fn loops(&self) -> usize {
        self.e.len()
    }

    /// `P~` and the bounded LMI's `M` without its `2 alpha P~` term, at `x`.
    fn matrices(&self, x: &[f64]) -> (Mat<f64>, Mat<f64>) {
        let (n, k) = (self.p.nrows(), self.loops());
        let mut pt = self.p.clone();
        for (ek, le) in self.e.iter().zip(&x[..k]) {
            pt = &pt + ek * faer::Scale(libm::pow(10.0, *le));
        }
        let tau: Vec<f64> = x[k..].iter().map(|lt| libm::pow(10.0, *lt)).collect();
        let mut m = self.a.transpose() * &pt + &pt * &self.a;
        let aug = &pt - &self.p;
        for (r, sj) in &self.spread {
            let nj = sj.transpose() * &aug + &aug * sj;
            for a in 0..n {
                m[(a, a)] += r * nj[(a, a)].abs();
                for b in (a + 1)..n {
                    let v = (r * nj[(a, b)]).abs();
                    if v == 0.0 {
                        continue;
                    }
                    let (ta, tb) = match (self.integral[a], self.integral[b]) {
                        (Some(i), None) => (tau[i], 1.0 / tau[i]),
                        (None, Some(i)) => (1.0 / tau[i], tau[i]),
                        _ => (1.0, 1.0),
                    };
                    m[(a, a)] += v * ta;
                    m[(b, b)] += v * tb;
                }
            }
        }
        (pt, m)
    }

    /// The largest `alpha` of the bounded LMI at `x` (floating point), or `None` when `P~`
    /// is not positive definite.
    fn best_alpha(&self, x: &[f64]) -> Option<f64> {
        let (pt, mut m) = self.matrices(x);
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

    /// The least `gamma` on the compensated errors and `gamma_e = rho gamma` on the
    /// integral errors at `x` and `alpha`, with `lambda_min(P~)`: `P~ D P~ <= gamma Q` with
    /// `Q = -(M + 2 alpha P~)` and `D = diag(1, 1/rho)` (Schur complement of the
    /// dissipation LMI).
    fn least_gammas(&self, x: &[f64], alpha: f64, rho: f64) -> Option<(f64, f64)> {
        let (pt, m) = self.matrices(x);
        let q = (&m + &pt * faer::Scale(2.0 * alpha)) * faer::Scale(-1.0);
        let mut pd = pt.clone();
        for j in 0..pd.ncols() {
            if self.integral[j].is_some() {
                for i in 0..pd.nrows() {
                    pd[(i, j)] /= rho.sqrt();
                }
            }
        }
        let top = schur_top(&q, &pd)?;
        let low = lambda_min(&pt).filter(|l| *l > 0.0)?;
        Some((top, low))
    }

    /// A pattern search of `f` from `start`: steps of `step` on each coordinate, halved
    /// when none improves, down to `stop`.
    fn pattern(mut best: (f64, LogAug), step: f64, stop: f64, f: impl Fn(&[f64]) -> f64) -> (f64, LogAug) {
        let mut step = step;
        while step > stop {
            let mut moved = false;
            for d in 0..best.1.len() {
                for s in [step, -step] {
                    let mut y = best.1.clone();
                    y[d] += s;
                    let v = f(&y);
                    if v > best.0 {
                        best = (v, y);
                        moved = true;
                    }
                }
            }
            if !moved {
                step /= 2.0;
            }
        }
        best
    }

    /// The best tied point (the same `eps` and `tau` for every loop) of a log-spaced grid,
    /// `log10 eps` in [-4, 0] and `log10 tau` in [-3, 1].
    fn grid(&self, f: &impl Fn(&[f64]) -> f64) -> (f64, LogAug) {
        let k = self.loops();
        let mut best = (f64::NEG_INFINITY, vec![0.0; 2 * k]);
        for i in 0..=16 {
            for j in 0..=16 {
                let mut x = vec![-4.0 + 0.25 * i as f64; k];
                x.extend(vec![-3.0 + 0.25 * j as f64; k]);
                let v = f(&x);
                if v > best.0 {
                    best = (v, x);
                }
            }
        }
        best
    }
}

/// Exact `eps_k`, `tau_k` from a point of the search (6 significant digits).
fn exact_aug(x: &[f64]) -> rate::Augmentation {
    let k = x.len() / 2;
    let q = |l: &f64| rational::round(libm::pow(10.0, *l), 6);
    rate::Augmentation {
        eps: x[..k].iter().map(q).collect(),
        tau: x[k..].iter().map(q).collect(),
    }
}

/// Evidence for a behavior's whole-system rate on `env`: `alpha` and the augmentation (one
/// `eps_k` and `tau_k` per loop), found by a tied grid, then a pattern search of every loop's
/// own pair; `alpha` rounded down and backed off until the kernel's check passes; `None`
/// when no positive rate was found.
pub fn envelope(s: &ErrorStructure, env: &Envelope) -> Option<(Q, rate::Augmentation)> {
    let parts = RobustParts::new(s, env);
    let f = |x: &[f64]| parts.best_alpha(x).unwrap_or(f64::NEG_INFINITY);
    let start = parts.grid(&f);
    let (a, x) = RobustParts::pattern(start, 0.25, 1e-3, f);
    if !(a.is_finite() && a > 0.0) {
        return None;
    }
    let aug = exact_aug(&x);
    let mut fraction = 0.999;
    for _ in 0..20 {
        let alpha = rational::round(fraction * a, 8);
        if alpha.is_positive() && rate::verify_robust(s, env, &aug, &alpha).is_ok() {
            return Some((alpha, aug));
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
    let top = schur_top(q, p)?;
    let low = lambda_min(p)?;
    (low > 0.0).then_some((top, low))
}

/// The smallest eigenvalue of the symmetric `p`.
fn lambda_min(p: &Mat<f64>) -> Option<f64> {
    Some(
        p.self_adjoint_eigenvalues(Side::Lower)
            .ok()?
            .into_iter()
            .fold(f64::INFINITY, f64::min),
    )
}

/// `lambda_max(X^T X)` for `X = L^-1 B`, `Q = L L^T`: the least `gamma` with
/// `B B^T <= gamma Q`.
fn schur_top(q: &Mat<f64>, b: &Mat<f64>) -> Option<f64> {
    let llt = q.llt(Side::Lower).ok()?;
    let mut x = b.to_owned();
    solve_lower_triangular_in_place(llt.L(), x.as_mut(), Par::Seq);
    let g = x.transpose() * &x;
    let g = (&g + g.transpose()) * faer::Scale(0.5);
    let top = g
        .self_adjoint_eigenvalues(Side::Lower)
        .ok()?
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
    top.is_finite().then_some(top)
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

/// Evidence for a dissipation inequality on an envelope, before the kernel's check.
#[derive(Clone, Debug)]
pub struct EnvelopeDissipationSearch {
    /// The rate, exact.
    pub alpha: Q,
    /// `eps_k`, `tau_k`.
    pub aug: rate::Augmentation,
    /// The gain on `|d_nu|^2`, exact.
    pub gamma: Q,
    /// The gain on `|d_e|^2`, exact.
    pub gamma_e: Q,
    /// `gamma / (2 alpha lambda_min(P~))`, the figure the search minimizes.
    pub bound_per_disturbance: f64,
}

/// How many fractions of the rate, the best at the rate's own augmentation, have their
/// augmentation searched for the dissipation inequality.
const SEARCHED_FRACTIONS: usize = 2;

/// `gamma_e / gamma`: the integral errors' disturbance is weighed this many times the
/// compensated errors' (it is 0 but for measurement and navigation error, which an
/// integrator integrates; a larger ratio brings `gamma` closer to its value with no `d_e`;
/// 64 gave the narrowest bounds of 4, 16, 64 and 1024 on the shipped disturbed scenarios).
pub const INTEGRAL_GAIN_RATIO: f64 = 64.0;

/// Evidence for `V~' <= -2 alpha V~ + gamma |d_nu|^2 + gamma_e |d_e|^2` of a behavior's error
/// system on `env` (`gamma_e = ` [`INTEGRAL_GAIN_RATIO`] `gamma`): for each fraction of the
/// certified rate `alpha_rate` at the rate's own augmentation `rate_aug`, then for the
/// `SEARCHED_FRACTIONS` best a pattern search of the augmentation for the smallest ultimate bound per unit disturbance
/// `gamma / (2 alpha lambda_min(P~))`, the least `gamma` from the Schur complement of the
/// bounded LMI; the best fraction whose rounded-up gains the kernel accepts.
pub fn envelope_dissipation(
    s: &ErrorStructure,
    env: &Envelope,
    alpha_rate: &Q,
    rate_aug: &rate::Augmentation,
) -> Option<EnvelopeDissipationSearch> {
    let parts = RobustParts::new(s, env);
    let log = |v: &[Q]| v.iter().map(|x| libm::log10(rational::to_f64(x))).collect::<Vec<f64>>();
    let mut from = log(&rate_aug.eps);
    from.extend(log(&rate_aug.tau));
    let rho = INTEGRAL_GAIN_RATIO;
    let parts = &parts;
    let merit_at = |a: f64| {
        move |x: &[f64]| match parts.least_gammas(x, a, rho) {
            Some((g, low)) => -g / (2.0 * a * low),
            None => f64::NEG_INFINITY,
        }
    };
    // every fraction at the rate's augmentation, then the best few searched further
    let mut screened: Vec<(f64, Q)> = DISSIPATION_FRACTIONS
        .iter()
        .map(|f| {
            let alpha = rational::round(f * rational::to_f64(alpha_rate), 8);
            (merit_at(rational::to_f64(&alpha))(&from), alpha)
        })
        .collect();
    screened.sort_by(|x, y| y.0.total_cmp(&x.0));
    let mut candidates: Vec<(f64, Q, LogAug)> = screened
        .into_iter()
        .take(SEARCHED_FRACTIONS)
        .filter_map(|(m0, alpha)| {
            let merit = merit_at(rational::to_f64(&alpha));
            let (m, x) = RobustParts::pattern((m0, from.clone()), 0.5, 0.02, merit);
            m.is_finite().then_some((-m, alpha, x))
        })
        .collect();
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0));
    candidates.into_iter().find_map(|(_, alpha, x)| {
        let aug = exact_aug(&x);
        let a = rational::to_f64(&alpha);
        let (g, low) = parts.least_gammas(&x, a, rho)?;
        let gamma = exact_gamma(g, |g| {
            rate::verify_robust_dissipation(s, env, &aug, &alpha, g, &(g * rational::from_f64(rho))).is_ok()
        })?;
        let gamma_e = &gamma * rational::from_f64(rho);
        let bound_per_disturbance = rational::to_f64(&gamma) / (2.0 * a * low);
        Some(EnvelopeDissipationSearch {
            alpha,
            aug,
            gamma,
            gamma_e,
            bound_per_disturbance,
        })
    })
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
