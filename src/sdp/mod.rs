//! A small semidefinite-programming layer over clarabel: scalar variables, symmetric
//! matrix variables, affine LMI constraints `F0 + sum_i x_i F_i >= 0`, linear equalities,
//! and a linear objective. It is not a modeling language.
//!
//! clarabel's form is `min c^T x` s.t. `s = b - A x` in a product of cones; an LMI block of
//! size `m` is a `PSDTriangleConeT(m)` whose rows are the upper triangle column by column
//! (`X11, X12, X22, X13, ...`) with off-diagonal entries scaled by `sqrt(2)`.

// Matrix code indexes rows and columns together; index loops read better here.
#![allow(clippy::needless_range_loop)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// An affine symmetric-matrix expression `F0 + sum_i x_i F_i` of size `m`.
#[derive(Clone, Debug)]
pub struct MatExpr {
    /// Size.
    pub m: usize,
    /// Constant part, dense row-major.
    pub constant: Vec<Vec<f64>>,
    /// `(variable, i, j, coefficient)` terms: `x_var * coefficient` at `(i, j)` and `(j, i)`.
    pub terms: Vec<(usize, usize, usize, f64)>,
}

impl MatExpr {
    /// The zero expression of size `m`.
    pub fn zero(m: usize) -> Self {
        Self {
            m,
            constant: vec![vec![0.0; m]; m],
            terms: Vec::new(),
        }
    }

    /// Adds `c * x_var` at `(i, j)` (and `(j, i)`).
    pub fn add_term(&mut self, var: usize, i: usize, j: usize, c: f64) {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        self.terms.push((var, i, j, c));
    }

    /// Adds `c` to the constant at `(i, j)` and `(j, i)` (once on the diagonal).
    pub fn add_constant(&mut self, i: usize, j: usize, c: f64) {
        self.constant[i][j] += c;
        if i != j {
            self.constant[j][i] += c;
        }
    }
}

/// A symmetric matrix variable: the scalar variable of each upper-triangle entry.
#[derive(Clone, Debug)]
pub struct SymVar {
    /// Size.
    pub n: usize,
    /// `index[i][j]` (symmetric).
    pub index: Vec<Vec<usize>>,
}

impl SymVar {
    /// Its value in a solution `x`.
    pub fn value(&self, x: &[f64]) -> Vec<Vec<f64>> {
        (0..self.n).map(|i| (0..self.n).map(|j| x[self.index[i][j]]).collect()).collect()
    }
}

/// A semidefinite program under construction.
#[derive(Clone, Debug, Default)]
pub struct Sdp {
    vars: usize,
    objective: Vec<(usize, f64)>,
    lmis: Vec<MatExpr>,
    equalities: Vec<(Vec<(usize, f64)>, f64)>,
}

/// A solver answer (floating point: a candidate, not a proof).
#[derive(Clone, Debug)]
pub struct SdpSolution {
    /// Whether clarabel reported `Solved` (or `AlmostSolved`).
    pub solved: bool,
    /// The status text.
    pub status: String,
    /// Variables.
    pub x: Vec<f64>,
    /// Iterations.
    pub iterations: u32,
    /// Seconds.
    pub seconds: f64,
}

impl Sdp {
    /// An empty program.
    pub fn new() -> Self {
        Self::default()
    }

    /// A new scalar variable.
    pub fn scalar(&mut self) -> usize {
        self.vars += 1;
        self.vars - 1
    }

    /// A new `n x n` symmetric matrix variable.
    pub fn symmetric(&mut self, n: usize) -> SymVar {
        let mut index = vec![vec![0; n]; n];
        for j in 0..n {
            for i in 0..=j {
                let v = self.scalar();
                index[i][j] = v;
                index[j][i] = v;
            }
        }
        SymVar { n, index }
    }

    /// Minimize `sum c_k x_k` (added to the objective).
    pub fn minimize(&mut self, terms: &[(usize, f64)]) {
        self.objective.extend_from_slice(terms);
    }

    /// `expr >= 0` (positive semidefinite).
    pub fn lmi(&mut self, expr: MatExpr) {
        self.lmis.push(expr);
    }

    /// `sum a_k x_k = b`.
    pub fn equal(&mut self, terms: Vec<(usize, f64)>, b: f64) {
        self.equalities.push((terms, b));
    }

