//! A straight leg a behavior's reference moves along: from a start to an end at a speed,
//! stopping at the end (B1 and B3 of the AUV, the BlueROV2's tracked legs).

/// The leg `from -> to` at `speed` (m/s), in `N` dimensions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg<const N: usize> {
    /// Start.
    pub from: [f64; N],
    /// End.
    pub to: [f64; N],
    /// Speed along it (m/s).
    pub speed: f64,
}

impl<const N: usize> Leg<N> {
    /// The reference `tau` s after the start: `from + dir min(speed tau, |to - from|)`.
    pub fn at(&self, tau: f64) -> [f64; N] {
        let len = self.from.iter().zip(&self.to).map(|(a, b)| (b - a) * (b - a)).sum::<f64>().sqrt();
        if len == 0.0 {
            return self.from;
        }
        let s = (self.speed * tau).clamp(0.0, len) / len;
        std::array::from_fn(|i| self.from[i] + s * (self.to[i] - self.from[i]))
    }
}
