//! Exact rational linear solves for the evidence searches (`certify`'s Lyapunov equation,
//! `sos`'s least-norm correction). Untrusted: whatever they produce is re-checked exactly.

// Row operations index two rows of one matrix at once; index loops read better here.
#![allow(clippy::needless_range_loop)]

use crate::kernel::rational::{QMatrix, Q};
use num_traits::Zero;

/// Solves `m x = b` exactly (Gaussian elimination with nonzero pivots); `None` if singular.
pub fn solve(mut m: QMatrix, mut b: Vec<Q>) -> Option<Vec<Q>> {
    let n = b.len();
    for c in 0..n {
        let r = (c..n).find(|&r| !m[r][c].is_zero())?;
        m.swap(c, r);
        b.swap(c, r);
        for r in 0..n {
            if r != c && !m[r][c].is_zero() {
                let f = &m[r][c] / &m[c][c];
                for k in c..n {
                    let d = &f * &m[c][k];
                    m[r][k] -= d;
                }
                let d = &f * &b[c];
                b[r] -= d;
            }
        }
    }
    Some((0..n).map(|i| &b[i] / &m[i][i]).collect())
}
