//! Saturation margins: on a behavior's level set `V = 1/2 nu^T P nu <= c`, every command
//! the controller gives an actuator lies within what the actuator delivers.
//!
//! A vehicle's derivation writes each actuator's command as a part that does not depend
//! on the compensated errors, bounded to `[fixed_lo, fixed_hi]` over the set the claim is
//! about (the command filters' limits, the envelope), plus a part `l^T nu` linear in them,
//! with `l^T P^-1 l <= g` over the same set. On `V <= c`, Cauchy-Schwarz gives
//! `|l^T nu| <= sqrt(2 c l^T P^-1 l) <= sqrt(2 c g)`, so the command is within
//! `[lowest, highest]` when `highest - fixed_hi >= sqrt(2 c g)` and
//! `fixed_lo - lowest >= sqrt(2 c g)`: two comparisons of rationals, squared, that this
//! module decides exactly. The bound is not tight, so a command that may pass a limit
//! refutes nothing: the claim is then undecided.

use crate::claim::Name;
use crate::rational::{self, Q};
use num_traits::{Signed, Zero};
use serde_json::{json, Value};

/// One actuator's command on the set a margin claim is about.
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorCommand {
    /// The actuator's name (`T1`).
    pub name: String,
    /// The least and the greatest the actuator delivers.
    pub limits: (Q, Q),
    /// The range of the command's part that does not depend on the compensated errors.
    pub fixed: (Q, Q),
    /// A bound on `l^T P^-1 l` of its part `l^T nu` linear in them.
    pub gain: Q,
}

/// A behavior's margin claim: its level, the set in words, each actuator's command.
#[derive(Clone, Debug, PartialEq)]
pub struct BehaviorMargins {
    /// The behavior.
    pub behavior: Name,
    /// The level `c` of `V <= c`.
    pub level: Q,
    /// What else bounds the commands, in words (filters, envelope).
    pub set: String,
    /// One per actuator.
    pub actuators: Vec<ActuatorCommand>,
}

impl BehaviorMargins {
    /// The objects the claim is about, as a certificate shows them.
    pub fn to_json(&self) -> Value {
        let q = |x: &Q| Value::String(rational::to_string(x));
        json!({
            "level": q(&self.level),
            "set": self.set,
            "actuators": self.actuators.iter().map(|a| json!({
                "name": a.name,
                "limits": [q(&a.limits.0), q(&a.limits.1)],
                "fixed": [q(&a.fixed.0), q(&a.fixed.1)],
                "gain": q(&a.gain),
            })).collect::<Vec<_>>(),
        })
    }
}

/// One actuator's room below its greatest and above its least, less the errors' part.
#[derive(Clone, Debug, PartialEq)]
pub struct Room {
    /// The actuator.
    pub name: String,
    /// `highest - fixed_hi - sqrt(2 c g)`, rounded (for the reader).
    pub above: f64,
    /// `fixed_lo - lowest - sqrt(2 c g)`, rounded.
    pub below: f64,
}

/// `room >= sqrt(s)`, exactly.
fn covers(room: &Q, s: &Q) -> bool {
    !room.is_negative() && room * room >= *s
}

/// The margins of `m`, each actuator's command decided within its limits exactly; `Err`
/// says which actuator may be asked beyond which limit, or what in `m` is not well formed.
pub fn decide(m: &BehaviorMargins) -> Result<Vec<Room>, String> {
    if m.level.is_negative() {
        return Err("the level is negative".into());
    }
    if m.actuators.is_empty() {
        return Err("no actuator".into());
    }
    let two_c = &m.level + &m.level;
    let f = rational::to_f64;
    let mut out = Vec::with_capacity(m.actuators.len());
    for a in &m.actuators {
        let ((lo, hi), (flo, fhi)) = (&a.limits, &a.fixed);
        if lo >= hi || flo > fhi || a.gain.is_negative() {
            return Err(format!(
                "{}: needs least < greatest, a fixed range low <= high and a gain >= 0",
                a.name
            ));
        }
        let s = &two_c * &a.gain;
        let err = f(&s).sqrt();
        if !covers(&(hi - fhi), &s) {
            return Err(format!(
                "{} may be asked up to {:.3} (the fixed part up to {:.3}, the errors' up to {err:.3}), beyond its greatest {:.3}: saturation is not excluded (the bound is not tight, so this refutes nothing)",
                a.name,
                f(fhi) + err,
                f(fhi),
                f(hi)
            ));
        }
        if !covers(&(flo - lo), &s) {
            return Err(format!(
                "{} may be asked down to {:.3} (the fixed part down to {:.3}, the errors' {err:.3} more), beyond its least {:.3}: saturation is not excluded (the bound is not tight, so this refutes nothing)",
                a.name,
                f(flo) - err,
                f(flo),
                f(lo)
            ));
        }
        out.push(Room {
            name: a.name.clone(),
            above: f(hi) - f(fhi) - err,
            below: f(flo) - f(lo) - err,
        });
    }
    Ok(out)
}

