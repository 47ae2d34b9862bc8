//! Multivariate polynomials with exact rational coefficients, parsed from strings such as
//! `"-x1^3 + 0.5*x2"`.
//!
//! Scenario files use them for the second-order example's model terms f1, f2 (ch. 2,
//! eqns. 2.1-2.2). Coefficients are kept exact (a decimal literal is a rational number) so
//! that the same polynomials can enter exact certificates; evaluation is generic over
//! [`Real`] so that the dual-number checks differentiate through them.

use crate::real::Real;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Zero};
use std::collections::BTreeMap;
use std::fmt;

/// A polynomial in named variables: exponent vector -> exact coefficient.
#[derive(Clone, Debug, PartialEq)]
pub struct Poly {
    vars: Vec<String>,
    terms: BTreeMap<Vec<u32>, BigRational>,
    /// `f64` images of the coefficients, for fast evaluation.
    float_terms: Vec<(Vec<u32>, f64)>,
}

/// Why a polynomial string was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("at character {pos}: {reason}")]
pub struct PolyError {
    /// 0-based byte offset into the input.
    pub pos: usize,
    /// What was wrong there.
    pub reason: String,
}

impl Poly {
    /// Parses `text` as a polynomial in `vars` (`+ - *`, `^` with a whole exponent,
    /// parentheses, decimal numbers, and `/` by a number).
    pub fn parse(text: &str, vars: &[&str]) -> Result<Self, PolyError> {
        if text.len() > MAX_TEXT {
            return Err(PolyError {
                pos: MAX_TEXT,
                reason: format!("longer than {MAX_TEXT} characters"),
            });
        }
        let mut p = Parser {
            s: text.as_bytes(),
            i: 0,
            vars,
            depth: 0,
        };
        let terms = p.expr()?;
        p.skip_ws();
        if p.i != p.s.len() {
            return Err(p.err("unexpected character"));
        }
        Ok(Self::from_terms(vars, terms))
    }

    /// The polynomial with these exact terms (zero coefficients dropped).
    pub fn from_terms_exact(vars: &[&str], terms: BTreeMap<Vec<u32>, BigRational>) -> Self {
        Self::from_terms(vars, terms)
    }

    fn from_terms(vars: &[&str], mut terms: BTreeMap<Vec<u32>, BigRational>) -> Self {
        terms.retain(|_, c| !c.is_zero());
        let float_terms = terms.iter().map(|(e, c)| (e.clone(), crate::kernel::rational::to_f64(c))).collect();
        Self {
            vars: vars.iter().map(|v| v.to_string()).collect(),
            terms,
            float_terms,
        }
    }

    /// The variable names, in exponent-vector order.
    pub fn vars(&self) -> &[String] {
        &self.vars
    }

    /// The nonzero terms: exponent vector and exact coefficient.
    pub fn terms(&self) -> &BTreeMap<Vec<u32>, BigRational> {
        &self.terms
    }

    /// Largest total degree (0 for the zero polynomial).
    pub fn degree(&self) -> u32 {
        self.terms.keys().map(|e| e.iter().sum()).max().unwrap_or(0)
    }

    /// Evaluates at `x` (one value per variable).
    pub fn eval<T: Real>(&self, x: &[T]) -> T {
        let mut sum = T::zero();
        for (exps, c) in &self.float_terms {
            let mut term = T::c(*c);
            for (xi, &k) in x.iter().zip(exps) {
                for _ in 0..k {
                    term *= *xi;
                }
            }
            sum += term;
        }
        sum
    }
}

impl fmt::Display for Poly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.terms.is_empty() {
            return write!(f, "0");
        }
        for (k, (exps, c)) in self.terms.iter().rev().enumerate() {
            let neg = c < &BigRational::zero();
            let mag = if neg { -c.clone() } else { c.clone() };
            match (k, neg) {
                (0, true) => write!(f, "-")?,
                (0, false) => {}
                (_, true) => write!(f, " - ")?,
                (_, false) => write!(f, " + ")?,
            }
            let monomial: Vec<String> = exps
                .iter()
                .zip(&self.vars)
                .filter(|(e, _)| **e > 0)
                .map(|(e, v)| if *e == 1 { v.clone() } else { format!("{v}^{e}") })
                .collect();
            if monomial.is_empty() || !mag.is_one() {
                write!(f, "{mag}")?;
                if !monomial.is_empty() {
                    write!(f, "*")?;
                }
            }
            write!(f, "{}", monomial.join("*"))?;
        }
        Ok(())
    }
}

type Terms = BTreeMap<Vec<u32>, BigRational>;

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
    vars: &'a [&'a str],
    depth: usize,
}

