//! Typed claim identifiers: which system, which behavior, which kind of claim and which
//! inner loop. Each serializes to one stable string (`auv/B2/integral-rate/q`,
//! `second_order/switching`) and parses back only from exactly that string.
//!
//! Systems, behaviors and loops are [`Name`]s, so that a vehicle the kernel was not written
//! for (a [`crate::system::Derivation`]) has claims of its own; which names a gain set
//! actually has is decided by deriving its claims, never by reading a file's ids.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// The longest [`Name`].
pub const MAX_NAME: usize = 32;

/// The name of a system, a behavior or an inner loop: 1 to [`MAX_NAME`] ASCII letters,
/// digits or `_`, starting with a letter, and not the name of a [`ClaimKind`].
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Name(String);

/// Why a text is not a [`Name`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BadName(pub String);

impl fmt::Display for BadName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadName {}

impl Name {
    /// `text` as a name, if it is one.
    pub fn new(text: &str) -> Result<Self, BadName> {
        let ok_start = text.chars().next().is_some_and(|c| c.is_ascii_alphabetic());
        if !ok_start || text.len() > MAX_NAME || !text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(BadName(format!(
                "{text:?} is not a name (1 to {MAX_NAME} ASCII letters, digits or '_', starting with a letter)"
            )));
        }
        if ClaimKind::from_name(text).is_some() {
            return Err(BadName(format!("{text:?} is the name of a claim kind")));
        }
        Ok(Self(text.to_string()))
    }

    /// The name's text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// The kinds of claim.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ClaimKind {
    /// `nu' = (-K + S(sigma)) nu` with `P S + S^T P = 0` (Theorems 1, 3).
    Structure,
    /// An integral loop's quadratic decay rate.
    IntegralRate,
    /// A behavior's whole compensated-error system's decay rate.
    ErrorRate,
    /// A behavior's whole compensated-error system with a disturbance entering every
    /// coordinate: `V' <= -2 alpha V + gamma |d|^2` (input-to-state stability).
    Dissipation,
    /// `V_i` at successive starts non-increasing (Theorems 2, 4).
    Switching,
    /// No Zeno switching under the planner's dwell.
    Zeno,
    /// The behavior's code has the declared structure ([`crate::code`]).
    CodeStructure,
    /// The behavior's code satisfies `V' + W = 0` ([`crate::code`]).
    CodeIdentity,
    /// On the behavior's level set every actuator command is within its limits
    /// ([`crate::margin`]).
    SaturationMargin,
}

impl ClaimKind {
    /// Whether a claim of this kind is about one behavior (else about the whole system).
    pub fn per_behavior(self) -> bool {
        !matches!(self, ClaimKind::Switching | ClaimKind::Zeno)
    }

    /// The stable name.
    pub fn name(self) -> &'static str {
        match self {
            ClaimKind::Structure => "structure",
            ClaimKind::IntegralRate => "integral-rate",
            ClaimKind::ErrorRate => "error-rate",
            ClaimKind::Dissipation => "dissipation",
            ClaimKind::Switching => "switching",
            ClaimKind::Zeno => "zeno",
            ClaimKind::CodeStructure => "code-structure",
            ClaimKind::CodeIdentity => "code-identity",
            ClaimKind::SaturationMargin => "saturation-margin",
        }
    }

    /// The kind named `s`.
    pub fn from_name(s: &str) -> Option<Self> {
        [
            ClaimKind::Structure,
            ClaimKind::IntegralRate,
            ClaimKind::ErrorRate,
            ClaimKind::Dissipation,
            ClaimKind::Switching,
            ClaimKind::Zeno,
            ClaimKind::CodeStructure,
            ClaimKind::CodeIdentity,
            ClaimKind::SaturationMargin,
        ]
        .into_iter()
        .find(|k| k.name() == s)
    }
}

impl fmt::Display for ClaimKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A claim's identity. Per-behavior kinds carry a behavior; an integral-rate claim of a
/// behavior with several integral loops carries the loop.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ClaimId {
    /// The system.
    pub system: Name,
    /// The behavior (the per-behavior kinds).
    pub behavior: Option<Name>,
    /// The kind.
    pub kind: ClaimKind,
    /// The inner loop (integral-rate claims of a behavior with several loops).
    pub inner: Option<Name>,
}

