//! What one evaluation of the code over [`super::exact::Exact`] records: the prime, the
//! fresh indeterminates it drew, the constants it read, the sites where the code read a
//! value to decide (its branches), divisions by zero and functions the proof does not
//! model. Thread-local, so that the scalar stays `Copy`; [`record`] sets one up around an
//! evaluation and returns what it recorded.

use cfbs_kernel::modp;
use std::cell::{Cell, RefCell};
use std::collections::{BTreeMap, HashMap};
use std::panic::Location;

thread_local! {
    static PRIME: Cell<u64> = const { Cell::new(0) };
    static TAPE: RefCell<Option<Tape>> = const { RefCell::new(None) };
}

/// The prime of the evaluation under way (`2^61 - 1` outside one, so that the scalar's
/// arithmetic never divides by 0).
#[inline]
pub fn prime() -> u64 {
    let p = PRIME.with(Cell::get);
    if p == 0 {
        (1 << 61) - 1
    } else {
        p
    }
}

/// A source location of the code: where it read a value, divided, or called a function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub struct Site {
    /// Source file.
    pub file: &'static str,
    /// Line.
    pub line: u32,
    /// Column.
    pub column: u32,
}

impl Site {
    /// Of a caller.
    pub fn of(l: &'static Location<'static>) -> Self {
        Site {
            file: l.file(),
            line: l.line(),
            column: l.column(),
        }
    }
}

impl std::fmt::Display for Site {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// The values the code read at one site to decide, at the proof point.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Reads {
    /// How many times.
    pub count: u64,
    /// The least value read there.
    pub least: f64,
    /// The greatest.
    pub greatest: f64,
}

/// Kinds of fresh indeterminate, by what they stand for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fresh {
    /// The parameter `t` of `(sin x, cos x) = (2t, 1 - t^2) / (1 + t^2)`.
    Angle,
    /// `sqrt x`.
    Sqrt,
    /// `atan2(y, x)`.
    Atan2,
    /// `exp x`.
    Exp,
    /// `ln x`.
    Ln,
    /// `x^n` for a non-integer constant `n`.
    Power,
}

/// What an evaluation recorded.
#[derive(Clone, Debug, Default)]
pub struct Tape {
    /// The prime.
    pub prime: u64,
    state: u64,
    fresh: HashMap<(Fresh, u64, u64), u64>,
    constants: HashMap<u64, Option<u64>>,
    rationals: HashMap<u64, u64>,
    /// Where the code read a value to decide, and what it read.
    pub reads: BTreeMap<Site, Reads>,
    /// Where it divided by a value that is 0 at the point (the point is then drawn again).
    pub zero_divisions: Vec<Site>,
    /// Functions the proof does not model, and where the code called them.
    pub unmodelled: BTreeMap<Site, &'static str>,
    /// Where the code said it approximates (see [`crate::real::Real::approximation`]).
    pub approximations: BTreeMap<Site, &'static str>,
    /// How many fresh indeterminates it drew.
    pub fresh_count: usize,
}

impl Tape {
    /// A uniformly random element of `F_p` (SplitMix64 of the tape's seed and a counter).
    fn draw(&mut self) -> u64 {
        loop {
            self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = self.state;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            x ^= x >> 31;
            // rejection keeps it uniform: 2^64 - (2^64 mod p) values map evenly
            let top = u64::MAX - (u64::MAX % self.prime);
            if x < top {
                return x % self.prime;
            }
        }
    }
}

/// Runs `f` with a fresh tape for prime `p` and seed `seed`; returns its value and the tape.
pub fn record<R>(p: u64, seed: u64, f: impl FnOnce() -> R) -> (R, Tape) {
    let previous = PRIME.with(|c| c.replace(p));
    let outer = TAPE.with(|t| {
        t.borrow_mut().replace(Tape {
            prime: p,
            state: seed,
            ..Tape::default()
        })
    });
    let r = f();
    let tape = TAPE
        .with(|t| std::mem::replace(&mut *t.borrow_mut(), outer))
        .expect("the tape set above");
    PRIME.with(|c| c.set(previous));
    (r, tape)
}

