//! What the kernel derives a system's claims from, read from its gains alone: per behavior
//! the exact error structure, its integral loops and the envelope its coefficients are
//! bounded on; how the behaviors' Lyapunov functions meet at a switch; the planner's dwell.
//!
//! A vehicle the kernel was not written for brings a [`Derivation`]: the function from its
//! gains table to its [`SystemClaims`]. That function is the part of the trusted base the
//! vehicle adds (its model's error structure); everything after it (which claims follow,
//! their statements, their exact verdicts, the certificate check) is the kernel's, the same
//! for every system. The kernel knows no vehicle: the built-in systems' derivations are in
//! the `cfbs-derivations` crate and go through the same path.

use crate::claim::Name;
use crate::envelope::{Envelope, Unbounded};
use crate::gains::Dwell;
use crate::margin::BehaviorMargins;
use crate::rational::Q;
use crate::structure::ErrorStructure;
use crate::FieldError;
use serde_json::Value;

/// How the behaviors' `V_i` are tied together at a switch.
#[derive(Clone, Debug, PartialEq)]
pub enum Coupling {
    /// One integral error shared by all behaviors (second-order example), with each
    /// behavior's weight `Ki p2` on it.
    SharedIntegrator {
        /// The integral error's coordinate name in every behavior's structure.
        coordinate: String,
        /// Its entry of `P` per behavior (`Ki p2`).
        weights: Vec<Q>,
    },
    /// One integral error per inner loop, weighted `p2k Kik` in each behavior.
    IntegralWeights {
        /// The integral errors' coordinate names in every behavior's structure.
        coordinates: Vec<String>,
        /// Their entries of `P`, per behavior, per integral error.
        weights: Vec<Vec<Q>>,
    },
}

/// One integral loop `e' = nu`, `nu' = -k nu - ki e` of a behavior.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegralLoop {
    /// The loop's name when the behavior has several (it is part of the claim's id).
    pub name: Option<Name>,
    /// How the claim's statement writes `ki` and `k` (e.g. `Kiu`, `Ku`).
    pub symbols: (String, String),
    /// The integral gain.
    pub ki: Q,
    /// The loop's proportional gain.
    pub k: Q,
}

/// Where a behavior's state-dependent coefficients range.
#[derive(Clone, Debug, PartialEq)]
pub enum Coefficients {
    /// The structure has none: its rate and dissipation claims are about one matrix.
    Constant,
    /// They range over an envelope, stated in words; `Err` when the envelope does not bound
    /// one of them (the claims that need it are then undecided, with the reason).
    Envelope {
        /// The envelope in words (the claims' statements quote it).
        statement: String,
        /// The box of each coefficient.
        envelope: Result<Envelope, Unbounded>,
    },
}

/// One behavior's claims' subjects.
#[derive(Clone, Debug, PartialEq)]
pub struct BehaviorClaims {
    /// The behavior's name.
    pub behavior: Name,
    /// Its compensated-error structure.
    pub structure: ErrorStructure,
    /// Its integral loops.
    pub loops: Vec<IntegralLoop>,
    /// Its coefficients' range.
    pub coefficients: Coefficients,
}

/// Everything a system's claims are derived from.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemClaims {
    /// The system's name (the gains table it was read from).
    pub system: Name,
    /// Its behaviors, in order.
    pub behaviors: Vec<BehaviorClaims>,
    /// How the behaviors' `V_i` meet at a switch (one weight row per behavior).
    pub coupling: Coupling,
    /// The planner's dwell, if the gains give it.
    pub dwell: Option<Dwell>,
}

/// How a system's claims follow from its gains table.
pub trait Derivation: Sync {
    /// The gains file's table the system's gains are in; also the claims' system name.
    fn system(&self) -> &str;

    /// Reads that table (canonical form: every number an exact decimal string) into the
    /// claims' subjects, checking every field; an error's field is the path inside the
    /// gains file (starting with the table's name).
    fn derive(&self, table: &Value) -> Result<SystemClaims, FieldError>;

    /// The saturation margins the table gives, per behavior ([`crate::margin`]): none
    /// unless the system states them (the gains need the vehicle's model for them).
    fn margins(&self, table: &Value) -> Result<Vec<BehaviorMargins>, FieldError> {
        let _ = table;
        Ok(Vec::new())
    }
}

