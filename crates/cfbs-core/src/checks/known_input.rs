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
//! `E' = -alpha E + ||eta||_P~` (bounded from `eta`'s entries, [`Weight`]), `eta` per
//! coordinate the largest second difference of
//! the input at the step's rows and their neighbours (how far it can be from its chord),
//! and the RK4 remainder: a look-ahead of the same kind as the ISS bound's step integral. `E` decays at the certified rate because
//! `A^T P~ + P~ A <= -2 alpha P~` on the envelope (the dissipation inequality at `d = 0`).

use cfbs_kernel::rational::to_f64;
use cfbs_kernel::structure::ErrorStructure;

/// `A(sigma) = -K + S_0 + sum_j sigma_j S_j` in floating point, over the entries that any
/// of its terms fills (the matrices are sparse).
pub(crate) struct ErrorField {
    n: usize,
    /// `(row, column)` of each entry that may be nonzero, by rows.
    pattern: Vec<(usize, usize)>,
    /// Where each row's entries start in `pattern` (and one past the last row's).
    row_start: Vec<usize>,
    /// The column of each entry.
    cols: Vec<usize>,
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
        let row_start = (0..=n).map(|i| pattern.iter().filter(|&&(r, _)| r < i).count()).collect();
        let cols = pattern.iter().map(|&(_, j)| j).collect();
        ErrorField {
            n,
            pattern,
            row_start,
            cols,
            base,
            terms,
        }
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
        for (o, w) in out.iter_mut().zip(self.row_start.windows(2)) {
            *o = a[w[0]..w[1]].iter().zip(&self.cols[w[0]..w[1]]).map(|(v, &j)| v * x[j]).sum();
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

/// `P~` as the integration's bounds read it, for a vector known entry by entry (`|x_i| <=
/// e_i`): `x^T P~ x <= |x|^T |P~| |x| <= sum_i r_i e_i^2` with `r_i` the row sums of `|P~|`
/// (`2 |x_i x_j| <= x_i^2 + x_j^2`), and `x^T P~ x <= lambda_max |e|^2`; the smaller.
pub(crate) struct Weight {
    row_sums: Vec<f64>,
    sqrt_max_eigenvalue: f64,
}

impl Weight {
    pub(crate) fn new(p: &[Vec<f64>], max_eigenvalue: f64) -> Self {
        Weight {
            row_sums: p.iter().map(|row| row.iter().map(|x| x.abs()).sum()).collect(),
            sqrt_max_eigenvalue: libm::sqrt(max_eigenvalue.max(0.0)),
        }
    }

    /// A bound on `||x||_P~` for `|x_i| <= e_i`.
    fn of(&self, e: &[f64]) -> f64 {
        let rows = libm::sqrt(self.row_sums.iter().zip(e).map(|(r, x)| r * x * x).sum());
        rows.min(self.sqrt_max_eigenvalue * norm(e.iter().copied()))
    }
}

/// The response at the rows `t` of an activation to the input `d` (`n` per row; none: no
/// input) under the coefficients `sigma` (`m` per row), from `start` at the first row (none:
/// zero), with `alpha` the certified rate and `p` the weight of `P~`, over
/// the first `rows` rows (zero after). From zero it is integrated from [`MARGIN`] rows
/// before the first row with an input (it is zero before).
#[allow(clippy::too_many_arguments)]
pub(crate) fn respond(
    field: &ErrorField,
    t: &[f64],
    sigma: &[f64],
    m: usize,
    d: Option<&[f64]>,
    start: Option<&[f64]>,
    alpha: f64,
    p: &Weight,
    rows: usize,
) -> Response {
    let n = field.n;
    let zeros;
    let d = match d {
        Some(d) => d,
        None => {
            zeros = vec![0.0; rows * n];
            &zeros[..]
        }
    };
    let mut out = Response {
        zeta: vec![0.0; rows * n],
        slack: vec![0.0; rows],
    };
    let first = match start {
        Some(z0) => {
            out.zeta[..n].copy_from_slice(z0);
            Some(0)
        }
        None => (0..rows)
            .find(|&r| d[r * n..(r + 1) * n].iter().any(|&x| x != 0.0))
            .map(|r| r.saturating_sub(MARGIN)),
    };
    if let Some(first) = first {
        stretch(field, t, sigma, m, d, alpha, p, first, rows, &mut out);
    }
    out
}

/// [`respond`] over the rows `[start, end)`, from `zeta` as it is at `start` and `E = 0`.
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
    let (mut a0, mut a1, mut a_mid) = (Vec::new(), Vec::new(), vec![0.0; field.base.len()]);
    let (mut z0, mut x) = (vec![0.0; n], vec![0.0; n]);
    let (mut y0, mut y1, mut yp, mut stage) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut k = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    // how far the input bends at each row, per coordinate:
    // |d_{r+1} - 2 d_r + d_{r-1}| + |(A_{r+1} - 2 A_r + A_{r-1}) zeta_r|
    let mut bend = vec![0.0; (end - start) * n];
    // RK4's own remainder on each step, per unit of time
    let mut remainder = vec![0.0; end - start];
    let sqrt_p = p.sqrt_max_eigenvalue;
    field.at(&sigma[start * m..(start + 1) * m], &mut a0);
    // |A_r|, and the step and e^(h |A|) last computed (mostly the same step again)
    let mut norm_a0 = norm(a0.iter().copied());
    let mut exp_cache = (f64::NAN, f64::NAN);
    for r in start..end.saturating_sub(1) {
        let h = t[r + 1] - t[r];
        field.at(&sigma[(r + 1) * m..(r + 2) * m], &mut a1);
        let (d0, d1) = (&d[r * n..(r + 1) * n], &d[(r + 1) * n..(r + 2) * n]);
        z0.copy_from_slice(&out.zeta[r * n..(r + 1) * n]);
        // the step in `q` RK4 substeps of `h|A|/q <= SUBSTEP`
        let norm_a1 = norm(a1.iter().copied());
        let norm_a = norm_a0.max(norm_a1);
        norm_a0 = norm_a1;
        let q = ((h * norm_a / SUBSTEP).ceil() as usize).clamp(1, MAX_SUBSTEPS);
        let hs = h / q as f64;
        // the stages' right-hand side at `theta` of the step: `A_theta x + d_theta`, both
        // linear between the rows (so `A_theta x = (1 - theta) A_r x + theta A_(r+1) x`)
        for ((m, a), b) in a_mid.iter_mut().zip(&a0).zip(&a1) {
            *m = 0.5 * (a + b);
        }
        x.copy_from_slice(&z0);
        for j in 0..q {
            let (th0, th1) = (j as f64 / q as f64, (j + 1) as f64 / q as f64);
            let thh = 0.5 * (th0 + th1);
            let stage_matrix = |theta: f64| -> &[f64] {
                if theta == 0.0 {
                    &a0
                } else if theta == 1.0 {
                    &a1
                } else if theta == 0.5 {
                    &a_mid
                } else {
                    &[]
                }
            };
            let mut g = |theta: f64, x: &[f64], out: &mut [f64]| {
                match stage_matrix(theta) {
                    m if !m.is_empty() => field.apply(m, x, out),
                    _ => {
                        field.apply(&a0, x, &mut y0);
                        field.apply(&a1, x, &mut y1);
                        for i in 0..n {
                            out[i] = (1.0 - theta) * y0[i] + theta * y1[i];
                        }
                    }
                }
                for i in 0..n {
                    out[i] += (1.0 - theta) * d0[i] + theta * d1[i];
                }
            };
            g(th0, &x, &mut k[0]);
            for i in 0..n {
                stage[i] = x[i] + 0.5 * hs * k[0][i];
            }
            g(thh, &stage, &mut k[1]);
            for i in 0..n {
                stage[i] = x[i] + 0.5 * hs * k[1][i];
            }
            g(thh, &stage, &mut k[2]);
            for i in 0..n {
                stage[i] = x[i] + hs * k[2][i];
            }
            g(th1, &stage, &mut k[3]);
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
        if exp_cache.0 != z {
            exp_cache = (z, libm::exp(z));
        }
        let e = exp_cache.1;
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
            let lead = p.of(&y1);
            let tail = e * (z.powi(6) * x0 / 720.0 + hs * z.powi(5) * dd / 720.0 + hs * hs * z.powi(4) * slope / 720.0);
            (lead + sqrt_p * tail) / hs
        } else {
            sqrt_p * e * (z.powi(5) * x0 + hs * z.powi(4) * dd + hs * hs * z.powi(3) * slope) / 120.0 / hs
        };
        std::mem::swap(&mut a0, &mut a1);
    }
    let mut eta = vec![0.0; n];
    let mut decay_cache = (f64::NAN, f64::NAN);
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
        if decay_cache.0 != h {
            decay_cache = (h, libm::exp(-alpha * h));
        }
        let decay = decay_cache.1;
        let gain = if alpha > 0.0 { (1.0 - decay) / alpha } else { h };
        out.slack[r + 1] = out.slack[r] * decay + gain * (p.of(&eta) + remainder[r - start]);
    }
}

