//! The seeded perturbations of a state that the derivative check and the proofs through
//! the code evaluate beside the states a run visited.

/// The state the derivative check adds beside row `row`'s state `z`: entries `2j` and
/// `2j + 1` moved by their `scale` times the two standard normals of
/// [`crate::seeded::gaussian_pair`] seeded by `(0x5eed, row, j)`, so that a run's checks
/// draw the same perturbations every time.
pub fn perturbed_state(z: &[f64], scale: &[f64], row: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(z.len());
    for (j, (x, s)) in z.chunks(2).zip(scale.chunks(2)).enumerate() {
        let g = crate::seeded::gaussian_pair(0x5eed, row as i64, j as u64);
        out.extend(x.iter().zip(s).zip(g).map(|((x, s), g)| x + s * g));
    }
    out
}
