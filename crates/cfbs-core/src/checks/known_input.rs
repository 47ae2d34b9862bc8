//! A departure the run knows exactly, carried through the certified error dynamics as an
//! input instead of admitted as a disturbance: the saturation defect
//! `d_sat = J_nu (F - F_unlimited)` (the thrust requested minus the thrust delivered,
//! mapped into the compensated errors), whose response
//! `zeta' = A(sigma(t)) zeta + d_sat(t)`, `zeta(t0) = 0`, is integrated along the rows.
//! Then `w = nu - zeta` obeys `w' = A(sigma) w + d_rest` with the rest of the
//! disturbance, to which the dissipation inequality applies; this is the command-filter
//! compensation of CFBS (the `xi` of a magnitude-limited command) applied to the
//! actuators' limits, by the checker (docs/CHECKS.md, "The saturation defect").
//!
//! The integration is RK4 with `A` and `d_sat` linear between rows. What it cannot know
//! (the defect between two rows, where a thruster may start to saturate) is bounded in
//! `P~`'s norm: `||zeta_exact - zeta||_P~ <= E`, with
//! `E' = -alpha E + ||eta||_P~`, `eta` per coordinate the largest second difference of
//! the input at the step's rows and their neighbours (how far it can be from its chord),
//! and the RK4 remainder: a look-ahead of the same kind as the ISS bound's step integral. `E` decays at the certified rate because
//! `A^T P~ + P~ A <= -2 alpha P~` on the envelope (the dissipation inequality at `d = 0`).

use cfbs_kernel::rational::to_f64;
use cfbs_kernel::structure::ErrorStructure;

/// `A(sigma) = -K + S_0 + sum_j sigma_j S_j` in floating point, over the entries that any
/// of its terms fills (the matrices are sparse).
pub(crate) struct ErrorField {
    n: usize,
    /// `(row, column)` of each entry that may be nonzero.
    pattern: Vec<(usize, usize)>,
    /// `-K + S_0` at those entries.
    base: Vec<f64>,
    /// `S_j` as `(entry, value)`.
    terms: Vec<Vec<(usize, f64)>>,
}

impl ErrorField {
    pub(crate) fn new(s: &ErrorStructure) -> Self {
        let n = s.p.len();
        let mut dense: Vec<f64> = s.constant.iter().flat_map(|row| row.iter().map(to_f64)).collect();
        for (i, k) in s.k.iter().enumerate() {
            dense[i * n + i] -= to_f64(k);
        }
        let sigma: Vec<Vec<f64>> = s
            .sigma
            .iter()
            .map(|(_, m)| m.iter().flat_map(|row| row.iter().map(to_f64)).collect())
            .collect();
        let pattern: Vec<(usize, usize)> = (0..n * n)
            .filter(|&e| dense[e] != 0.0 || sigma.iter().any(|m| m[e] != 0.0))
            .map(|e| (e / n, e % n))
            .collect();
        let index = |e: usize| pattern.iter().position(|&(i, j)| i * n + j == e);
        let base = pattern.iter().map(|&(i, j)| dense[i * n + j]).collect();
        let terms = sigma
            .iter()
            .map(|m| {
                (0..n * n)
                    .filter(|&e| m[e] != 0.0)
                    .filter_map(|e| index(e).map(|k| (k, m[e])))
                    .collect()
            })
            .collect();
        ErrorField { n, pattern, base, terms }
    }

    /// `A(sigma)` at the entries of the pattern, into `out`.
    fn at(&self, sigma: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.extend_from_slice(&self.base);
        for (term, s) in self.terms.iter().zip(sigma) {
            for &(k, x) in term {
                out[k] += s * x;
            }
        }
    }

    /// `out = A x` for `A` at the entries of the pattern (from [`ErrorField::at`]).
    fn apply(&self, a: &[f64], x: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (&(i, j), v) in self.pattern.iter().zip(a) {
            out[i] += v * x[j];
        }
    }

    /// `out = (A(s1) - 2 A(s0) + A(sp)) x`: the constant part cancels.
    fn second_difference(&self, sp: &[f64], s0: &[f64], s1: &[f64], x: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (j, term) in self.terms.iter().enumerate() {
            let c = s1[j] - 2.0 * s0[j] + sp[j];
            if c != 0.0 {
                for &(k, a) in term {
                    let (row, col) = self.pattern[k];
                    out[row] += c * a * x[col];
                }
            }
        }
    }
}