impl ClaimId {
    /// A per-behavior claim.
    pub fn of(system: &Name, behavior: &Name, kind: ClaimKind) -> Self {
        Self {
            system: system.clone(),
            behavior: Some(behavior.clone()),
            kind,
            inner: None,
        }
    }

    /// The integral-rate claim of one of a behavior's loops.
    pub fn integral_loop(system: &Name, behavior: &Name, inner: &Name) -> Self {
        Self {
            inner: Some(inner.clone()),
            ..Self::of(system, behavior, ClaimKind::IntegralRate)
        }
    }

    /// A system-wide claim (switching, zeno).
    pub fn system_wide(system: &Name, kind: ClaimKind) -> Self {
        Self {
            system: system.clone(),
            behavior: None,
            kind,
            inner: None,
        }
    }
}

impl fmt::Display for ClaimId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.system.as_str())?;
        if let Some(b) = &self.behavior {
            write!(f, "/{b}")?;
        }
        write!(f, "/{}", self.kind.name())?;
        if let Some(l) = &self.inner {
            write!(f, "/{l}")?;
        }
        Ok(())
    }
}

/// Why a claim id string was not read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BadId(pub String);

impl fmt::Display for BadId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl FromStr for ClaimId {
    type Err = BadId;

    /// Reads an id of the form `system[/behavior]/kind[/loop]`; the result's `to_string()`
    /// is exactly `s`, or this fails. Whether a gain set has that claim is for the
    /// certificate check to say (it derives the claims).
    fn from_str(s: &str) -> Result<Self, BadId> {
        let bad = |why: &str| BadId(format!("{s:?} is not a claim id: {why}"));
        let name = |t: &str| Name::new(t).map_err(|e| bad(&e.0));
        let parts: Vec<&str> = s.split('/').collect();
        let system = name(parts[0])?;
        let (behavior, rest) = match parts.get(1) {
            Some(p) if ClaimKind::from_name(p).is_none() => (Some(name(p)?), &parts[2..]),
            _ => (None, &parts[1..]),
        };
        let kind = rest
            .first()
            .and_then(|k| ClaimKind::from_name(k))
            .ok_or_else(|| bad("no claim kind"))?;
        if kind.per_behavior() != behavior.is_some() {
            return Err(bad(if kind.per_behavior() {
                "this kind is about a behavior, and none is named"
            } else {
                "this kind is about the whole system, and a behavior is named"
            }));
        }
        let inner = match rest.get(1) {
            None => None,
            Some(_) if kind != ClaimKind::IntegralRate => return Err(bad("only integral-rate claims name a loop")),
            Some(l) => Some(name(l)?),
        };
        if rest.len() > 2 {
            return Err(bad("not in the form system[/behavior]/kind[/loop]"));
        }
        let id = ClaimId {
            system,
            behavior,
            kind,
            inner,
        };
        if id.to_string() != s {
            return Err(bad("not in the form system[/behavior]/kind[/loop]"));
        }
        Ok(id)
    }
}

impl Serialize for ClaimId {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for ClaimId {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip_and_nothing_else_parses() {
        for s in [
            "auv/B2/integral-rate/q",
            "second_order/switching",
            "auv/B3/error-rate",
            "second_order/B1/structure",
            "bluerov2/station/dissipation",
        ] {
            assert_eq!(s.parse::<ClaimId>().unwrap().to_string(), s);
        }
        for s in [
            "auv/B1/integral-rate/u/extra",
            "auv//zeno",
            "auv/zeno/",
            "auv/B1/zeno",
            "auv/zeno/x",
            "auv/B1/structure/u",
            "auv/structure",
            "auv/B-1/structure",
            "1auv/zeno",
            "auv/zeno/zeno",
            "auv/B1",
            "",
        ] {
            assert!(s.parse::<ClaimId>().is_err(), "{s}");
        }
    }

    #[test]
    fn names_are_checked() {
        assert!(Name::new("B1").is_ok());
        for bad in ["", "b/1", "zeno", "structure", "_x", "1b", &"x".repeat(MAX_NAME + 1), "B é"] {
            assert!(Name::new(bad).is_err(), "{bad}");
        }
    }
}