/// The longest polynomial text read.
pub const MAX_TEXT: usize = 10_000;
/// How deeply parentheses and signs may nest.
pub const MAX_DEPTH: usize = 64;
/// The largest total degree a polynomial may expand to.
pub const MAX_DEGREE: u32 = 64;
/// The most terms a polynomial (or one product while it is expanded) may have.
pub const MAX_TERMS: usize = 20_000;

fn total_degree(t: &Terms) -> u32 {
    t.keys().map(|e| e.iter().sum::<u32>()).max().unwrap_or(0)
}

impl Parser<'_> {
    /// `a * b`, refused before any work when the product would exceed the size limits.
    fn checked_mul(&self, a: &Terms, b: &Terms) -> Result<Terms, PolyError> {
        if total_degree(a) + total_degree(b) > MAX_DEGREE {
            return Err(self.err(&format!("expands beyond degree {MAX_DEGREE}")));
        }
        if a.len().saturating_mul(b.len()) > 50 * MAX_TERMS {
            return Err(self.err(&format!("expands to more than {MAX_TERMS} terms")));
        }
        let p = mul(a, b);
        if p.len() > MAX_TERMS {
            return Err(self.err(&format!("expands to more than {MAX_TERMS} terms")));
        }
        Ok(p)
    }
    fn enter(&mut self) -> Result<(), PolyError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.err(&format!("nested more than {MAX_DEPTH} deep")));
        }
        Ok(())
    }
    fn err(&self, reason: &str) -> PolyError {
        PolyError {
            pos: self.i,
            reason: reason.to_string(),
        }
    }
    fn skip_ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }
    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.s.get(self.i).copied()
    }
    fn expr(&mut self) -> Result<Terms, PolyError> {
        let mut acc = self.term()?;
        while let Some(op @ (b'+' | b'-')) = self.peek() {
            self.i += 1;
            let rhs = self.term()?;
            acc = add(acc, rhs, if op == b'+' { 1 } else { -1 });
        }
        Ok(acc)
    }
    fn term(&mut self) -> Result<Terms, PolyError> {
        let mut acc = self.unary()?;
        loop {
            match self.peek() {
                Some(b'*') => {
                    self.i += 1;
                    let rhs = self.unary()?;
                    acc = self.checked_mul(&acc, &rhs)?;
                }
                Some(b'/') => {
                    self.i += 1;
                    let at = self.i;
                    let d = self.unary()?;
                    let c = as_constant(&d, self.vars.len()).ok_or(PolyError {
                        pos: at,
                        reason: "can only divide by a number".into(),
                    })?;
                    if c.is_zero() {
                        return Err(PolyError {
                            pos: at,
                            reason: "division by zero".into(),
                        });
                    }
                    for v in acc.values_mut() {
                        *v /= c.clone();
                    }
                }
                _ => return Ok(acc),
            }
        }
    }
    fn unary(&mut self) -> Result<Terms, PolyError> {
        match self.peek() {
            Some(b'-') => {
                self.i += 1;
                self.enter()?;
                let t = self.unary()?;
                self.depth -= 1;
                Ok(add(Terms::new(), t, -1))
            }
            Some(b'+') => {
                self.i += 1;
                self.enter()?;
                let t = self.unary();
                self.depth -= 1;
                t
            }
            _ => self.power(),
        }
    }
    fn power(&mut self) -> Result<Terms, PolyError> {
        let base = self.atom()?;
        if self.peek() == Some(b'^') {
            self.i += 1;
            self.skip_ws();
            let start = self.i;
            while self.i < self.s.len() && self.s[self.i].is_ascii_digit() {
                self.i += 1;
            }
            let k: u32 = std::str::from_utf8(&self.s[start..self.i])
                .ok()
                .and_then(|t| t.parse().ok())
                .filter(|k| *k <= 64)
                .ok_or_else(|| self.err("exponent must be a whole number from 0 to 64"))?;
            if total_degree(&base).saturating_mul(k) > MAX_DEGREE {
                return Err(self.err(&format!("expands beyond degree {MAX_DEGREE}")));
            }
            let mut acc = one(self.vars.len());
            for _ in 0..k {
                acc = self.checked_mul(&acc, &base)?;
            }
            return Ok(acc);
        }
        Ok(base)
    }
    fn atom(&mut self) -> Result<Terms, PolyError> {
        match self.peek() {
            Some(b'(') => {
                self.i += 1;
                self.enter()?;
                let e = self.expr()?;
                self.depth -= 1;
                if self.peek() != Some(b')') {
                    return Err(self.err("expected ')'"));
                }
                self.i += 1;
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == b'.' => self.number(),
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => {
                let start = self.i;
                while self.i < self.s.len() && (self.s[self.i].is_ascii_alphanumeric() || self.s[self.i] == b'_') {
                    self.i += 1;
                }
                let name = std::str::from_utf8(&self.s[start..self.i]).unwrap_or("");
                let k = self.vars.iter().position(|v| *v == name).ok_or(PolyError {
                    pos: start,
                    reason: format!("unknown variable '{name}' (expected one of {})", self.vars.join(", ")),
                })?;
                let mut e = vec![0; self.vars.len()];
                e[k] = 1;
                Ok(Terms::from([(e, BigRational::one())]))
            }
            Some(_) => Err(self.err("expected a number, a variable or '('")),
            None => Err(self.err("unexpected end of polynomial")),
        }
    }
    fn number(&mut self) -> Result<Terms, PolyError> {
        let start = self.i;
        let mut digits = String::new();
        let mut scale: i64 = 0;
        let mut seen_dot = false;
        while self.i < self.s.len() {
            let c = self.s[self.i];
            if c.is_ascii_digit() {
                digits.push(c as char);
                if seen_dot {
                    scale -= 1;
                }
            } else if c == b'.' && !seen_dot {
                seen_dot = true;
            } else {
                break;
            }
            self.i += 1;
        }
        if digits.is_empty() {
            return Err(PolyError {
                pos: start,
                reason: "malformed number".into(),
            });
        }
        if self.i < self.s.len() && (self.s[self.i] == b'e' || self.s[self.i] == b'E') {
            self.i += 1;
            let es = self.i;
            if self.i < self.s.len() && (self.s[self.i] == b'-' || self.s[self.i] == b'+') {
                self.i += 1;
            }
            while self.i < self.s.len() && self.s[self.i].is_ascii_digit() {
                self.i += 1;
            }
            let e: i64 = std::str::from_utf8(&self.s[es..self.i])
                .ok()
                .and_then(|t| t.parse().ok())
                .filter(|e: &i64| e.abs() <= 300)
                .ok_or_else(|| self.err("malformed exponent"))?;
            scale += e;
        }
        let n: BigInt = digits.parse().map_err(|_| self.err("malformed number"))?;
        let ten = BigInt::from(10);
        let value = if scale >= 0 {
            BigRational::from_integer(n * num_traits::pow(ten, scale as usize))
        } else {
            BigRational::new(n, num_traits::pow(ten, (-scale) as usize))
        };
        Ok(Terms::from([(vec![0; self.vars.len()], value)]))
    }
}