/// The Euclidean norm of the entries (of a matrix: the Frobenius norm, at least the
/// spectral norm).
fn norm(x: impl Iterator<Item = f64>) -> f64 {
    libm::sqrt(x.map(|v| v * v).sum())
}

/// The largest `h |A|` of an RK4 substep.
const SUBSTEP: f64 = 0.5;

/// The most substeps a step between two rows is cut into.
const MAX_SUBSTEPS: usize = 8;

/// Rows before the first row with an input from which the response is integrated (it is 0
/// before): the slack's look-ahead reaches two rows back, and one more keeps a kink inside.
const MARGIN: usize = 3;

/// The response to the known input along one activation, row by row.
pub(crate) struct Response {
    /// `zeta` at each row (`n` per row).
    pub zeta: Vec<f64>,
    /// `E` at each row: the bound on `zeta`'s integration error in `P~`'s norm.
    pub slack: Vec<f64>,
}

/// `P~` as the integration's error bound reads it: the entries' magnitudes (`x^T P~ x <=
/// |x|^T |P~| |x|`, which bounds a vector known only entry by entry) and the largest
/// eigenvalue (for a vector known by its length).
pub(crate) struct Weight {
    pub abs: Vec<Vec<f64>>,
    pub max_eigenvalue: f64,
}

impl Weight {
    fn of_entries(&self, x: &[f64]) -> f64 {
        let q: f64 = self
            .abs
            .iter()
            .zip(x)
            .map(|(row, xi)| xi * row.iter().zip(x).map(|(p, xj)| p * xj).sum::<f64>())
            .sum();
        libm::sqrt(q.max(0.0))
    }
}

/// The response at the rows `t` of an activation to the input `d` (`n` per row) under the
/// coefficients `sigma` (`m` per row), with `alpha` the certified rate and `p` the weight
/// of `P~`: integrated from [`MARGIN`] rows before the first row with an input.
pub(crate) fn respond(field: &ErrorField, t: &[f64], sigma: &[f64], m: usize, d: &[f64], alpha: f64, p: &Weight) -> Response {
    let n = field.n;
    let rows = t.len();
    let mut out = Response {
        zeta: vec![0.0; rows * n],
        slack: vec![0.0; rows],
    };
    if let Some(first) = (0..rows).find(|&r| d[r * n..(r + 1) * n].iter().any(|&x| x != 0.0)) {
        stretch(field, t, sigma, m, d, alpha, p, first.saturating_sub(MARGIN), rows, &mut out);
    }
    out
}

