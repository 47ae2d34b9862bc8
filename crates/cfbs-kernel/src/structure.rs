//! The compensated-error dynamics of each behavior, `nu' = (-K + S(sigma)) nu`, as exact
//! rational matrices built from the gains: `S(sigma) = S_0 + sum_j sigma_j S_j` is linear
//! in the state-dependent coefficients `sigma` (the `A`, `B`, `C g`, `Omega`,
//! `c(theta)c(phi)` entries), and `V = 1/2 nu^T P nu` with `P` diagonal (Theorems 1, 3).
//!
//! The matrices are built here from the exact gains, once, for the certificates and for
//! the simulator's behaviors alike: the behaviors expose them (`cfbs::system::Structured`),
//! and cfbs's `tests/structure.rs` confirms that at random states the exact time derivative
//! of the closed loop's `nu` equals `(-K + S(sigma)) nu`.

// Matrix code indexes rows and columns together; index loops read better here.
#![allow(clippy::needless_range_loop)]

use crate::gains::AuvLoopGains;
use crate::rational::{zeros, QMatrix, Q};
use num_traits::{One, Zero};

/// `nu' = (-diag(k) + constant + sum_j sigma_j sigma_matrices[j]) nu`, `V = 1/2 nu^T diag(p) nu`.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorStructure {
    /// Names of the coordinates of `nu` (compensated errors, then integral errors).
    pub names: Vec<String>,
    /// Diagonal of `P`.
    pub p: Vec<Q>,
    /// Diagonal of `K` (0 on the integral errors).
    pub k: Vec<Q>,
    /// `S_0`.
    pub constant: QMatrix,
    /// `(name, S_j)` for each coefficient `sigma_j`.
    pub sigma: Vec<(String, QMatrix)>,
}

impl ErrorStructure {
    /// `-K + S_0 + sum_j sigma_j S_j` in floating point, at coefficients `sigma`.
    pub fn matrix_at(&self, sigma: &[f64]) -> Vec<Vec<f64>> {
        let n = self.p.len();
        let f = crate::rational::to_f64;
        let mut a: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| f(&self.constant[i][j])).collect()).collect();
        for (i, row) in a.iter_mut().enumerate() {
            row[i] -= f(&self.k[i]);
        }
        for ((_, s), x) in self.sigma.iter().zip(sigma) {
            for i in 0..n {
                for j in 0..n {
                    if !s[i][j].is_zero() {
                        a[i][j] += x * f(&s[i][j]);
                    }
                }
            }
        }
        a
    }
}

/// Second-order B1 (sec. 2.1): `nu = [nu1, nu2, e]`; (2.12), (2.15) with (2.23), `e' = nu2`.
pub fn second_order_b1(k1: &Q, k2: &Q, ki: &Q, p2: &Q) -> ErrorStructure {
    let (k1, k2, ki, p2) = (k1.clone(), k2.clone(), ki.clone(), p2.clone());
    let mut s = zeros(3, 3);
    s[0][1] = Q::one();
    s[1][0] = -Q::one() / &p2;
    s[1][2] = -ki.clone();
    s[2][1] = Q::one();
    ErrorStructure {
        names: vec!["nu1".into(), "nu2".into(), "e".into()],
        p: vec![Q::one(), p2.clone(), &ki * &p2],
        k: vec![k1, k2, Q::zero()],
        constant: s,
        sigma: Vec::new(),
    }
}

/// Second-order B2 (sec. 2.2): `nu = [nu2, e]`; (2.18), `e' = nu2`.
pub fn second_order_b2(k2: &Q, ki: &Q, p2: &Q) -> ErrorStructure {
    let (k2, ki, p2) = (k2.clone(), ki.clone(), p2.clone());
    let mut s = zeros(2, 2);
    s[0][1] = -ki.clone();
    s[1][0] = Q::one();
    ErrorStructure {
        names: vec!["nu2".into(), "e".into()],
        p: vec![p2.clone(), &ki * &p2],
        k: vec![k2, Q::zero()],
        constant: s,
        sigma: Vec::new(),
    }
}

/// Names of the AUV's inner-loop compensated errors and integral errors.
const INNER: [&str; 5] = ["u", "w", "p", "q", "r"];