/// The proved claim's detail: the least room and where, from [`decide`]'s rooms.
pub fn detail(m: &BehaviorMargins, rooms: &[Room]) -> String {
    let least = rooms
        .iter()
        .flat_map(|r| [(r.above, &r.name, "greatest"), (r.below, &r.name, "least")])
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let (room, name, side) = least.expect("decide refuses no actuator");
    let zero = m.level.is_zero();
    format!(
        "every command of the {} actuators is within its limits on V <= {} ({}): the least room is {room:.3} in the actuator's units ({name}, to its {side}), each room the limit less the fixed part's bound less sqrt(2 c g), compared squared in exact rationals",
        rooms.len(),
        rational::to_string(&m.level),
        if zero { "the compensated errors at zero" } else { "|l^T nu| <= sqrt(2 c g)" },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(n: i64, d: i64) -> Q {
        Q::new(n.into(), d.into())
    }

    fn one(fixed: (Q, Q), gain: Q, level: Q) -> BehaviorMargins {
        BehaviorMargins {
            behavior: Name::new("b").unwrap(),
            level,
            set: "the set".into(),
            actuators: vec![ActuatorCommand {
                name: "T1".into(),
                limits: (q(-40, 1), q(50, 1)),
                fixed,
                gain,
            }],
        }
    }

    #[test]
    fn a_command_is_within_its_limits_only_with_room_for_the_errors_part() {
        // room 10 above and 10 below; sqrt(2 c g) = sqrt(2 * 1/2 * 100) = 10: exactly fits
        let m = one((q(-30, 1), q(40, 1)), q(100, 1), q(1, 2));
        let rooms = decide(&m).unwrap();
        assert_eq!((rooms[0].above, rooms[0].below), (0.0, 0.0));
        assert!(detail(&m, &rooms).contains("T1"));
        // a hair more gain does not
        let over = one((q(-30, 1), q(40, 1)), q(100, 1) + q(1, 1_000_000), q(1, 2));
        let e = decide(&over).unwrap_err();
        assert!(e.contains("T1 may be asked up to") && e.contains("refutes nothing"), "{e}");
        // nor does a fixed part past the least limit, with no error part at all
        let below = one((q(-41, 1), q(0, 1)), q(0, 1), q(0, 1));
        assert!(decide(&below).unwrap_err().contains("down to"));
    }

    #[test]
    fn ill_formed_margins_are_undecided_with_the_reason() {
        assert!(decide(&one((q(1, 1), q(0, 1)), q(0, 1), q(0, 1))).is_err(), "fixed low above high");
        assert!(decide(&one((q(0, 1), q(0, 1)), q(-1, 1), q(0, 1))).is_err(), "a negative gain");
        assert!(decide(&one((q(0, 1), q(0, 1)), q(0, 1), q(-1, 1))).is_err(), "a negative level");
        let mut none = one((q(0, 1), q(0, 1)), q(0, 1), q(0, 1));
        none.actuators.clear();
        assert!(decide(&none).is_err());
        let mut inverted = one((q(0, 1), q(0, 1)), q(0, 1), q(0, 1));
        inverted.actuators[0].limits = (q(1, 1), q(-1, 1));
        assert!(decide(&inverted).is_err());
    }
}