/// [`respond`] over the rows `[start, end)`, from `zeta = 0` and `E = 0` at `start`.
#[allow(clippy::too_many_arguments)]
fn stretch(
    field: &ErrorField,
    t: &[f64],
    sigma: &[f64],
    m: usize,
    d: &[f64],
    alpha: f64,
    p: &Weight,
    start: usize,
    end: usize,
    out: &mut Response,
) {
    let n = field.n;
    let (mut a0, mut a1) = (Vec::new(), Vec::new());
    let (mut y0, mut y1, mut yp, mut stage) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut k = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    // how far the input bends at each row, per coordinate:
    // |d_{r+1} - 2 d_r + d_{r-1}| + |(A_{r+1} - 2 A_r + A_{r-1}) zeta_r|
    let mut bend = vec![0.0; (end - start) * n];
    // RK4's own remainder on each step, per unit of time
    let mut remainder = vec![0.0; end - start];
    let sqrt_p = libm::sqrt(p.max_eigenvalue.max(0.0));
    field.at(&sigma[start * m..(start + 1) * m], &mut a0);
    for r in start..end.saturating_sub(1) {
        let h = t[r + 1] - t[r];
        field.at(&sigma[(r + 1) * m..(r + 2) * m], &mut a1);
        let (d0, d1) = (&d[r * n..(r + 1) * n], &d[(r + 1) * n..(r + 2) * n]);
        let z0: Vec<f64> = out.zeta[r * n..(r + 1) * n].to_vec();
        // the step in `q` RK4 substeps of `h|A|/q <= SUBSTEP`
        let norm_a = norm(a0.iter().copied()).max(norm(a1.iter().copied()));
        let q = ((h * norm_a / SUBSTEP).ceil() as usize).clamp(1, MAX_SUBSTEPS);
        let hs = h / q as f64;
        // g(theta, x) = (1 - theta) (A_r x + d_r) + theta (A_{r+1} x + d_{r+1})
        let g = |theta: f64, x: &[f64], out: &mut [f64], y0: &mut [f64], y1: &mut [f64]| {
            if theta != 1.0 {
                field.apply(&a0, x, y0);
            }
            if theta != 0.0 {
                field.apply(&a1, x, y1);
            }
            for i in 0..n {
                let (lo, hi) = (
                    if theta != 1.0 { y0[i] + d0[i] } else { 0.0 },
                    if theta != 0.0 { y1[i] + d1[i] } else { 0.0 },
                );
                out[i] = (1.0 - theta) * lo + theta * hi;
            }
        };
        let mut x = z0.clone();
        for j in 0..q {
            let (th0, thh, th1) = (j as f64 / q as f64, (j as f64 + 0.5) / q as f64, (j + 1) as f64 / q as f64);
            g(th0, &x, &mut k[0], &mut y0, &mut y1);
            for i in 0..n {
                stage[i] = x[i] + 0.5 * hs * k[0][i];
            }
            g(thh, &stage, &mut k[1], &mut y0, &mut y1);
            for i in 0..n {
                stage[i] = x[i] + 0.5 * hs * k[1][i];
            }
            g(thh, &stage, &mut k[2], &mut y0, &mut y1);
            for i in 0..n {
                stage[i] = x[i] + hs * k[2][i];
            }
            g(th1, &stage, &mut k[3], &mut y0, &mut y1);
            for i in 0..n {
                x[i] += hs / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
            }
        }
        out.zeta[(r + 1) * n..(r + 2) * n].copy_from_slice(&x);
        if r > start {
            // (A_{r+1} - 2 A_r + A_{r-1}) zeta_r = sum_j (second difference of sigma_j) S_j zeta_r
            let (sp, s0, s1) = (
                &sigma[(r - 1) * m..r * m],
                &sigma[r * m..(r + 1) * m],
                &sigma[(r + 1) * m..(r + 2) * m],
            );
            field.second_difference(sp, s0, s1, &z0, &mut yp);
            let dp = &d[(r - 1) * n..r * n];
            for i in 0..n {
                bend[(r - start) * n + i] = (d1[i] - 2.0 * d0[i] + dp[i]).abs() + yp[i].abs();
            }
        }
        // what RK4 leaves of each substep's exact solution for a constant `A` (`Z = h_s A`,
        // `R`, `Q`, `Q_2` RK4's polynomials, the exponential's series cut after the fourth
        // power): on the state `e^Z - R(Z) = sum_(j >= 5) Z^j / j!`, on a constant input
        // `h (phi_1(Z) - Q(Z)) = h sum_(j >= 4) Z^j / (j + 1)!`, on the input's slope
        // `h^2 sum_(j >= 3) Z^j / (j + 2)!`; per unit of time, in `P~`'s norm. With one
        // substep the leading terms are evaluated and the rest bounded by `|Z|`; with more,
        // all of it is bounded by `|Z|`. A varying `A` is the bend's.
        let z = hs * norm_a;
        let x0 = norm(z0.iter().copied()).max(norm(x.iter().copied()));
        let dd = norm(d0.iter().copied()).max(norm(d1.iter().copied()));
        let slope = norm(d1.iter().zip(d0).map(|(a, b)| a - b)) / h;
        let e = libm::exp(z);
        remainder[r - start] = if q == 1 {
            // (Z^5 zeta + h Z^4 d + h^2 Z^3 d') / 120 by Horner, then the tails from the sixth,
            // fifth and fourth powers on
            let hz = |x: &[f64], y: &mut [f64]| {
                field.apply(&a0, x, y);
                y.iter_mut().for_each(|v| *v *= hs);
            };
            hz(&z0, &mut y0);
            for i in 0..n {
                y0[i] += hs * d0[i];
            }
            hz(&y0, &mut y1);
            for i in 0..n {
                y1[i] += hs * (d1[i] - d0[i]);
            }
            for _ in 0..3 {
                hz(&y1, &mut y0);
                std::mem::swap(&mut y0, &mut y1);
            }
            y1.iter_mut().for_each(|v| *v = v.abs() / 120.0);
            let tail = e * (z.powi(6) * x0 / 720.0 + hs * z.powi(5) * dd / 720.0 + hs * hs * z.powi(4) * slope / 720.0);
            (p.of_entries(&y1) + sqrt_p * tail) / hs
        } else {
            sqrt_p * e * (z.powi(5) * x0 + hs * z.powi(4) * dd + hs * hs * z.powi(3) * slope) / 120.0 / hs
        };
        std::mem::swap(&mut a0, &mut a1);
    }
    let mut eta = vec![0.0; n];
    for r in start..end.saturating_sub(1) {
        let h = t[r + 1] - t[r];
        // the input's distance from its chord over the step: at most h^2/8 |d''| where it is
        // smooth, a quarter of the change of slope times h at a kink; the second
        // differences at the step's rows and their neighbours are each about h^2 |d''| or
        // that change of slope times h
        let window = r.saturating_sub(1).max(start)..(r + 3).min(end);
        for (i, e) in eta.iter_mut().enumerate() {
            *e = window.clone().map(|j| bend[(j - start) * n + i]).fold(0.0f64, f64::max);
        }
        let decay = libm::exp(-alpha * h);
        let gain = if alpha > 0.0 { (1.0 - decay) / alpha } else { h };
        out.slack[r + 1] = out.slack[r] * decay + gain * (p.of_entries(&eta) + remainder[r - start]);
    }
}

