//! Claims proved through the code: the evidence a certificate carries for them and what the
//! kernel re-checks of it, exactly, without running the vehicle's code.
//!
//! cfbs's `proof` evaluates a behavior's closed-loop code over the prime field `F_p` at
//! random points (the state's entries, and fresh indeterminates for the sines, cosines and
//! roots it takes), on the path the code takes at a proof point, and records at each point
//! the code's own `nu`, `nu'` (along the field), `sigma`, `V`, `V'` and `W`, with a bound
//! `d` on the degree of the numerators tested. Two claims follow, each about the behavior's
//! structure as the gains give it ([`crate::statement`]):
//! - **code-structure**: `nu' = (-K + S_0 + sum_j sigma_j S_j) nu` and `V = 1/2 nu^T P nu`;
//! - **code-identity**: `V' + W = 0`, with `V' = nu^T P nu'` (the declared `V` along the
//!   code's `nu'`).
//!
//! The kernel checks: `p` is a prime in `[2^61, 2^62)` (Miller-Rabin with twelve bases,
//! deterministic there); every number is below `p`; each point has the structure's
//! dimensions and a nonzero `nu`, and no two points are equal; each identity holds modulo
//! `p` at every point (with the structure's exact entries); and `(d / p)^k`, the probability
//! that a false claim passes `k` independent uniform points (Schwartz-Zippel), is at most
//! [`MAX_FAILURE_PROBABILITY`]. It trusts that the values are the code's at points drawn
//! uniformly and that `d` bounds the degrees: the kernel has no code to run, and `cfbs
//! check` re-derives them by running it.

use crate::modp;
use crate::structure::ErrorStructure;
use crate::{FieldError, NotShown};
use serde_json::{json, Value};

/// Fewest points a claim rests on.
pub const MIN_POINTS: usize = 2;

/// Most points a certificate may list (a bound on the work a hostile file can ask for).
pub const MAX_POINTS: usize = 16;

/// Most decision sites listed.
pub const MAX_SITES: usize = 512;

/// Largest probability that a false claim passes every point, for the claim to be proved.
pub const MAX_FAILURE_PROBABILITY: f64 = 1e-18;

/// The code's values at one point, modulo the prime (each the code's own, at the point).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct PointValues {
    /// `nu`.
    pub nu: Vec<u64>,
    /// `nu'` along the field.
    pub nu_dot: Vec<u64>,
    /// `sigma`.
    pub sigma: Vec<u64>,
    /// `V`.
    pub v: u64,
    /// `V'` along the field.
    pub v_dot: u64,
    /// `W`.
    pub w: u64,
}

/// The evidence of a claim proved through the code.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CodeEvidence {
    /// The prime.
    pub prime: u64,
    /// A bound on the total degree of every numerator tested.
    pub degree: u64,
    /// The values at each point.
    pub points: Vec<PointValues>,
    /// Where the code decided its branches at the proof point, as the prover recorded them:
    /// the side conditions of the claim.
    pub decisions: Vec<String>,
}

fn text(x: u64) -> Value {
    Value::String(x.to_string())
}

fn texts(v: &[u64]) -> Value {
    Value::Array(v.iter().map(|x| text(*x)).collect())
}

impl CodeEvidence {
    /// As a certificate writes it (field elements as decimal text).
    pub fn to_json(&self) -> Value {
        json!({
            "prime": text(self.prime),
            "degree": text(self.degree),
            "points": self.points.iter().map(|p| json!({
                "nu": texts(&p.nu), "nu_dot": texts(&p.nu_dot), "sigma": texts(&p.sigma),
                "v": text(p.v), "v_dot": text(p.v_dot), "w": text(p.w),
            })).collect::<Vec<_>>(),
            "decisions": self.decisions,
        })
    }

