//! What the vehicles' tests share: the residual of a loop's declared structure at a state,
//! and a seeded generator of states.

use cfbs::system::{ClosedLoop, Structured};
use num_dual::Dual64;

/// `|d nu/dt - (-K + S(sigma)) nu|` of behavior `b` at `z` in `mode`, relative, with `d
/// nu/dt` exact (dual numbers along the loop's field).
pub fn structure_residual<L: Structured>(sys: &L, b: L::Behavior, mode: &<L as ClosedLoop>::Mode, z: &[f64]) -> f64 {
    let mut f = vec![0.0; z.len()];
    sys.field(mode, 0.0, z, &mut f);
    let zd: Vec<Dual64> = z.iter().zip(&f).map(|(&x, &dx)| Dual64::new(x, dx)).collect();
    let nu_dot: Vec<f64> = sys.errors(b, &zd).iter().map(|d| d.eps).collect();
    let nu = sys.errors(b, z);
    let a = sys.structure(b).matrix_at(&sys.sigma(b, z));
    a.iter()
        .enumerate()
        .map(|(i, row)| {
            let predicted: f64 = row.iter().zip(&nu).map(|(x, v)| x * v).sum();
            let scale = 1.0 + row.iter().zip(&nu).map(|(x, v)| (x * v).abs()).sum::<f64>();
            (predicted - nu_dot[i]).abs() / scale
        })
        .fold(0.0, f64::max)
}

/// A uniform draw from `[-1, 1)`, advancing `seed`.
pub fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}