    /// Solves with clarabel.
    pub fn solve(&self) -> SdpSolution {
        let n = self.vars;
        let mut c = vec![0.0; n];
        for &(k, v) in &self.objective {
            c[k] += v;
        }
        let mut rows: Vec<(usize, usize, f64)> = Vec::new(); // (row, col, value) of A
        let mut b = Vec::new();
        let mut cones = Vec::new();
        for (terms, rhs) in &self.equalities {
            let r = b.len();
            for &(k, v) in terms {
                rows.push((r, k, v));
            }
            b.push(*rhs);
        }
        if !self.equalities.is_empty() {
            cones.push(SupportedConeT::ZeroConeT(self.equalities.len()));
        }
        let s2 = std::f64::consts::SQRT_2;
        for e in &self.lmis {
            let base = b.len();
            let pos = |i: usize, j: usize| base + j * (j + 1) / 2 + i; // i <= j
            for j in 0..e.m {
                for i in 0..=j {
                    let scale = if i == j { 1.0 } else { s2 };
                    b.push(scale * e.constant[i][j]);
                }
            }
            for &(var, i, j, coef) in &e.terms {
                let scale = if i == j { 1.0 } else { s2 };
                rows.push((pos(i, j), var, -scale * coef));
            }
            cones.push(SupportedConeT::PSDTriangleConeT(e.m));
        }
        let a = csc(b.len(), n, &rows);
        let p = CscMatrix::zeros((n, n));
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(200)
            .build()
            .expect("valid settings");
        let start = std::time::Instant::now();
        match DefaultSolver::new(&p, &c, &a, &b, &cones, settings) {
            Ok(mut solver) => {
                solver.solve();
                let st = solver.solution.status;
                SdpSolution {
                    solved: matches!(st, SolverStatus::Solved | SolverStatus::AlmostSolved),
                    status: format!("{st:?}"),
                    x: solver.solution.x.clone(),
                    iterations: solver.solution.iterations,
                    seconds: start.elapsed().as_secs_f64(),
                }
            }
            Err(e) => SdpSolution {
                solved: false,
                status: format!("setup failed: {e:?}"),
                x: vec![0.0; n],
                iterations: 0,
                seconds: start.elapsed().as_secs_f64(),
            },
        }
    }
}

/// A compressed-column matrix from `(row, col, value)` triplets (duplicates summed).
fn csc(m: usize, n: usize, triplets: &[(usize, usize, f64)]) -> CscMatrix<f64> {
    let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for &(r, c, v) in triplets {
        cols[c].push((r, v));
    }
    let mut colptr = vec![0];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for col in &mut cols {
        col.sort_by_key(|e| e.0);
        let mut merged: Vec<(usize, f64)> = Vec::new();
        for &(r, v) in col.iter() {
            match merged.last_mut() {
                Some(last) if last.0 == r => last.1 += v,
                _ => merged.push((r, v)),
            }
        }
        for (r, v) in merged {
            rowval.push(r);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2x2 Lyapunov LMI: P >= I, -(A^T P + P A) >= 0 for a stable A is feasible; for an
    /// unstable A it is not.
    #[test]
    fn lyapunov_lmi() {
        for (a, expect) in [([[-1.0, 2.0], [0.0, -3.0]], true), ([[1.0, 0.0], [0.0, -1.0]], false)] {
            let mut sdp = Sdp::new();
            let p = sdp.symmetric(2);
            let mut pos = MatExpr::zero(2);
            let mut lyap = MatExpr::zero(2);
            for i in 0..2 {
                for j in i..2 {
                    pos.add_term(p.index[i][j], i, j, 1.0);
                }
                pos.add_constant(i, i, -1.0);
            }
            // -(A^T P + P A)_{ij} = -sum_k (A_ki P_kj + P_ik A_kj)
            for i in 0..2 {
                for j in i..2 {
                    for k in 0..2 {
                        lyap.add_term(p.index[k][j], i, j, -a[k][i]);
                        lyap.add_term(p.index[i][k], i, j, -a[k][j]);
                    }
                }
            }
            sdp.lmi(pos);
            sdp.lmi(lyap);
            let sol = sdp.solve();
            assert_eq!(sol.solved, expect, "{}", sol.status);
        }
    }
}