    /// Reads it for a behavior of structure `st`: exactly its keys, every number a decimal
    /// below the prime, each vector of the structure's length, at most [`MAX_POINTS`].
    pub fn from_json(obj: &serde_json::Map<String, Value>, st: &ErrorStructure) -> Result<CodeEvidence, FieldError> {
        const KEYS: [&str; 4] = ["prime", "degree", "points", "decisions"];
        if let Some(k) = obj.keys().find(|k| !KEYS.contains(&k.as_str())) {
            return Err(FieldError::new(
                format!("evidence.{k}"),
                format!("not a key of this kind of claim, which takes {}", KEYS.join(", ")),
            ));
        }
        let get = |k: &str| obj.get(k).ok_or_else(|| FieldError::new(format!("evidence.{k}"), "missing"));
        let number = |v: &Value, field: &str| -> Result<u64, FieldError> {
            let s = v
                .as_str()
                .ok_or_else(|| FieldError::new(field, "must be a decimal integer as text"))?;
            if s.is_empty() || s.len() > 20 || !s.bytes().all(|b| b.is_ascii_digit()) {
                return Err(FieldError::new(field, "must be a decimal integer below 2^64 as text"));
            }
            s.parse().map_err(|_| FieldError::new(field, "must be below 2^64"))
        };
        let prime = number(get("prime")?, "evidence.prime")?;
        let degree = number(get("degree")?, "evidence.degree")?;
        let element = |v: &Value, field: &str| -> Result<u64, FieldError> {
            let x = number(v, field)?;
            if x >= prime {
                return Err(FieldError::new(field, "must be below the prime"));
            }
            Ok(x)
        };
        let vector = |v: Option<&Value>, field: &str, len: usize| -> Result<Vec<u64>, FieldError> {
            let a = v
                .and_then(Value::as_array)
                .ok_or_else(|| FieldError::new(field, "must be a list"))?;
            if a.len() != len {
                return Err(FieldError::new(
                    field,
                    format!("must have {len} entries (the structure's), has {}", a.len()),
                ));
            }
            a.iter().enumerate().map(|(i, x)| element(x, &format!("{field}[{i}]"))).collect()
        };
        let list = get("points")?
            .as_array()
            .ok_or_else(|| FieldError::new("evidence.points", "must be a list"))?;
        if list.len() > MAX_POINTS {
            return Err(FieldError::new("evidence.points", format!("at most {MAX_POINTS} points")));
        }
        let (n, m) = (st.names.len(), st.sigma.len());
        let mut points = Vec::with_capacity(list.len());
        for (k, p) in list.iter().enumerate() {
            let f = format!("evidence.points[{k}]");
            let o = p.as_object().ok_or_else(|| FieldError::new(&f, "must be an object"))?;
            const POINT: [&str; 6] = ["nu", "nu_dot", "sigma", "v", "v_dot", "w"];
            if let Some(key) = o.keys().find(|key| !POINT.contains(&key.as_str())) {
                return Err(FieldError::new(format!("{f}.{key}"), "not a key of a point"));
            }
            let scalar = |key: &str| {
                element(
                    o.get(key).ok_or_else(|| FieldError::new(format!("{f}.{key}"), "missing"))?,
                    &format!("{f}.{key}"),
                )
            };
            points.push(PointValues {
                nu: vector(o.get("nu"), &format!("{f}.nu"), n)?,
                nu_dot: vector(o.get("nu_dot"), &format!("{f}.nu_dot"), n)?,
                sigma: vector(o.get("sigma"), &format!("{f}.sigma"), m)?,
                v: scalar("v")?,
                v_dot: scalar("v_dot")?,
                w: scalar("w")?,
            });
        }
        let sites = get("decisions")?
            .as_array()
            .ok_or_else(|| FieldError::new("evidence.decisions", "must be a list"))?;
        if sites.len() > MAX_SITES {
            return Err(FieldError::new("evidence.decisions", format!("at most {MAX_SITES} sites")));
        }
        let decisions = sites
            .iter()
            .enumerate()
            .map(|(i, s)| match s.as_str() {
                Some(t) if t.len() <= 300 => Ok(t.to_string()),
                _ => Err(FieldError::new(
                    format!("evidence.decisions[{i}]"),
                    "must be a text of at most 300 bytes",
                )),
            })
            .collect::<Result<_, _>>()?;
        Ok(CodeEvidence {
            prime,
            degree,
            points,
            decisions,
        })
    }
}

/// The structure's entries modulo the prime (`-K + S_0`, each `S_j`, the diagonal of `P`)
/// and the failure probability.
type Parts = (Vec<Vec<u64>>, Vec<Vec<Vec<u64>>>, Vec<u64>, f64);

/// A code claim's verdict from its evidence: undecided where the evidence cannot decide it
/// (the prime, the number of points, a degenerate or repeated point, the failure
/// probability), refuted where the code's values at a point break the identity, proved
/// where they satisfy it at every point. The text says which and why.
pub fn verdict(st: &ErrorStructure, ev: &CodeEvidence, identity: bool) -> Decided {
    let parts = match common(st, ev) {
        Err(e) => return Decided::Undecided(e.reason),
        Ok(parts) => parts,
    };
    let checked = if identity {
        check_identity(ev, parts)
    } else {
        check_structure(st, ev, parts)
    };
    match checked {
        Ok(d) => Decided::Proved(d),
        Err(e) => Decided::Refuted(e.reason),
    }
}

/// A code claim's verdict ([`verdict`]), each with its text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Decided {
    /// Every point satisfies it.
    Proved(String),
    /// The code's values at a point break it.
    Refuted(String),
    /// The evidence cannot decide it.
    Undecided(String),
}