/// The part every AUV behavior shares: names, `P`, `K` and the integrator couplings, for
/// outer coordinates `outer` with gains `outer_k`, then the five inner loops and their
/// integral errors (`nu_k' = ... - Kik e_k`, `e_k' = nu_k`). `sigma` is left empty.
fn auv_base(outer: &[&str], outer_k: &[Q], g: &AuvLoopGains) -> ErrorStructure {
    let m = outer.len();
    let n = m + 10;
    let (p2, ki) = (&g.p2, &g.ki);
    let mut names: Vec<String> = outer.iter().map(|s| s.to_string()).collect();
    names.extend(INNER.iter().map(|k| format!("nu_{k}")));
    names.extend(INNER.iter().map(|k| format!("e_{k}")));
    let mut p = vec![Q::one(); m];
    p.extend(p2.iter().cloned());
    p.extend((0..5).map(|k| &p2[k] * &ki[k]));
    let mut k: Vec<Q> = outer_k.iter().chain(&g.k_vel).chain(&g.k_rate).cloned().collect();
    k.extend((0..5).map(|_| Q::zero()));
    let mut constant = zeros(n, n);
    for kk in 0..5 {
        constant[m + kk][m + 5 + kk] = -ki[kk].clone();
        constant[m + 5 + kk][m + kk] = Q::one();
    }
    ErrorStructure {
        names,
        p,
        k,
        constant,
        sigma: Vec::new(),
    }
}

/// AUV B1 (`altitude = false`) or B3 (`true`), sec. 4.3: `nu = [nu_n, nu_e, nu_d, nu_phi,
/// nu_theta, nu_psi, nu_u, nu_w, nu_p, nu_q, nu_r, e_u, e_w, e_p, e_q, e_r]`;
/// `sigma = [(C g)_n, (C g)_e, A_1..3, B_1..3, Omega_11..33]`.
pub fn auv_trajectory(g: &AuvLoopGains, altitude: bool) -> ErrorStructure {
    let depth_gain = if altitude { &g.k_a } else { &g.k_d };
    let outer_k = [&g.k_ne, &g.k_ne, depth_gain, &g.k_att[0], &g.k_att[1], &g.k_att[2]].map(Q::clone);
    let mut st = auv_base(&["nu_n", "nu_e", "nu_d", "nu_phi", "nu_theta", "nu_psi"], &outer_k, g);
    let n = st.p.len();
    let p2 = &g.p2;
    let mut sigma = Vec::new();
    let mut entry = |name: String, cells: Vec<(usize, usize, Q)>| {
        let mut m = zeros(n, n);
        for (i, j, v) in cells {
            m[i][j] = v;
        }
        sigma.push((name, m));
    };
    for i in 0..2 {
        // nu_ned_i' += (C g)_i nu_psi (4.36); nu_psi' -= psi_bs = (C g)^T nu_ned (4.60)
        entry(format!("Cg_{}", ["n", "e"][i]), vec![(i, 5, Q::one()), (5, i, -Q::one())]);
    }
    for i in 0..3 {
        // nu_ned_i' += A_i nu_u; nu_u' -= u_bs = A^T nu_ned / p2u (4.61)
        entry(format!("A_{}", i + 1), vec![(i, 6, Q::one()), (6, i, -Q::one() / &p2[0])]);
    }
    for i in 0..3 {
        // nu_ned_i' += B_i nu_w; nu_w' -= w_bs = B^T nu_ned / p2w (4.62)
        entry(format!("B_{}", i + 1), vec![(i, 7, Q::one()), (7, i, -Q::one() / &p2[1])]);
    }
    for j in 0..3 {
        for kk in 0..3 {
            // nu_Theta_j' += Omega_jk nu_omega_k (4.45); nu_omega_k' -= (Omega^T nu_Theta)_k / p2k (4.63)
            entry(
                format!("Omega_{}{}", j + 1, kk + 1),
                vec![(3 + j, 8 + kk, Q::one()), (8 + kk, 3 + j, -Q::one() / &p2[2 + kk])],
            );
        }
    }
    st.sigma = sigma;
    st
}

/// AUV B2 (sec. 4.4): `nu = [nu_d, nu_phi, nu_theta, nu_psi, nu_u, nu_w, nu_p, nu_q, nu_r,
/// e_u, e_w, e_p, e_q, e_r]`; `sigma = [c(theta)c(phi), Omega_11..33]`.
pub fn auv_depth(g: &AuvLoopGains) -> ErrorStructure {
    let outer_k = [&g.k_d, &g.k_att[0], &g.k_att[1], &g.k_att[2]].map(Q::clone);
    let mut st = auv_base(&["nu_d", "nu_phi", "nu_theta", "nu_psi"], &outer_k, g);
    let n = st.p.len();
    let p2 = &g.p2;
    let mut sigma = Vec::new();
    let mut m = zeros(n, n);
    m[0][5] = Q::one(); // nu_d' += c(theta)c(phi) nu_w
    m[5][0] = -Q::one() / &p2[1]; // nu_w' -= w_bs = c(theta)c(phi) nu_d / p2w (4.82)
    sigma.push(("ctheta_cphi".to_string(), m));
    for j in 0..3 {
        for kk in 0..3 {
            let mut m = zeros(n, n);
            m[1 + j][6 + kk] = Q::one();
            m[6 + kk][1 + j] = -Q::one() / &p2[2 + kk];
            sigma.push((format!("Omega_{}{}", j + 1, kk + 1), m));
        }
    }
    st.sigma = sigma;
    st
}
