//! Arithmetic modulo a prime below `2^62`: the field cfbs's proofs through the code
//! evaluate the code over, and in which the kernel re-checks their evidence
//! ([`crate::code`]).
//!
//! The prime is drawn per proof ([`prime_at_least`] of a hashed seed), so that no fixed
//! modulus can divide every coefficient of a polynomial that is not zero.

use crate::rational::Q;
use num_bigint::BigInt;

/// `a + b mod p` (`a, b < p < 2^62`).
#[inline]
pub fn add(a: u64, b: u64, p: u64) -> u64 {
    let s = a + b;
    if s >= p {
        s - p
    } else {
        s
    }
}

/// `a - b mod p`.
#[inline]
pub fn sub(a: u64, b: u64, p: u64) -> u64 {
    if a >= b {
        a - b
    } else {
        a + p - b
    }
}

/// `-a mod p`.
#[inline]
pub fn neg(a: u64, p: u64) -> u64 {
    if a == 0 {
        0
    } else {
        p - a
    }
}

/// `a b mod p`.
#[inline]
pub fn mul(a: u64, b: u64, p: u64) -> u64 {
    ((a as u128 * b as u128) % p as u128) as u64
}

/// `a^e mod p`.
pub fn pow(mut a: u64, mut e: u64, p: u64) -> u64 {
    let mut r = 1 % p;
    while e > 0 {
        if e & 1 == 1 {
            r = mul(r, a, p);
        }
        a = mul(a, a, p);
        e >>= 1;
    }
    r
}

/// `a^-1 mod p`, `None` for `a = 0` (by the extended Euclidean algorithm).
pub fn inv(a: u64, p: u64) -> Option<u64> {
    if a == 0 {
        return None;
    }
    let (mut r0, mut r1) = (p as i128, a as i128);
    let (mut t0, mut t1) = (0i128, 1i128);
    while r1 != 0 {
        let q = r0 / r1;
        (r0, r1) = (r1, r0 - q * r1);
        (t0, t1) = (t1, t0 - q * t1);
    }
    (r0 == 1).then(|| t0.rem_euclid(p as i128) as u64)
}

/// `x mod p` of a signed integer.
pub fn from_i128(x: i128, p: u64) -> u64 {
    x.rem_euclid(p as i128) as u64
}

/// `q mod p`, `None` where `p` divides its denominator.
pub fn of_rational(q: &Q, p: u64) -> Option<u64> {
    let m = BigInt::from(p);
    let r = |n: &BigInt| -> u64 { u64::try_from(((n % &m) + &m) % &m).unwrap_or(0) };
    inv(r(q.denom()), p).map(|d| mul(r(q.numer()), d, p))
}

/// Whether `n < 2^64` is prime: Miller-Rabin with the first twelve primes as bases, which
/// is deterministic below `3.3e24`.
pub fn is_prime(n: u64) -> bool {
    const BASES: [u64; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];
    if n < 2 {
        return false;
    }
    for b in BASES {
        if n.is_multiple_of(b) {
            return n == b;
        }
    }
    let (mut d, mut s) = (n - 1, 0);
    while d.is_multiple_of(2) {
        d /= 2;
        s += 1;
    }
    'bases: for a in BASES {
        let mut x = pow(a, d, n);
        if x == 1 || x == n - 1 {
            continue;
        }
        for _ in 1..s {
            x = mul(x, x, n);
            if x == n - 1 {
                continue 'bases;
            }
        }
        return false;
    }
    true
}

/// The least prime at or above `2^61 + (seed mod 2^60)`: a prime in `[2^61, 2^62)` (the
/// gap after any number there is far below `2^60`).
pub fn prime_at_least(seed: u64) -> u64 {
    let mut n = (1u64 << 61) + (seed & ((1u64 << 60) - 1));
    n |= 1;
    while !is_prime(n) {
        n += 2;
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primes_and_inverses() {
        assert!(is_prime((1u64 << 61) - 1));
        assert!(!is_prime((1u64 << 61) + 1));
        assert!(!is_prime(3_215_031_751)); // a strong pseudoprime to bases 2, 3, 5, 7
        for seed in [0u64, 1, 12345, u64::MAX] {
            let p = prime_at_least(seed);
            assert!(is_prime(p) && (1 << 61..1 << 62).contains(&p));
            for a in [1u64, 2, 3, p - 1, 987_654_321_012] {
                assert_eq!(mul(a, inv(a, p).unwrap(), p), 1);
            }
            assert_eq!(inv(0, p), None);
            assert_eq!(add(p - 1, 1, p), 0);
            assert_eq!(sub(0, 1, p), p - 1);
        }
    }
}