/// What both claims need: the prime, the points, the failure probability.
fn common(st: &ErrorStructure, ev: &CodeEvidence) -> Result<Parts, NotShown> {
    let p = ev.prime;
    if !(1u64 << 61..1u64 << 62).contains(&p) || !modp::is_prime(p) {
        return Err(NotShown::new(format!("{p} is not a prime in [2^61, 2^62)")));
    }
    if ev.points.len() < MIN_POINTS {
        return Err(NotShown::new(format!(
            "{} points; a claim rests on at least {MIN_POINTS}",
            ev.points.len()
        )));
    }
    for (k, a) in ev.points.iter().enumerate() {
        if a.nu.iter().all(|x| *x == 0) {
            return Err(NotShown::new(format!(
                "point {k}: nu is 0 there, which no uniform draw gives but with probability 1/p^n"
            )));
        }
        if ev.points[..k].iter().any(|b| b == a) {
            return Err(NotShown::new(format!("point {k} repeats an earlier one")));
        }
    }
    let ratio = (ev.degree as f64 / p as f64) * (1.0 + 1e-12);
    let probability = ratio.min(1.0).powi(ev.points.len() as i32);
    if probability > MAX_FAILURE_PROBABILITY {
        return Err(NotShown::new(format!(
            "(d / p)^k = ({} / {p})^{} = {probability:.1e} exceeds {MAX_FAILURE_PROBABILITY:.0e}",
            ev.degree,
            ev.points.len()
        )));
    }
    let q =
        |x: &crate::rational::Q| modp::of_rational(x, p).ok_or_else(|| NotShown::new("the prime divides a denominator of the structure"));
    let n = st.names.len();
    let mut base = vec![vec![0; n]; n];
    for (i, row) in base.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = q(&st.constant[i][j])?;
        }
        row[i] = modp::sub(row[i], q(&st.k[i])?, p);
    }
    let sigma = st
        .sigma
        .iter()
        .map(|(_, m)| {
            m.iter()
                .map(|r| r.iter().map(q).collect::<Result<Vec<_>, _>>())
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let pd = st.p.iter().map(q).collect::<Result<Vec<_>, _>>()?;
    Ok((base, sigma, pd, probability))
}

fn decided(ev: &CodeEvidence) -> String {
    if ev.decisions.is_empty() {
        "the code decides no branch on the way".into()
    } else {
        format!("where the code decides as at its proof point at {}", ev.decisions.join("; "))
    }
}

/// The code-structure claim: `Ok` with the detail when every point satisfies `nu' = A(sigma) nu` and `V = 1/2 nu^T P nu` modulo the prime.
fn check_structure(st: &ErrorStructure, ev: &CodeEvidence, parts: Parts) -> Result<String, NotShown> {
    let (base, sigma, pd, probability) = parts;
    let p = ev.prime;
    let half = modp::inv(2, p).expect("p is odd");
    for (k, pt) in ev.points.iter().enumerate() {
        for (i, row) in base.iter().enumerate() {
            let mut acc = 0;
            for (j, b) in row.iter().enumerate() {
                let coef = sigma
                    .iter()
                    .zip(&pt.sigma)
                    .fold(*b, |c, (s, x)| modp::add(c, modp::mul(s[i][j], *x, p), p));
                acc = modp::add(acc, modp::mul(coef, pt.nu[j], p), p);
            }
            if acc != pt.nu_dot[i] {
                return Err(NotShown::new(format!(
                    "at point {k}, the code's {}' is not the declared row of (-K + S(sigma)) nu",
                    st.names[i]
                )));
            }
        }
        let v = pd.iter().zip(&pt.nu).fold(0, |a, (pi, x)| {
            modp::add(a, modp::mul(modp::mul(*pi, half, p), modp::mul(*x, *x, p), p), p)
        });
        if v != pt.v {
            return Err(NotShown::new(format!("at point {k}, the code's V is not 1/2 nu^T P nu")));
        }
    }
    Ok(format!(
        "the code's nu' = (-K + S(sigma)) nu and V = 1/2 nu^T P nu hold modulo p = {p} at {} points, {}; a false claim passes them with probability at most (d/p)^k = {probability:.1e} (d = {})",
        ev.points.len(),
        decided(ev),
        ev.degree
    ))
}

/// The code-identity claim: `Ok` with the detail when every point has
/// `V' + W = 0` and `V' = nu^T P nu'` modulo the prime.
fn check_identity(ev: &CodeEvidence, parts: Parts) -> Result<String, NotShown> {
    let (_, _, pd, probability) = parts;
    let p = ev.prime;
    for (k, pt) in ev.points.iter().enumerate() {
        if modp::add(pt.v_dot, pt.w, p) != 0 {
            return Err(NotShown::new(format!("at point {k}, V' + W is not 0")));
        }
        let along = pd
            .iter()
            .zip(pt.nu.iter().zip(&pt.nu_dot))
            .fold(0, |a, (pi, (x, d))| modp::add(a, modp::mul(*pi, modp::mul(*x, *d, p), p), p));
        if along != pt.v_dot {
            return Err(NotShown::new(format!("at point {k}, V' is not nu^T P nu' of the declared P")));
        }
    }
    Ok(format!(
        "the code's V' + W = 0, with V' = nu^T P nu', holds modulo p = {p} at {} points, {}; a false claim passes them with probability at most (d/p)^k = {probability:.1e} (d = {})",
        ev.points.len(),
        decided(ev),
        ev.degree
    ))
}
