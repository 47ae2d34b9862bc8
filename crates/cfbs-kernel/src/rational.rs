//! Exact rational linear algebra for re-checking certificates: rationals from decimal text,
//! symmetric matrices, and an exact LDL^T that decides positive (semi)definiteness and, when
//! the answer is no, returns an exact witness `v` with `v^T M v < 0`.

// Matrix code indexes rows and columns together; index loops read better here.
#![allow(clippy::needless_range_loop)]

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, Zero};

/// An exact rational.
pub type Q = BigRational;

/// A dense rational matrix, row-major.
pub type QMatrix = Vec<Vec<Q>>;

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

/// The rational whose decimal expansion is `x`'s shortest round-trip text (so `0.1` is
/// exactly 1/10, as a user wrote it).
pub fn from_f64(x: f64) -> Q {
    parse(&format!("{x:e}")).unwrap_or_else(Q::zero)
}

/// The longest rational text [`parse`] reads: a longer one is refused before any
/// arithmetic, so that a hostile file cannot make the checker parse a million digits.
pub const MAX_TEXT: usize = 4096;

/// The largest power of ten [`parse`] expands (`|exponent - fraction digits|`).
pub const MAX_SCALE: i64 = 4000;

/// Parses `"3"`, `"-1/7"`, `"0.25"`, `"1e-3"`, `"2.5E2"` exactly; `None` for anything else,
/// for text longer than [`MAX_TEXT`] and for a decimal scale beyond [`MAX_SCALE`].
pub fn parse(s: &str) -> Option<Q> {
    let s = s.trim();
    if s.len() > MAX_TEXT {
        return None;
    }
    if let Some((n, d)) = s.split_once('/') {
        let (n, d) = (integer(n.trim())?, integer(d.trim())?);
        return (!d.is_zero()).then(|| Q::new(n, d));
    }
    let (mantissa, exp) = match s.find(['e', 'E']) {
        Some(i) => (&s[..i], s[i + 1..].parse::<i64>().ok()?),
        None => (s, 0),
    };
    let neg = mantissa.starts_with('-');
    let m = mantissa.strip_prefix(['-', '+']).unwrap_or(mantissa);
    let (int, frac) = m.split_once('.').unwrap_or((m, ""));
    // an empty run of digits fails to parse below
    if !int.chars().chain(frac.chars()).all(|c| c.is_ascii_digit()) {
        return None;
    }
    let digits: BigInt = format!("{int}{frac}").parse().ok()?;
    let scale = exp.checked_sub(i64::try_from(frac.len()).ok()?)?;
    if !(-MAX_SCALE..=MAX_SCALE).contains(&scale) {
        return None;
    }
    let ten = BigInt::from(10);
    let mut q = if scale >= 0 {
        Q::from_integer(digits * num_traits::pow(ten, scale as usize))
    } else {
        Q::new(digits, num_traits::pow(ten, (-scale) as usize))
    };
    if neg {
        q = -q;
    }
    Some(q)
}

/// An optionally signed run of decimal digits.
fn integer(s: &str) -> Option<BigInt> {
    let digits = s.strip_prefix(['-', '+']).unwrap_or(s);
    if !digits.chars().all(|c| c.is_ascii_digit()) {
        return None;
    }
    s.parse().ok()
}

/// `q` as an exact decimal (`"-12.5"`, `"0.001"`, `"7"`: no exponent, no trailing zeros),
/// or `None` when its denominator has a prime factor other than 2 and 5.
pub fn to_decimal(q: &Q) -> Option<String> {
    let mut d = q.denom().clone();
    let (two, five) = (BigInt::from(2), BigInt::from(5));
    let mut places = 0usize;
    let (mut twos, mut fives) = (0usize, 0usize);
    while (&d % &two).is_zero() {
        d /= &two;
        twos += 1;
    }
    while (&d % &five).is_zero() {
        d /= &five;
        fives += 1;
    }
    if !d.is_one() {
        return None;
    }
    places += twos.max(fives);
    let scaled = (q * Q::from_integer(num_traits::pow(BigInt::from(10), places))).to_integer();
    let neg = scaled.is_negative();
    let mut text = scaled.abs().to_string();
    if places > 0 {
        if text.len() <= places {
            text = format!("{}{text}", "0".repeat(places + 1 - text.len()));
        }
        text.insert(text.len() - places, '.');
    }
    Some(if neg { format!("-{text}") } else { text })
}

/// `q` as text: `"n"` or `"n/d"`.
pub fn to_string(q: &Q) -> String {
    if q.denom().is_one() {
        q.numer().to_string()
    } else {
        format!("{}/{}", q.numer(), q.denom())
    }
}

