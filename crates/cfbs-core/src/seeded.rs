//! Counter-based seeded random numbers: a value depends only on `(seed, k, channel)`, so
//! that every RK4 stage inside one hold period sees the same noise, runs are reproducible,
//! and the checks can draw the same perturbations again.

/// SplitMix64's finalizer.
fn splitmix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// A standard normal sample that depends only on `(seed, k, channel)`, so that every RK4
/// stage inside one hold period sees the same value and runs are reproducible.
pub fn gaussian(seed: u64, k: i64, channel: u64) -> f64 {
    let (radius, angle) = box_muller(seed, k, channel);
    radius * libm::cos(angle)
}

/// Two independent standard normals that depend only on `(seed, k, channel)`: the two
/// legs of one Box-Muller draw, `r cos(a)` (which is [`gaussian`]'s value) and `r sin(a)`,
/// for one logarithm, one root and one sine/cosine pair.
pub fn gaussian_pair(seed: u64, k: i64, channel: u64) -> [f64; 2] {
    let (radius, angle) = box_muller(seed, k, channel);
    let (s, c) = libm::sincos(angle);
    [radius * c, radius * s]
}

/// Box-Muller's radius `sqrt(-2 ln u1)` and angle `2 pi u2` of two uniforms in `(0, 1)`
/// hashed from `(seed, k, channel)`.
fn box_muller(seed: u64, k: i64, channel: u64) -> (f64, f64) {
    let h = splitmix(seed ^ splitmix((k as u64).wrapping_mul(0x1000_0000_01B3) ^ channel.wrapping_mul(0x9E37)));
    let u1 = ((h >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let u2 = ((splitmix(h) >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    ((-2.0 * libm::log(u1)).sqrt(), 2.0 * std::f64::consts::PI * u2)
}
