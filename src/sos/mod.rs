//! Sum-of-squares Lyapunov search for polynomial systems `x' = f(x)` (`cfbs sos`).
//!
//! Searches `V` (monomials of degree 2 to `degree`) with `V - eps |x|^2` SOS and `-V'` SOS
//! (or, when `strict`, `-V' - eps |x|^2` SOS), each as a Gram matrix, by one SDP (clarabel).
//! Then the answer is made exact: `V`'s coefficients are rounded to rationals, each Gram
//! matrix is rounded and projected onto the affine space of Gram matrices of its exact
//! polynomial (Peyrl and Parrilo 2008: for a monomial basis that projection adds to every
//! entry of monomial `a` the same share of the coefficient's mismatch), and checked
//! positive semidefinite by exact LDL^T. Gram basis monomials whose diagonal the solver
//! drives to 0 are dropped and the SDP solved again (a simple facial reduction), so that
//! the rounded matrix lies inside the cone.

// Matrix code indexes rows and columns together; index loops read better here.
#![allow(clippy::needless_range_loop)]

use crate::kernel::rational::{self as exact, definiteness, Definiteness, QMatrix, Q};
use crate::kernel::NotShown;
use crate::poly::Poly;
use crate::scenario::FieldError;
use crate::sdp::{MatExpr, Sdp};
use num_traits::{One, Zero};
use serde::Deserialize;
use std::collections::BTreeMap;

/// An exact polynomial: exponents -> coefficient.
type P = BTreeMap<Vec<u32>, Q>;

/// A `cfbs sos` problem file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Problem {
    /// Variable names.
    pub variables: Vec<String>,
    /// `f_i(x)`, one polynomial string per variable.
    pub field: Vec<String>,
    /// Degree of `V` (even, >= 2).
    pub degree: u32,
    /// `eps` (default 1/1000).
    #[serde(default)]
    pub epsilon: Option<f64>,
    /// Also require `-V' - eps |x|^2` SOS (asymptotic stability), not only `-V'` SOS.
    #[serde(default)]
    pub strict: bool,
}

/// What the search established.
#[derive(Clone, Debug)]
pub struct SosResult {
    /// Proved exactly.
    pub proved: bool,
    /// `V` with exact coefficients (when a candidate was found).
    pub v: Option<Poly>,
    /// What happened, in words.
    pub detail: String,
    /// What the proof shows about the origin (empty when nothing was proved): with `-V'`
    /// SOS only, Lyapunov stability (a center passes); with `-V' - eps |x|^2` SOS, global
    /// asymptotic stability with the decay it certifies.
    pub conclusion: String,
    /// Gram matrix sizes (V, -V').
    pub gram_sizes: (usize, usize),
    /// SDP solves.
    pub solves: usize,
}

impl SosResult {
    /// The result as `cfbs sos --json` writes it, for the problem named `problem`.
    pub fn to_json(&self, problem: &str) -> serde_json::Value {
        serde_json::json!({
            "problem": problem,
            "proved": self.proved,
            "v": self.v.as_ref().map(|v| v.to_string()),
            "detail": self.detail,
            "conclusion": if self.proved { Some(&self.conclusion) } else { None },
            "sdp_solves": self.solves,
            "gram_sizes": [self.gram_sizes.0, self.gram_sizes.1],
        })
    }
}

fn monomials(n: usize, lo: u32, hi: u32) -> Vec<Vec<u32>> {
    let mut out = Vec::new();
    fn rec(n: usize, i: usize, left: u32, cur: &mut Vec<u32>, out: &mut Vec<Vec<u32>>) {
        if i == n - 1 {
            cur.push(left);
            out.push(cur.clone());
            cur.pop();
            return;
        }
        for k in (0..=left).rev() {
            cur.push(k);
            rec(n, i + 1, left - k, cur, out);
            cur.pop();
        }
    }
    for d in lo..=hi {
        rec(n, 0, d, &mut Vec::new(), &mut out);
    }
    out
}