/// The `f64` nearest to `q`, ties to even, subnormals included, and `NaN` where `q` is
/// beyond `f64`'s range: num-rational's conversion, which divides the integers with enough
/// bits. (Rounding the numerator and the denominator to `f64` first is an ulp off where
/// either has more than 53 bits, and `NaN` for `1e-309`, whose denominator alone is beyond
/// `f64`.)
pub fn to_f64(q: &Q) -> f64 {
    use num_traits::ToPrimitive;
    match q.to_f64() {
        Some(x) if x.is_finite() => x,
        _ => f64::NAN,
    }
}

/// `x` rounded to `digits` significant decimal digits, as an exact rational: the rounding
/// step of Peyrl and Parrilo's rationalization.
pub fn round(x: f64, digits: usize) -> Q {
    parse(&format!("{x:.*e}", digits.saturating_sub(1))).unwrap_or_else(Q::zero)
}

/// The zero `n x n` matrix.
pub fn zeros(n: usize, m: usize) -> QMatrix {
    vec![vec![Q::zero(); m]; n]
}

/// `a * b`.
pub fn mul(a: &QMatrix, b: &QMatrix) -> QMatrix {
    let (n, k, m) = (a.len(), b.len(), b.first().map_or(0, |r| r.len()));
    let mut out = zeros(n, m);
    for i in 0..n {
        for l in 0..k {
            if a[i][l].is_zero() {
                continue;
            }
            for j in 0..m {
                if !b[l][j].is_zero() {
                    out[i][j] += &a[i][l] * &b[l][j];
                }
            }
        }
    }
    out
}

/// `a^T`.
pub fn transpose(a: &QMatrix) -> QMatrix {
    let (n, m) = (a.len(), a.first().map_or(0, |r| r.len()));
    (0..m).map(|j| (0..n).map(|i| a[i][j].clone()).collect()).collect()
}

/// `a + s b`.
pub fn add_scaled(a: &QMatrix, b: &QMatrix, s: &Q) -> QMatrix {
    a.iter()
        .zip(b)
        .map(|(ra, rb)| {
            ra.iter()
                .zip(rb)
                .map(|(x, y)| if y.is_zero() { x.clone() } else { x + s * y })
                .collect()
        })
        .collect()
}

/// `v^T M v`.
pub fn quad(m: &QMatrix, v: &[Q]) -> Q {
    let mut s = Q::zero();
    for (i, row) in m.iter().enumerate() {
        for (j, x) in row.iter().enumerate() {
            if !x.is_zero() {
                s += x * &v[i] * &v[j];
            }
        }
    }
    s
}

/// The verdict of an exact definiteness test.
#[derive(Clone, Debug, PartialEq)]
pub enum Definiteness {
    /// Every pivot positive: `v^T M v > 0` for `v != 0`.
    PositiveDefinite {
        /// The smallest pivot of the LDL^T factorization.
        min_pivot: Q,
    },
    /// Positive semidefinite, singular.
    PositiveSemidefinite,
    /// Not PSD: `witness^T M witness = value < 0`, exactly.
    Indefinite {
        /// The witness vector.
        witness: Vec<Q>,
        /// `witness^T M witness`.
        value: Q,
    },
    /// The matrix is not symmetric (entry `(i, j)`).
    NotSymmetric(usize, usize),
}