#[cfg(test)]
mod tests {
    use super::{respond, ErrorField, Weight};
    use cfbs_kernel::rational::Q;
    use cfbs_kernel::structure::ErrorStructure;

    fn scalar(k: i64) -> ErrorField {
        ErrorField::new(&ErrorStructure {
            names: vec!["x".into()],
            p: vec![Q::from_integer(1.into())],
            k: vec![Q::from_integer(k.into())],
            constant: vec![vec![Q::from_integer(0.into())]],
            sigma: vec![("s".into(), vec![vec![Q::from_integer(1.into())]])],
        })
    }

    fn one() -> Weight {
        Weight {
            abs: vec![vec![1.0]],
            max_eigenvalue: 1.0,
        }
    }

    #[test]
    fn the_response_to_a_step_is_the_exact_one_within_its_slack() {
        // zeta' = (-2 + s) zeta + 1 with s = 0.5: zeta = (1 - e^(-1.5 t)) / 1.5
        let f = scalar(2);
        let t: Vec<f64> = (0..=200).map(|i| 0.01 * i as f64).collect();
        let sigma = vec![0.5; t.len()];
        let d = vec![1.0; t.len()];
        let r = respond(&f, &t, &sigma, 1, &d, 1.0, &one());
        for (i, ti) in t.iter().enumerate() {
            let exact = (1.0 - libm::exp(-1.5 * ti)) / 1.5;
            assert!(
                (r.zeta[i] - exact).abs() <= r.slack[i] + 1e-15,
                "row {i}: {} vs {exact}, slack {}",
                r.zeta[i],
                r.slack[i]
            );
        }
        assert!(
            r.slack[200] < 1e-8,
            "a constant input leaves only the method's remainder: {}",
            r.slack[200]
        );
    }

    #[test]
    fn a_jump_in_the_input_widens_the_slack_by_its_size() {
        let f = scalar(2);
        let t: Vec<f64> = (0..=100).map(|i| 0.01 * i as f64).collect();
        let sigma = vec![0.0; t.len()];
        let d: Vec<f64> = (0..t.len()).map(|i| if i >= 50 { 3.0 } else { 0.0 }).collect();
        let r = respond(&f, &t, &sigma, 1, &d, 2.0, &one());
        // the jump happens somewhere in the step before row 50; the exact response to a jump
        // at either end of that step is within the slack of the computed one
        for jump in [0.49, 0.50] {
            for (i, ti) in t.iter().enumerate().skip(51) {
                let exact = 3.0 * (1.0 - libm::exp(-2.0 * (ti - jump))) / 2.0;
                assert!(
                    (r.zeta[i] - exact).abs() <= r.slack[i],
                    "row {i}, jump at {jump}: {} vs {exact}, slack {}",
                    r.zeta[i],
                    r.slack[i]
                );
            }
        }
    }
}