fn add_mono(a: &[u32], b: &[u32]) -> Vec<u32> {
    a.iter().zip(b).map(|(x, y)| x + y).collect()
}

fn mul(a: &P, b: &P) -> P {
    let mut out = P::new();
    for (ea, ca) in a {
        for (eb, cb) in b {
            *out.entry(add_mono(ea, eb)).or_insert_with(Q::zero) += ca * cb;
        }
    }
    out.retain(|_, c| !c.is_zero());
    out
}

fn derivative(a: &P, i: usize) -> P {
    let mut out = P::new();
    for (e, c) in a {
        if e[i] > 0 {
            let mut e2 = e.clone();
            e2[i] -= 1;
            *out.entry(e2).or_insert_with(Q::zero) += c * Q::from_integer(e[i].into());
        }
    }
    out
}

/// `grad(m) . f` for a monomial `m`.
fn lie(m: &[u32], f: &[P]) -> P {
    let mono: P = P::from([(m.to_vec(), Q::one())]);
    let mut out = P::new();
    for (i, fi) in f.iter().enumerate() {
        for (e, c) in mul(&derivative(&mono, i), fi) {
            *out.entry(e).or_insert_with(Q::zero) += c;
        }
    }
    out.retain(|_, c| !c.is_zero());
    out
}

/// The pairs `(i, j)` of basis monomials whose product is each monomial.
fn products(basis: &[Vec<u32>]) -> BTreeMap<Vec<u32>, Vec<(usize, usize)>> {
    let mut m: BTreeMap<Vec<u32>, Vec<(usize, usize)>> = BTreeMap::new();
    for i in 0..basis.len() {
        for j in 0..basis.len() {
            m.entry(add_mono(&basis[i], &basis[j])).or_default().push((i, j));
        }
    }
    m
}

/// Rounds a Gram matrix and projects it onto the Gram matrices of `target` (exact).
fn round_and_project(g: &[Vec<f64>], basis: &[Vec<u32>], target: &P) -> Result<QMatrix, NotShown> {
    let n = basis.len();
    let mut q: QMatrix = (0..n)
        .map(|i| (0..n).map(|j| exact::round(0.5 * (g[i][j] + g[j][i]), 12)).collect())
        .collect();
    let prods = products(basis);
    for (mono, c) in target {
        if !prods.contains_key(mono) {
            return Err(NotShown::new(format!(
                "the monomial {mono:?} (coefficient {}) cannot be produced by the Gram basis",
                exact::to_string(c)
            )));
        }
    }
    for (mono, pairs) in &prods {
        let t = target.get(mono).cloned().unwrap_or_else(Q::zero);
        let sum: Q = pairs.iter().map(|&(i, j)| q[i][j].clone()).sum();
        let share = (t - sum) / Q::from_integer((pairs.len() as i64).into());
        for &(i, j) in pairs {
            q[i][j] += &share;
        }
    }
    Ok(q)
}