#[cfg(test)]
mod tests {
    use super::{respond, ErrorField, Weight};

    fn one() -> Weight {
        Weight::new(&[vec![1.0]], 1.0)
    }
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

    #[test]
    fn the_response_to_a_step_is_the_exact_one_within_its_slack() {
        // zeta' = (-2 + s) zeta + 1 with s = 0.5: zeta = (1 - e^(-1.5 t)) / 1.5
        let f = scalar(2);
        let t: Vec<f64> = (0..=200).map(|i| 0.01 * i as f64).collect();
        let sigma = vec![0.5; t.len()];
        let d = vec![1.0; t.len()];
        let r = respond(&f, &t, &sigma, 1, Some(&d), None, 1.0, &one(), t.len());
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
    fn the_response_from_a_start_is_the_free_one() {
        // zeta' = (-2 + s(t)) zeta with s = 0.5 t / 2 on [0, 2], from 1:
        // zeta = exp(-2 t + t^2 / 8)
        let f = scalar(2);
        let t: Vec<f64> = (0..=200).map(|i| 0.01 * i as f64).collect();
        let sigma: Vec<f64> = t.iter().map(|t| 0.25 * t).collect();
        let d = vec![0.0; t.len()];
        let r = respond(&f, &t, &sigma, 1, Some(&d), Some(&[1.0]), 1.0, &one(), t.len());
        for (i, ti) in t.iter().enumerate() {
            let exact = libm::exp(-2.0 * ti + ti * ti / 8.0);
            assert!(
                (r.zeta[i] - exact).abs() <= r.slack[i] + 1e-15,
                "row {i}: {} vs {exact}, slack {}",
                r.zeta[i],
                r.slack[i]
            );
        }
        assert!(r.slack[200] < 1e-6 && r.slack[200] > 0.0, "{}", r.slack[200]);
        // without a start nothing is carried
        let r = respond(&f, &t, &sigma, 1, Some(&d), None, 1.0, &one(), t.len());
        assert!(r.zeta.iter().chain(&r.slack).all(|&x| x == 0.0));
    }

    #[test]
    fn a_jump_in_the_input_widens_the_slack_by_its_size() {
        let f = scalar(2);
        let t: Vec<f64> = (0..=100).map(|i| 0.01 * i as f64).collect();
        let sigma = vec![0.0; t.len()];
        let d: Vec<f64> = (0..t.len()).map(|i| if i >= 50 { 3.0 } else { 0.0 }).collect();
        let r = respond(&f, &t, &sigma, 1, Some(&d), None, 2.0, &one(), t.len());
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