/// Decides the definiteness of the symmetric rational matrix `m` exactly, by an LDL^T with
/// symmetric pivoting on the Schur complements. The elimination keeps, for each remaining
/// index, the vector in the original coordinates it stands for, so that a negative pivot
/// (or a zero pivot with a nonzero row) gives an exact witness.
pub fn definiteness(m: &QMatrix) -> Definiteness {
    let n = m.len();
    for i in 0..n {
        for j in 0..i {
            if m[i][j] != m[j][i] {
                return Definiteness::NotSymmetric(i, j);
            }
        }
    }
    let mut s = m.clone(); // Schur complement on `rest`
    let mut basis: Vec<Vec<Q>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { Q::one() } else { Q::zero() }).collect())
        .collect();
    let mut rest: Vec<usize> = (0..n).collect();
    let mut min_pivot: Option<Q> = None;
    let mut singular = false;
    while !rest.is_empty() {
        // a negative diagonal is a witness
        if let Some(&i) = rest.iter().find(|&&i| s[i][i].is_negative()) {
            let w = basis[i].clone();
            let value = quad(m, &w);
            return Definiteness::Indefinite { witness: w, value };
        }
        let pivot = rest
            .iter()
            .copied()
            .filter(|&i| s[i][i].is_positive())
            .max_by(|&a, &b| s[a][a].cmp(&s[b][b]));
        let Some(p) = pivot else {
            // all remaining diagonals are 0: PSD only if the block is 0
            for &i in &rest {
                for &j in &rest {
                    if i != j && !s[i][j].is_zero() {
                        // (e_i - sign(s_ij) e_j): value -2|s_ij| < 0
                        let sign = if s[i][j].is_positive() { -Q::one() } else { Q::one() };
                        let w: Vec<Q> = (0..n).map(|k| &basis[i][k] + &sign * &basis[j][k]).collect();
                        let value = quad(m, &w);
                        return Definiteness::Indefinite { witness: w, value };
                    }
                }
            }
            singular = true;
            break;
        };
        let d = s[p][p].clone();
        // pivots never increase: each is the largest remaining diagonal, and a Schur
        // complement's diagonal is at most the one it came from (s_ii - s_ip^2 / d <= s_ii
        // <= d), so the last pivot is the smallest
        min_pivot = Some(d.clone());
        rest.retain(|&i| i != p);
        for &i in &rest {
            let f = &s[i][p] / &d;
            if f.is_zero() {
                continue;
            }
            for &j in &rest {
                let delta = &f * &s[p][j];
                s[i][j] -= delta;
            }
            let bp = basis[p].clone();
            for k in 0..n {
                let delta = &f * &bp[k];
                basis[i][k] -= delta;
            }
        }
    }
    if singular {
        Definiteness::PositiveSemidefinite
    } else {
        Definiteness::PositiveDefinite {
            min_pivot: min_pivot.unwrap_or_else(Q::one),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(s: &str) -> Q {
        parse(s).unwrap()
    }

    #[test]
    fn decimals_and_fractions_parse_exactly() {
        assert_eq!(q("0.1"), Q::new(1.into(), 10.into()));
        assert_eq!(q("-3/6"), Q::new((-1).into(), 2.into()));
        assert_eq!(q("2.5e-3"), Q::new(1.into(), 400.into()));
        assert_eq!(from_f64(0.1), q("1/10"));
        assert_eq!(to_string(&q("0.75")), "3/4");
        assert!(parse("1/0").is_none() && parse("abc").is_none());
        assert!(parse("1/+").is_none() && parse("-").is_none() && parse("1e").is_none());
    }

    #[test]
    fn hostile_texts_are_refused_without_work() {
        assert!(parse("1e-9223372036854775808").is_none());
        assert!(parse("1.5e9223372036854775807").is_none());
        assert!(parse(&"9".repeat(MAX_TEXT + 1)).is_none());
        assert!(parse("1e4000").is_some() && parse("1e4001").is_none());
        assert!(parse("0.1e-3999").is_some() && parse("0.1e-4000").is_none());
    }

    #[test]
    fn decimals_round_trip() {
        for t in ["0", "7", "-12.5", "0.001", "9.0000000000000000001", "6.283185307179586", "-0.5"] {
            assert_eq!(to_decimal(&q(t)).as_deref(), Some(t), "{t}");
        }
        assert_eq!(to_decimal(&q("1e-3")).as_deref(), Some("0.001"));
        assert_eq!(to_decimal(&q("2.50")).as_deref(), Some("2.5"));
        assert_eq!(to_decimal(&q("3/8")).as_deref(), Some("0.375"));
        assert_eq!(to_decimal(&q("1/3")), None);
    }

    #[test]
    fn definiteness_with_witnesses() {
        let pd = vec![vec![q("2"), q("1")], vec![q("1"), q("2")]];
        assert!(matches!(definiteness(&pd), Definiteness::PositiveDefinite { .. }));
        let psd = vec![vec![q("1"), q("1")], vec![q("1"), q("1")]];
        assert_eq!(definiteness(&psd), Definiteness::PositiveSemidefinite);
        let ind = vec![vec![q("1"), q("2")], vec![q("2"), q("1")]];
        match definiteness(&ind) {
            Definiteness::Indefinite { witness, value } => {
                assert!(value.is_negative());
                assert_eq!(quad(&ind, &witness), value);
            }
            d => panic!("{d:?}"),
        }
        let zero_diag = vec![vec![q("0"), q("1")], vec![q("1"), q("0")]];
        assert!(matches!(definiteness(&zero_diag), Definiteness::Indefinite { .. }));
        let asym = vec![vec![q("1"), q("0")], vec![q("1"), q("1")]];
        assert_eq!(definiteness(&asym), Definiteness::NotSymmetric(1, 0));
    }
}