/// The least-norm `d` with `A d = r` (exact), or `None` when the rows are inconsistent.
fn least_norm(a: &[Vec<Q>], r: &[Q]) -> Option<Vec<Q>> {
    let m = a.len();
    let n = a.first().map_or(0, |x| x.len());
    // keep independent rows (Gaussian elimination on a copy)
    let mut work: Vec<(Vec<Q>, Q, usize)> = a
        .iter()
        .cloned()
        .zip(r.iter().cloned())
        .enumerate()
        .map(|(i, (row, v))| (row, v, i))
        .collect();
    let mut kept = Vec::new();
    let mut col = 0;
    let mut rowi = 0;
    while rowi < m && col < n {
        let Some(piv) = (rowi..m).find(|&k| !work[k].0[col].is_zero()) else {
            col += 1;
            continue;
        };
        work.swap(rowi, piv);
        let (prow, pval, pidx) = work[rowi].clone();
        kept.push(pidx);
        for k in rowi + 1..m {
            if work[k].0[col].is_zero() {
                continue;
            }
            let f = &work[k].0[col] / &prow[col];
            for j in 0..n {
                let delta = &f * &prow[j];
                work[k].0[j] -= delta;
            }
            work[k].1 -= &f * &pval;
        }
        rowi += 1;
        col += 1;
    }
    if work[rowi..].iter().any(|(_, v, _)| !v.is_zero()) {
        return None;
    }
    // d = A_k^T (A_k A_k^T)^-1 r_k on the kept rows
    let ak: Vec<&Vec<Q>> = kept.iter().map(|&i| &a[i]).collect();
    let rk: Vec<Q> = kept.iter().map(|&i| r[i].clone()).collect();
    let k = ak.len();
    let g: Vec<Vec<Q>> = (0..k)
        .map(|i| (0..k).map(|j| ak[i].iter().zip(ak[j].iter()).map(|(x, y)| x * y).sum()).collect())
        .collect();
    let lambda = crate::kernel::rational::solve(g, rk)?;
    Some((0..n).map(|j| (0..k).map(|i| &ak[i][j] * &lambda[i]).sum()).collect())
}

/// The largest Gram matrix (monomials) a problem may need; checked before any work.
pub const MAX_GRAM: usize = 60;

/// `C(n, k)`, saturating.
fn binomial(n: usize, k: usize) -> usize {
    (0..k).fold(1usize, |acc, i| acc.saturating_mul(n - i) / (i + 1))
}