/// Every system of a gain set in canonical form, each read by the derivation of its table:
/// `derivations`' order, one system per table; a table no derivation reads is refused.
pub fn derive_all(canonical: &Value, derivations: &[&dyn Derivation]) -> Result<Vec<SystemClaims>, FieldError> {
    let Value::Object(tables) = canonical else {
        return Err(FieldError::new("(gains file)", "expected a table of systems"));
    };
    let known: Vec<&str> = derivations.iter().map(|d| d.system()).collect();
    if let Some(t) = tables.keys().find(|t| !known.contains(&t.as_str())) {
        return Err(FieldError::new(
            t.as_str(),
            format!("no system of this name is known here (known: {})", known.join(", ")),
        ));
    }
    let out: Vec<SystemClaims> = derivations
        .iter()
        .filter_map(|d| tables.get(d.system()).map(|t| d.derive(t)))
        .collect::<Result<_, _>>()?;
    for s in &out {
        well_formed(s)?;
    }
    if out.is_empty() {
        return Err(FieldError::new(
            "(gains file)",
            format!("needs a table of one of the systems {}", known.join(", ")),
        ));
    }
    for (d, s) in derivations.iter().filter(|d| tables.contains_key(d.system())).zip(&out) {
        if s.system.as_str() != d.system() {
            return Err(FieldError::new(
                d.system(),
                format!("its derivation names the system {:?}", s.system.as_str()),
            ));
        }
    }
    Ok(out)
}

/// Refuses a derivation's output the kernel's checks cannot read: no behavior, a repeated
/// behavior, a structure whose matrices are not all `n x n` over its `n` coordinates, an
/// envelope without one box per coefficient, or a coupling without one weight row per
/// behavior (of one weight per integral error).
pub fn well_formed(s: &SystemClaims) -> Result<(), FieldError> {
    let at = |field: String, why: String| Err(FieldError::new(format!("{}.{field}", s.system), why));
    if s.behaviors.is_empty() {
        return at("(behaviors)".into(), "a system needs at least one behavior".into());
    }
    for (i, b) in s.behaviors.iter().enumerate() {
        if s.behaviors[..i].iter().any(|x| x.behavior == b.behavior) {
            return at(b.behavior.to_string(), "this behavior is derived twice".into());
        }
        let st = &b.structure;
        let n = st.p.len();
        let square = |m: &crate::rational::QMatrix| m.len() == n && m.iter().all(|r| r.len() == n);
        if n == 0 || st.k.len() != n || st.names.len() != n || !square(&st.constant) || !st.sigma.iter().all(|(_, m)| square(m)) {
            return at(
                b.behavior.to_string(),
                format!("its structure is not square over its {n} coordinates (names, p, k, S_0 and every S_j)"),
            );
        }
        if let Coefficients::Envelope { envelope: Ok(env), .. } = &b.coefficients {
            if env.boxes.len() != st.sigma.len() {
                return at(
                    b.behavior.to_string(),
                    format!("{} envelope boxes for {} coefficients", env.boxes.len(), st.sigma.len()),
                );
            }
        }
        if b.loops.len() > 1 && b.loops.iter().any(|l| l.name.is_none()) {
            return at(b.behavior.to_string(), "a behavior with several integral loops names each".into());
        }
    }
    let (coordinates, weights): (Vec<&String>, Vec<Vec<&Q>>) = match &s.coupling {
        Coupling::SharedIntegrator { coordinate, weights } => (vec![coordinate], weights.iter().map(|w| vec![w]).collect()),
        Coupling::IntegralWeights { coordinates, weights } => {
            (coordinates.iter().collect(), weights.iter().map(|r| r.iter().collect()).collect())
        }
    };
    if weights.len() != s.behaviors.len() {
        return at(
            "(coupling)".into(),
            format!("{} weight rows for {} behaviors", weights.len(), s.behaviors.len()),
        );
    }
    // the switching claim's argument reads each weight as the P entry of an integral error
    // that every behavior's V has: the kernel holds the coupling to the structures
    for (b, row) in s.behaviors.iter().zip(&weights) {
        if row.len() != coordinates.len() {
            return at(
                "(coupling)".into(),
                format!("every weight row needs one weight per integral error ({})", coordinates.len()),
            );
        }
        for (c, w) in coordinates.iter().zip(row) {
            let st = &b.structure;
            match st.names.iter().position(|n| n == *c) {
                Some(i) if &&st.p[i] == w => {}
                Some(_) => {
                    return at(
                        format!("{}.{c}", b.behavior),
                        "the coupling's weight is not this coordinate's entry of P".into(),
                    )
                }
                None => {
                    return at(
                        b.behavior.to_string(),
                        format!("its structure has no integral error {c:?}, which the coupling names"),
                    )
                }
            }
        }
    }
    Ok(())
}