fn one(n: usize) -> Terms {
    Terms::from([(vec![0; n], BigRational::one())])
}

fn add(mut a: Terms, b: Terms, sign: i32) -> Terms {
    for (e, c) in b {
        let c = if sign < 0 { -c } else { c };
        let entry = a.entry(e).or_insert_with(BigRational::zero);
        *entry += c;
    }
    a.retain(|_, c| !c.is_zero());
    a
}

fn mul(a: &Terms, b: &Terms) -> Terms {
    let mut out = Terms::new();
    for (ea, ca) in a {
        for (eb, cb) in b {
            let e: Vec<u32> = ea.iter().zip(eb).map(|(x, y)| x + y).collect();
            *out.entry(e).or_insert_with(BigRational::zero) += ca * cb;
        }
    }
    out.retain(|_, c| !c.is_zero());
    out
}

fn as_constant(t: &Terms, n: usize) -> Option<BigRational> {
    match t.len() {
        0 => Some(BigRational::zero()),
        1 => t.get(&vec![0; n]).cloned(),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_evaluates() {
        let p = Poly::parse("-x1^3 + 0.5*x2 - (x1 - 1)^2 / 4", &["x1", "x2"]).unwrap();
        let x = [2.0, 3.0];
        let expected = -8.0 + 1.5 - 0.25;
        assert!((p.eval(&x) - expected).abs() < 1e-15);
        assert_eq!(p.degree(), 3);
    }

    #[test]
    fn decimal_literals_are_exact() {
        let p = Poly::parse("0.1", &["x"]).unwrap();
        let c = p.terms().values().next().unwrap();
        assert_eq!(*c, BigRational::new(1.into(), 10.into()));
    }

    #[test]
    fn rejects_unknown_variable_with_position() {
        let e = Poly::parse("x1 + y", &["x1"]).unwrap_err();
        assert_eq!(e.pos, 5);
        assert!(e.reason.contains("unknown variable 'y'"));
    }

    #[test]
    fn rejects_trailing_garbage_and_bad_exponent() {
        assert!(Poly::parse("x1 x1", &["x1"]).is_err());
        assert!(Poly::parse("x1^-1", &["x1"]).is_err());
        assert!(Poly::parse("x1/x1", &["x1"]).is_err());
        assert!(Poly::parse("", &["x1"]).is_err());
    }

    #[test]
    fn display_round_trips() {
        let p = Poly::parse("3*x1^2*x2 - x2 + 7/2", &["x1", "x2"]).unwrap();
        let q = Poly::parse(&p.to_string(), &["x1", "x2"]).unwrap();
        assert_eq!(p, q);
    }
}
