//! The structure of a behavior read off its code, for a loop that declares none: `K`, `S_0`
//! and `P` with `nu' = (-K + S_0) nu` and `V = 1/2 nu^T P nu`, read in `f64`, each entry taken
//! as the simplest fraction near it: a candidate, which [`super::derive_structure`] proves
//! exactly through the code before it returns it.

use super::naming::{code_matrix, errors_jacobian};
use crate::system::Structured;
use cfbs_kernel::rational::{from_f64, Q};
use cfbs_kernel::structure::ErrorStructure;
use num_traits::Zero;

/// Relative distance within which an entry read in `f64` is taken as the simplest
/// fraction; the exact proof then decides.
const NEAR: f64 = 1e-9;

/// The simplest fraction within [`NEAR`] (relative, `1e-12` absolute) of `x`.
fn near(x: f64) -> Q {
    let w = (NEAR * x.abs()).max(1e-12);
    if x.abs() <= w {
        return Q::zero();
    }
    let (lo, hi) = (from_exact(x.abs() - w), from_exact(x.abs() + w));
    let q = super::constant::simplest(&lo, &hi);
    if x < 0.0 {
        -q
    } else {
        q
    }
}

fn from_exact(x: f64) -> Q {
    Q::from_float(x).unwrap_or_else(|| from_f64(x))
}

/// The candidate structure of the behavior `mode` runs, from its code at `(t, at)`: see
/// [`super::derive_structure`]. `Err` where the code's matrix depends on the state or
/// cannot be read.
pub fn candidate<S: Structured>(sys: &S, mode: &S::Mode, t: f64, at: &[f64], names: &[&str]) -> Result<ErrorStructure, String> {
    let b = sys.behavior_of(mode);
    let (a, _) = code_matrix(sys, mode, t, at).ok_or("no state near the proof point has nu = 0 (or d nu/dz is not of full rank)")?;
    let n = a.nrows();
    if names.len() != n {
        return Err(format!("{} names for the code's {n} coordinates of nu", names.len()));
    }
    // the same matrix elsewhere, or its coefficients depend on the state
    let scale: Vec<f64> = sys.perturbation_scale().iter().map(|s| 0.1 * s).collect();
    let other = crate::checks::perturbation::perturbed_state(at, &scale, 0xde71);
    if let Some((a2, _)) = code_matrix(sys, mode, t, &other) {
        if (&a - &a2).amax() > 1e-7 * (1.0 + a.amax()) {
            return Err("the code's matrix depends on the state: declare its coefficients sigma (Structured::structure)".into());
        }
    }
    // P from V along each coordinate at the state with nu = 0
    let (nu0, jac) = errors_jacobian(sys, b, at);
    let gram = &jac * jac.transpose();
    let lu = gram.clone().lu();
    let z0: Vec<f64> = {
        let step = jac.transpose() * lu.solve(&nu0).ok_or("d nu/dz is not of full rank")?;
        at.iter().zip(step.iter()).map(|(x, d)| x - d).collect()
    };
    let p: Vec<Q> = (0..n)
        .map(|i| {
            let mut e = nalgebra::DVector::zeros(n);
            e[i] = 1.0;
            let dz = jac.transpose() * lu.solve(&e).unwrap_or_else(|| nalgebra::DVector::zeros(n));
            let z: Vec<f64> = z0.iter().zip(dz.iter()).map(|(x, d)| x + d).collect();
            near(2.0 * (sys.lyapunov(b, &z) - sys.lyapunov(b, &z0)))
        })
        .collect();
    let k: Vec<Q> = (0..n).map(|i| -near(a[(i, i)])).collect();
    let constant: Vec<Vec<Q>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { Q::zero() } else { near(a[(i, j)]) }).collect())
        .collect();
    Ok(ErrorStructure {
        names: names.iter().map(|s| s.to_string()).collect(),
        p,
        k,
        constant,
        sigma: Vec::new(),
    })
}