/// A uniformly random element of `F_p` from the tape under way (0 outside one).
pub fn draw() -> u64 {
    TAPE.with(|t| t.borrow_mut().as_mut().map_or(0, Tape::draw))
}

/// The fresh indeterminate of kind `kind` for argument values `key` (the same argument
/// gives the same one), drawn uniformly when first asked for; `accept` may refuse a draw
/// (a parameter at which a formula divides by 0).
pub fn fresh(kind: Fresh, key: (u64, u64), accept: impl Fn(u64) -> bool) -> u64 {
    TAPE.with(|t| {
        let mut t = t.borrow_mut();
        let Some(tape) = t.as_mut() else { return 0 };
        if let Some(&v) = tape.fresh.get(&(kind, key.0, key.1)) {
            return v;
        }
        let mut v = tape.draw();
        while !accept(v) {
            v = tape.draw();
        }
        tape.fresh.insert((kind, key.0, key.1), v);
        tape.fresh_count += 1;
        v
    })
}

/// The field element of constant `x` ([`super::constant::reading`]), cached; `None` for a
/// value that is not finite or whose reading's denominator `p` divides.
pub fn constant(x: f64) -> Option<u64> {
    TAPE.with(|t| {
        let mut t = t.borrow_mut();
        let tape = t.as_mut()?;
        let p = tape.prime;
        *tape.constants.entry(x.to_bits()).or_insert_with(|| {
            let q = super::constant::reading(x)?;
            let r = |n: &num_bigint::BigInt| -> u64 {
                let m = n % num_bigint::BigInt::from(p);
                let m = if m < num_bigint::BigInt::from(0) {
                    m + num_bigint::BigInt::from(p)
                } else {
                    m
                };
                u64::try_from(m).unwrap_or(0)
            };
            modp::inv(r(q.denom()), p).map(|d| modp::mul(r(q.numer()), d, p))
        })
    })
}

/// The field element of the rational `q` that the constant `x` stands for
/// ([`crate::real::Real::exactly`]), cached by `x`; 0 outside an evaluation.
pub fn rational(x: f64, q: &cfbs_kernel::rational::Q) -> u64 {
    TAPE.with(|t| {
        let mut t = t.borrow_mut();
        let Some(tape) = t.as_mut() else { return 0 };
        let p = tape.prime;
        *tape
            .rationals
            .entry(x.to_bits())
            .or_insert_with(|| modp::of_rational(q, p).unwrap_or(0))
    })
}

/// Notes that the code read `value` at `site` to decide.
pub fn read(site: Site, value: f64) {
    TAPE.with(|t| {
        if let Some(tape) = t.borrow_mut().as_mut() {
            let r = tape.reads.entry(site).or_insert(Reads {
                count: 0,
                least: value,
                greatest: value,
            });
            r.count += 1;
            r.least = r.least.min(value);
            r.greatest = r.greatest.max(value);
        }
    });
}

/// Notes a division by a value that is 0 at the point.
pub fn zero_division(site: Site) {
    TAPE.with(|t| {
        if let Some(tape) = t.borrow_mut().as_mut() {
            tape.zero_divisions.push(site);
        }
    });
}

/// Notes a call of a function the proof does not model.
pub fn unmodelled(site: Site, name: &'static str) {
    TAPE.with(|t| {
        if let Some(tape) = t.borrow_mut().as_mut() {
            tape.unmodelled.insert(site, name);
        }
    });
}

/// Notes that the code takes a branch it says approximates.
pub fn approximation(site: Site, what: &'static str) {
    TAPE.with(|t| {
        if let Some(tape) = t.borrow_mut().as_mut() {
            tape.approximations.insert(site, what);
        }
    });
}