/// Reads and checks a problem file's text.
pub fn parse(text: &str) -> Result<(Problem, Vec<Poly>), FieldError> {
    let p: Problem = crate::scenario::from_toml(text)?;
    if p.variables.is_empty() {
        return Err(FieldError::new("variables", "give at least one variable"));
    }
    for (k, v) in p.variables.iter().enumerate() {
        let ok = v.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && v.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ok {
            return Err(FieldError::new(
                format!("variables[{k}]"),
                format!("{v:?} is not a name (a letter or _, then letters, digits or _)"),
            ));
        }
        if p.variables[..k].contains(v) {
            return Err(FieldError::new(format!("variables[{k}]"), format!("{v:?} is listed twice")));
        }
    }
    if p.field.len() != p.variables.len() {
        return Err(FieldError::new(
            "field",
            format!(
                "one polynomial per variable: {} variables, {} polynomials",
                p.variables.len(),
                p.field.len()
            ),
        ));
    }
    if p.degree < 2 || p.degree % 2 == 1 || p.degree > 8 {
        return Err(FieldError::new("degree", format!("must be even, from 2 to 8, got {}", p.degree)));
    }
    if let Some(e) = p.epsilon {
        crate::scenario::positive("epsilon", e)?;
    }
    let vars: Vec<&str> = p.variables.iter().map(|s| s.as_str()).collect();
    let f = p
        .field
        .iter()
        .enumerate()
        .map(|(k, s)| Poly::parse(s, &vars).map_err(|e| FieldError::new(format!("field[{k}]"), format!("\"{s}\": {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    let n = p.variables.len();
    let top = p.degree - 1 + f.iter().map(|q| q.degree()).max().unwrap_or(1);
    let gram = binomial(n + (top / 2) as usize, n) - 1;
    if gram > MAX_GRAM {
        return Err(FieldError::new(
            "field",
            format!(
                "the SOS problem is too large: -V' has degree {top} in {n} variables, a Gram matrix of {gram} monomials (at most {MAX_GRAM})"
            ),
        ));
    }
    for (k, fi) in f.iter().enumerate() {
        if fi.terms().keys().any(|e| e.iter().all(|x| *x == 0)) {
            return Err(FieldError::new(
                format!("field[{k}]"),
                "has a constant term: the origin is not an equilibrium",
            ));
        }
    }
    Ok((p, f))
}

/// Searches and checks a Lyapunov function for `problem`.
pub fn solve(problem: &Problem, field: &[Poly]) -> SosResult {
    let n = problem.variables.len();
    let f: Vec<P> = field.iter().map(|p| p.terms().clone()).collect();
    let eps = exact::from_f64(problem.epsilon.unwrap_or(1e-3));
    let d = problem.degree;
    let v_monos = monomials(n, 2, d);
    let fdeg = field.iter().map(|p| p.degree()).max().unwrap_or(1);
    let top = d - 1 + fdeg;
    let lie_of: Vec<P> = v_monos.iter().map(|m| lie(m, &f)).collect();
    let eps_sq: P = (0..n).map(|i| (add_mono(&unit(n, i), &unit(n, i)), eps.clone())).collect();
    let mut basis_v = monomials(n, 1, d / 2);
    let mut basis_d = monomials(n, 1, top / 2);
    let mut solves = 0;
    for _round in 0..4 {
        let mut sdp = Sdp::new();
        let c: Vec<usize> = v_monos.iter().map(|_| sdp.scalar()).collect();
        let gv = sdp.symmetric(basis_v.len());
        let gd = sdp.symmetric(basis_d.len());
        // V - eps|x|^2 = z^T Gv z
        let pv = products(&basis_v);
        let mut monos_v: Vec<Vec<u32>> = pv.keys().cloned().collect();
        monos_v.extend(v_monos.iter().cloned());
        monos_v.sort();
        monos_v.dedup();
        for mono in &monos_v {
            let mut terms: Vec<(usize, f64)> = Vec::new();
            for &(i, j) in pv.get(mono).map(|v| v.as_slice()).unwrap_or(&[]) {
                terms.push((gv.index[i][j], 1.0));
            }
            if let Some(k) = v_monos.iter().position(|m| m == mono) {
                terms.push((c[k], -1.0));
            }
            let rhs = -eps_sq.get(mono).map_or(0.0, exact::to_f64);
            sdp.equal(terms, rhs);
        }
        // -V' (- eps|x|^2) = z^T Gd z
        let pd = products(&basis_d);
        let mut monos_d: Vec<Vec<u32>> = pd.keys().cloned().collect();
        for l in &lie_of {
            monos_d.extend(l.keys().cloned());
        }
        monos_d.sort();
        monos_d.dedup();
        for mono in &monos_d {
            let mut terms: Vec<(usize, f64)> = Vec::new();
            for &(i, j) in pd.get(mono).map(|v| v.as_slice()).unwrap_or(&[]) {
                terms.push((gd.index[i][j], 1.0));
            }
            for (k, l) in lie_of.iter().enumerate() {
                if let Some(a) = l.get(mono) {
                    terms.push((c[k], exact::to_f64(a)));
                }
            }
            let rhs = if problem.strict {
                -eps_sq.get(mono).map_or(0.0, exact::to_f64)
            } else {
                0.0
            };
            sdp.equal(terms, rhs);
        }
        for g in [&gv, &gd] {
            let mut e = MatExpr::zero(g.n);
            for i in 0..g.n {
                for j in i..g.n {
                    e.add_term(g.index[i][j], i, j, 1.0);
                }
            }
            sdp.lmi(e);
        }
        let sol = sdp.solve();
        solves += 1;
        if !sol.solved {
            return SosResult {
                proved: false,
                v: None,
                detail: format!(
                    "no Lyapunov function of degree {d} found: the SDP is {} (a floating answer; nothing is claimed)",
                    sol.status
                ),
                conclusion: String::new(),
                gram_sizes: (basis_v.len(), basis_d.len()),
                solves,
            };
        }
        let (gvv, gdv) = (gv.value(&sol.x), gd.value(&sol.x));
        // facial reduction: drop basis monomials the solver put at (numerically) zero
        let keep = |g: &Vec<Vec<f64>>| -> Vec<bool> { (0..g.len()).map(|i| g[i][i] > 1e-7).collect() };
        let (kv, kd) = (keep(&gvv), keep(&gdv));
        if kv.iter().all(|k| *k) && kd.iter().all(|k| *k) || _round == 3 {
            return exact_check(
                problem,
                &v_monos,
                &sol.x,
                &c,
                (&basis_v, &gvv),
                (&basis_d, &gdv),
                &f,
                &eps_sq,
                solves,
            );
        }
        basis_v = basis_v.into_iter().zip(kv).filter(|(_, k)| *k).map(|(m, _)| m).collect();
        basis_d = basis_d.into_iter().zip(kd).filter(|(_, k)| *k).map(|(m, _)| m).collect();
    }
    unreachable!("the loop returns by its fourth round")
}

fn unit(n: usize, i: usize) -> Vec<u32> {
    (0..n).map(|k| u32::from(k == i)).collect()
}

/// The `eps` of `eps |x|^2`.
fn eps_of(eps_sq: &P) -> Q {
    eps_sq.values().next().cloned().unwrap_or_else(Q::zero)
}

#[allow(clippy::too_many_arguments)]
fn exact_check(
    problem: &Problem,
    v_monos: &[Vec<u32>],
    x: &[f64],
    c: &[usize],
    v: (&[Vec<u32>], &Vec<Vec<f64>>),
    dv: (&[Vec<u32>], &Vec<Vec<f64>>),
    f: &[P],
    eps_sq: &P,
    solves: usize,
) -> SosResult {
    let vars: Vec<&str> = problem.variables.iter().map(|s| s.as_str()).collect();
    let sizes = (v.0.len(), dv.0.len());
    let Some(cq) = corrected_coefficients(problem, v_monos, x, c, (v.0, dv.0), f, eps_sq) else {
        return SosResult {
            proved: false,
            v: None,
            detail: "the coefficient constraints no Gram entry can meet are inconsistent".into(),
            conclusion: String::new(),
            gram_sizes: sizes,
            solves,
        };
    };
    let mut vp = P::new();
    for (m, q) in v_monos.iter().zip(cq) {
        if !q.is_zero() {
            vp.insert(m.clone(), q);
        }
    }
    let v_poly = Poly::from_terms_exact(&vars, vp.clone());
    let (target_v, target_d) = targets(problem, &vp, f, eps_sq);
    let label_d = if problem.strict { "-V' - eps|x|^2" } else { "-V'" };
    match (
        gram_holds("V - eps|x|^2", v.0, v.1, &target_v),
        gram_holds(label_d, dv.0, dv.1, &target_d),
    ) {
        (Ok(a), Ok(b)) => SosResult {
            proved: true,
            v: Some(v_poly),
            detail: format!("{a}; {b}"),
            conclusion: if problem.strict {
                format!(
                    "the origin is globally asymptotically stable: V >= eps |x|^2 and V' <= -eps |x|^2 with eps = {}",
                    exact::to_string(&eps_of(eps_sq))
                )
            } else {
                format!(
                    "the origin is stable (Lyapunov), NOT shown asymptotically stable: V >= eps |x|^2 with eps = {} and V' <= 0 only (a center satisfies this; set strict = true to certify decay)",
                    exact::to_string(&eps_of(eps_sq))
                )
            },
            gram_sizes: sizes,
            solves,
        },
        (a, b) => SosResult {
            proved: false,
            v: Some(v_poly),
            detail: [a, b]
                .into_iter()
                .filter_map(|r| r.err().map(|e| e.reason))
                .collect::<Vec<_>>()
                .join("; "),
            conclusion: String::new(),
            gram_sizes: sizes,
            solves,
        },
    }
}

/// `V`'s coefficients `x[c]` rounded, then corrected (least norm, exactly) so that every
/// coefficient no Gram entry can produce comes out as required: those of `V - eps|x|^2`
/// outside the products of the `V` basis `bases.0`, and those of `-V'` outside the `-V'`
/// basis's `bases.1`; `None` when those constraints are inconsistent.
fn corrected_coefficients(
    problem: &Problem,
    v_monos: &[Vec<u32>],
    x: &[f64],
    c: &[usize],
    bases: (&[Vec<u32>], &[Vec<u32>]),
    f: &[P],
    eps_sq: &P,
) -> Option<Vec<Q>> {
    let mut cq: Vec<Q> = c.iter().map(|&k| exact::round(x[k], 12)).collect();
    let lie_of: Vec<P> = v_monos.iter().map(|m| lie(m, f)).collect();
    let (pv, pd) = (products(bases.0), products(bases.1));
    let mut rows: Vec<Vec<Q>> = Vec::new();
    let mut rhs: Vec<Q> = Vec::new();
    for (k, m) in v_monos.iter().enumerate() {
        if !pv.contains_key(m) {
            let mut row = vec![Q::zero(); v_monos.len()];
            row[k] = Q::one();
            rows.push(row);
            rhs.push(eps_sq.get(m).cloned().unwrap_or_else(Q::zero));
        }
    }
    let mut lie_monos: Vec<Vec<u32>> = lie_of.iter().flat_map(|l| l.keys().cloned()).collect();
    lie_monos.sort();
    lie_monos.dedup();
    for m in &lie_monos {
        if !pd.contains_key(m) {
            // -sum_k c_k lie_k[m] - strict eps = 0
            rows.push(lie_of.iter().map(|l| -l.get(m).cloned().unwrap_or_else(Q::zero)).collect());
            rhs.push(if problem.strict {
                eps_sq.get(m).cloned().unwrap_or_else(Q::zero)
            } else {
                Q::zero()
            });
        }
    }
    if !rows.is_empty() {
        let resid: Vec<Q> = rows
            .iter()
            .zip(&rhs)
            .map(|(row, b)| b - row.iter().zip(&cq).map(|(a, x)| a * x).sum::<Q>())
            .collect();
        match least_norm(&rows, &resid) {
            Some(d) => cq.iter_mut().zip(d).for_each(|(x, dx)| *x += dx),
            None => return None,
        }
    }
    Some(cq)
}

/// What the two Gram matrices must equal exactly: `V - eps|x|^2`, and `-V'` along `f`
/// (less `eps|x|^2` when the problem is strict).
fn targets(problem: &Problem, vp: &P, f: &[P], eps_sq: &P) -> (P, P) {
    let mut target_v = vp.clone();
    for (m, e) in eps_sq {
        *target_v.entry(m.clone()).or_insert_with(Q::zero) -= e;
    }
    target_v.retain(|_, c| !c.is_zero());
    let mut target_d = P::new();
    for (i, fi) in f.iter().enumerate() {
        for (m, a) in mul(&derivative(vp, i), fi) {
            *target_d.entry(m).or_insert_with(Q::zero) -= a;
        }
    }
    if problem.strict {
        for (m, e) in eps_sq {
            *target_d.entry(m.clone()).or_insert_with(Q::zero) -= e;
        }
    }
    target_d.retain(|_, c| !c.is_zero());
    (target_v, target_d)
}

/// Whether the Gram matrix `g` over `basis`, rounded and projected exactly onto
/// `target`'s coefficients, is positive semidefinite (exact LDL^T); `name` heads the text.
fn gram_holds(name: &str, basis: &[Vec<u32>], g: &[Vec<f64>], target: &P) -> Result<String, NotShown> {
    let q = round_and_project(g, basis, target).map_err(|e| NotShown::new(format!("{name}: {e}")))?;
    match definiteness(&q) {
        Definiteness::PositiveDefinite { min_pivot } => Ok(format!(
            "{name}: exact Gram matrix {}x{} positive definite (smallest pivot {:.3e})",
            basis.len(),
            basis.len(),
            exact::to_f64(&min_pivot)
        )),
        Definiteness::PositiveSemidefinite => Ok(format!(
            "{name}: exact Gram matrix {}x{} positive semidefinite",
            basis.len(),
            basis.len()
        )),
        other => Err(NotShown::new(format!(
            "{name}: the rounded, projected Gram matrix is not PSD ({})",
            crate::kernel::rate::describe(&other)
        ))),
    }
}
