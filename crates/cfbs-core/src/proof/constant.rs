//! The exact rational an `f64` constant of the code stands for.
//!
//! The code holds its gains and parameters as `f64` and sometimes combines them in `f64`
//! before they enter the scalar (`T::c(k * p)`, `T::c(d / m)`). Read as the exact binary
//! fraction, such a product is not the product of the factors' own readings, and the
//! identities the theorem rests on would fail by the rounding alone. So a constant `x`
//! reads as:
//! 1. the decimal it prints as (Rust's shortest round-trip text), when that has at most
//!    [`SHORT_DIGITS`] significant digits: what a user wrote (`0.1` is `1/10`);
//! 2. otherwise the simplest fraction (least denominator) within [`WINDOW_ULPS`] units in
//!    the last place of `x`, when its denominator is below [`MAX_DENOMINATOR`]: a product
//!    or quotient of short decimals (`0.1 * 3` is `3/10`, `1.0 / 3.0` is `1/3`);
//! 3. otherwise that shortest decimal.
//!
//! Each reading is within a few units in the last place of `x`, and the same `x` always
//! reads the same, so a proof is of the code with its constants so read.

use cfbs_kernel::rational::{from_f64, Q};
use num_bigint::BigInt;
use num_traits::{One, Zero};

/// The most significant digits of a constant read as the decimal it prints as.
pub const SHORT_DIGITS: usize = 12;

/// The half-width, in units in the last place, of the window a fraction is sought in.
pub const WINDOW_ULPS: f64 = 4.0;

/// The largest denominator of a fraction read from the window: small enough that a
/// constant of seventeen random digits has one within its window with probability about
/// `1e-6`, large enough for the products and quotients of short decimals.
pub const MAX_DENOMINATOR: u64 = 1 << 16;

/// The rational `x` stands for (see the module docs); `None` for a value that is not
/// finite.
pub fn reading(x: f64) -> Option<Q> {
    if !x.is_finite() {
        return None;
    }
    let printed = from_f64(x);
    if significant_digits(x) <= SHORT_DIGITS {
        return Some(printed);
    }
    let ulp = {
        let next = f64::from_bits(x.abs().to_bits() + 1);
        next - x.abs()
    };
    let (lo, hi) = (exact(x.abs() - WINDOW_ULPS * ulp), exact(x.abs() + WINDOW_ULPS * ulp));
    let q = simplest(&lo, &hi);
    if q.denom() < &BigInt::from(MAX_DENOMINATOR) {
        return Some(if x < 0.0 { -q } else { q });
    }
    Some(printed)
}

/// [`reading`] of a finite `x` (0 for one that is not): what a declared structure builds
/// its entries from (`Structured::structure`), so that it states the gains as the code's
/// constants read them. A declaration from [`cfbs_kernel::rational::from_f64`] (the shortest
/// decimal) agrees with it for every gain of at most [`SHORT_DIGITS`] digits.
pub fn read(x: f64) -> Q {
    reading(x).unwrap_or_else(Q::zero)
}

/// Significant digits of `x`'s shortest round-trip text.
fn significant_digits(x: f64) -> usize {
    let text = format!("{:e}", x.abs());
    let mantissa = text.split('e').next().unwrap_or("");
    mantissa.chars().filter(|c| c.is_ascii_digit()).count()
}

/// The exact binary value of a finite `f64`.
fn exact(x: f64) -> Q {
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i64;
    let fraction = bits & ((1u64 << 52) - 1);
    let (mantissa, e) = if exponent == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), exponent - 1075)
    };
    let m = BigInt::from(mantissa);
    let q = if e >= 0 {
        Q::from_integer(m << e as usize)
    } else {
        Q::new(m, BigInt::one() << (-e) as usize)
    };
    if x < 0.0 {
        -q
    } else {
        q
    }
}

/// The fraction of least denominator in `[lo, hi]` (`0 <= lo <= hi`), by continued
/// fractions.
pub(super) fn simplest(lo: &Q, hi: &Q) -> Q {
    let fl = lo.floor();
    if &fl == lo {
        return fl;
    }
    if &(fl.clone() + Q::one()) <= hi {
        return fl + Q::one();
    }
    // lo and hi share the integer part: recurse on the reciprocals of the fractional parts
    let (flo, fhi) = (lo - &fl, hi - &fl);
    if fhi.is_zero() || flo.is_zero() {
        return fl;
    }
    fl + (simplest(&fhi.recip(), &flo.recip())).recip()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(n: i64, d: i64) -> Q {
        Q::new(BigInt::from(n), BigInt::from(d))
    }

    #[test]
    fn constants_read_as_the_fractions_they_round() {
        assert_eq!(reading(0.1), Some(q(1, 10)));
        assert_eq!(reading(-2.5), Some(q(-5, 2)));
        assert_eq!(reading(0.1 * 3.0), Some(q(3, 10)));
        assert_eq!(reading(1.0 / 3.0), Some(q(1, 3)));
        assert_eq!(reading(13.5 / 30.48), Some(q(225, 508)));
        assert_eq!(reading(0.5 * 1.5 * 0.3), Some(q(9, 40)));
        assert_eq!(reading(0.0), Some(q(0, 1)));
        assert_eq!(reading(f64::NAN), None);
        // no short fraction near it: the shortest decimal, which rounds to it
        let x = std::f64::consts::PI;
        assert_eq!(cfbs_kernel::rational::to_f64(&reading(x).unwrap()), x);
        assert!(reading(x).unwrap().denom() > &BigInt::from(MAX_DENOMINATOR));
    }

    #[test]
    fn the_simplest_fraction_of_an_interval() {
        assert_eq!(simplest(&q(3, 10), &q(1, 3)), q(1, 3));
        assert_eq!(simplest(&q(31, 100), &q(32, 100)), q(5, 16));
        assert_eq!(simplest(&q(2, 1), &q(7, 3)), q(2, 1));
    }
}
