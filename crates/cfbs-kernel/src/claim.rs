//! Typed claim identifiers: which system, which behavior, which kind of claim and which
//! inner loop. Each serializes to one stable string (`auv/B2/integral-rate/q`,
//! `second_order/switching`) and parses back only from exactly that string.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// The systems the kernel derives claims for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum System {
    /// The second-order example (ch. 2).
    SecondOrder,
    /// The CETUS II AUV (ch. 3-5).
    Auv,
}

impl System {
    /// The stable name (`second_order`, `auv`), as in the gains file's tables.
    pub fn name(self) -> &'static str {
        match self {
            System::SecondOrder => "second_order",
            System::Auv => "auv",
        }
    }

    /// The behaviors this system has.
    pub fn behaviors(self) -> &'static [Behavior] {
        match self {
            System::SecondOrder => &[Behavior::B1, Behavior::B2],
            System::Auv => &[Behavior::B1, Behavior::B2, Behavior::B3],
        }
    }
}

/// A behavior.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Behavior {
    /// B1.
    B1,
    /// B2.
    B2,
    /// B3.
    B3,
}

impl Behavior {
    /// `B1`, `B2`, `B3`.
    pub fn name(self) -> &'static str {
        match self {
            Behavior::B1 => "B1",
            Behavior::B2 => "B2",
            Behavior::B3 => "B3",
        }
    }

    /// 0, 1, 2.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// An AUV inner loop (body velocity or rate) with an integral error.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Loop {
    /// Surge velocity.
    U,
    /// Heave velocity.
    W,
    /// Roll rate.
    P,
    /// Pitch rate.
    Q,
    /// Yaw rate.
    R,
}

impl Loop {
    /// The five loops in the gains' order.
    pub const ALL: [Loop; 5] = [Loop::U, Loop::W, Loop::P, Loop::Q, Loop::R];

    /// `u`, `w`, `p`, `q`, `r`.
    pub fn name(self) -> &'static str {
        ["u", "w", "p", "q", "r"][self.index()]
    }

    /// The loop's position in the gains' arrays.
    pub fn index(self) -> usize {
        self as usize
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
}

impl ClaimKind {
    /// The stable name.
    pub fn name(self) -> &'static str {
        match self {
            ClaimKind::Structure => "structure",
            ClaimKind::IntegralRate => "integral-rate",
            ClaimKind::ErrorRate => "error-rate",
            ClaimKind::Dissipation => "dissipation",
            ClaimKind::Switching => "switching",
            ClaimKind::Zeno => "zeno",
        }
    }

    fn from_name(s: &str) -> Option<Self> {
        [
            ClaimKind::Structure,
            ClaimKind::IntegralRate,
            ClaimKind::ErrorRate,
            ClaimKind::Dissipation,
            ClaimKind::Switching,
            ClaimKind::Zeno,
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

/// A claim's identity. Per-behavior kinds carry a behavior, the AUV's integral rates a loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ClaimId {
    /// The system.
    pub system: System,
    /// The behavior (structure, integral-rate, error-rate).
    pub behavior: Option<Behavior>,
    /// The kind.
    pub kind: ClaimKind,
    /// The inner loop (the AUV's integral-rate claims).
    pub inner: Option<Loop>,
}

impl ClaimId {
    /// A per-behavior claim.
    pub fn of(system: System, behavior: Behavior, kind: ClaimKind) -> Self {
        Self {
            system,
            behavior: Some(behavior),
            kind,
            inner: None,
        }
    }

    /// An AUV integral-loop claim.
    pub fn auv_loop(behavior: Behavior, inner: Loop) -> Self {
        Self {
            system: System::Auv,
            behavior: Some(behavior),
            kind: ClaimKind::IntegralRate,
            inner: Some(inner),
        }
    }

    /// A system-wide claim (switching, zeno).
    pub fn system_wide(system: System, kind: ClaimKind) -> Self {
        Self {
            system,
            behavior: None,
            kind,
            inner: None,
        }
    }
}

impl fmt::Display for ClaimId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.system.name())?;
        if let Some(b) = self.behavior {
            write!(f, "/{}", b.name())?;
        }
        write!(f, "/{}", self.kind.name())?;
        if let Some(l) = self.inner {
            write!(f, "/{}", l.name())?;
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

    /// Reads an id; the result's `to_string()` is exactly `s`, or this fails.
    fn from_str(s: &str) -> Result<Self, BadId> {
        let bad = |why: &str| BadId(format!("{s:?} is not a claim id: {why}"));
        let parts: Vec<&str> = s.split('/').collect();
        let system = match parts.first().copied() {
            Some("auv") => System::Auv,
            Some("second_order") => System::SecondOrder,
            _ => return Err(bad("unknown system")),
        };
        let (behavior, rest) = match parts.get(1).and_then(|b| system.behaviors().iter().find(|x| x.name() == *b)) {
            Some(b) => (Some(*b), &parts[2..]),
            None => (None, &parts[1..]),
        };
        let kind = rest
            .first()
            .and_then(|k| ClaimKind::from_name(k))
            .ok_or_else(|| bad("unknown behavior or kind"))?;
        let inner = match rest.get(1) {
            None => None,
            Some(l) => Some(Loop::ALL.into_iter().find(|x| x.name() == *l).ok_or_else(|| bad("unknown loop"))?),
        };
        let id = ClaimId {
            system,
            behavior,
            kind,
            inner,
        };
        // extra parts, or any spelling but the one form, print differently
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
        ] {
            assert_eq!(s.parse::<ClaimId>().unwrap().to_string(), s);
        }
        for s in [
            "auv/B4/structure",
            "auv/B0/error-rate",
            "second_order/B3/structure",
            "auv/B1/integral-rate/u/extra",
            "auv//zeno",
            "auv/zeno/",
            "AUV/zeno",
            "auv/B1/zeno/x",
        ] {
            assert!(s.parse::<ClaimId>().is_err(), "{s}");
        }
    }
}
