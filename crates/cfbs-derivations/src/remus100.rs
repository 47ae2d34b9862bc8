//! The REMUS 100's gains file (`[remus100]`) and what its claims are derived from: each
//! behavior's compensated-error structure over its three command-filtered chains
//! (proofs/remus100.md, C9), its three integral loops, the envelope of its coefficients as
//! the gains file states it, the switching weights and the dwell. This is the vehicle's
//! part of the trusted base: a [`Derivation`] the kernel calls.

use cfbs_kernel::claim::Name;
use cfbs_kernel::envelope::Envelope;
use cfbs_kernel::gains::{self, Dwell, Filter, Num, RawFilter};
use cfbs_kernel::rational::{self, zeros, Q};
use cfbs_kernel::structure::ErrorStructure;
use cfbs_kernel::system::{BehaviorClaims, Coefficients, Coupling, Derivation, IntegralLoop, SystemClaims};
use cfbs_kernel::FieldError;
use num_traits::{One, Signed, Zero};
use serde::Deserialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// The gains table's name, and the claims' system name.
pub const SYSTEM: &str = "remus100";

/// The chains' states, level by level: the outer states (heading, depth, the sine of
/// pitch), the body rates and surge the actuators drive, and the actuators (rudder, stern
/// planes, propeller). `r`, `delta_r` and `e_r` are the heading chain's; `q`, `delta_s`,
/// `e_q` the depth chain's; `u`, `n`, `e_u` the speed chain's.
pub const COORDINATES: [&str; 9] = ["psi", "z", "zeta", "r", "q", "u", "delta_r", "delta_s", "n"];

/// The velocity level's names, in order (each with its actuator and integral error).
pub const VELOCITY: [&str; 3] = ["r", "q", "u"];

/// The actuators' names, in the velocity level's order.
pub const ACTUATORS: [&str; 3] = ["delta_r", "delta_s", "n"];

/// The behaviors.
pub const BEHAVIORS: [&str; 2] = ["line", "turn"];

/// The name of the coefficient `G_ij`: the acceleration of velocity `i` per unit of
/// actuator `j`.
pub fn effect(i: usize, j: usize) -> String {
    format!("G_{}_{}", VELOCITY[i], ACTUATORS[j])
}

/// The coefficients' names, in the structure's order: the depth chain's `u` (`z' = -u
/// zeta + ...`), `cos(theta) cos(phi)` (`zeta' = ... q`), `T_33 = cos(phi)/cos(theta)`
/// (`psi' = ... r`), and the nine actuator effects `G_ij`.
pub fn coefficient_names() -> Vec<String> {
    let mut names: Vec<String> = ["u", "cos_theta_cos_phi", "T_33"].iter().map(|s| s.to_string()).collect();
    for i in 0..3 {
        for j in 0..3 {
            names.push(effect(i, j));
        }
    }
    names
}

/// One behavior's gains: each coordinate's gain `k` ([`COORDINATES`] order), the integral
/// gains `ki` and the Lyapunov weights `p` (`p_psi = p_z = 1`). Exact (`Q`) for the
/// certificates; the simulator's controller uses the same type over `f64`.
#[derive(Clone, Debug, PartialEq)]
pub struct RemusGains<T = Q> {
    /// `k`.
    pub k: [T; 9],
    /// `ki` (r, q, u).
    pub ki: [T; 3],
    /// `p`.
    pub p: [T; 9],
}

impl<T> RemusGains<T> {
    /// The same gains with `f` applied to each.
    pub fn map<U>(&self, f: impl Fn(&T) -> U) -> RemusGains<U> {
        RemusGains {
            k: self.k.each_ref().map(&f),
            ki: self.ki.each_ref().map(&f),
            p: self.p.each_ref().map(&f),
        }
    }
}

/// `nu' = (-K + S(sigma)) nu` over `nu = [nu_psi, nu_z, nu_zeta, nu_r, nu_q, nu_u,
/// z_delta_r, z_delta_s, z_n, e_r, e_q, e_u]` (C9): each level's compensated error pairs
/// with the next level's through its coefficient (`+sigma` in the lower row, `-sigma
/// p_a/p_b` in the upper, so that `P S` is skew), and each velocity error with its
/// integral error.
pub fn structure(g: &RemusGains<Q>) -> ErrorStructure {
    let n = 12;
    let mut names: Vec<String> = COORDINATES[..6].iter().map(|s| format!("nu_{s}")).collect();
    names.extend(ACTUATORS.iter().map(|s| format!("z_{s}")));
    names.extend(VELOCITY.iter().map(|s| format!("e_{s}")));
    let mut p: Vec<Q> = g.p.to_vec();
    p.extend((0..3).map(|i| &g.p[3 + i] * &g.ki[i]));
    let mut k: Vec<Q> = g.k.to_vec();
    k.extend((0..3).map(|_| Q::zero()));
    let pair = |a: usize, b: usize, v: Q| {
        let mut m = zeros(n, n);
        m[b][a] = -&v * &g.p[a] / &g.p[b];
        m[a][b] = v;
        m
    };
    let mut constant = zeros(n, n);
    for i in 0..3 {
        constant[3 + i][9 + i] = -g.ki[i].clone();
        constant[9 + i][3 + i] = Q::one();
    }
    let names_of = coefficient_names();
    let mut sigma = vec![
        (names_of[0].clone(), pair(1, 2, -Q::one())), // z' = -u zeta + ...
        (names_of[1].clone(), pair(2, 4, Q::one())),  // zeta' = cos(theta) cos(phi) q + ...
        (names_of[2].clone(), pair(0, 3, Q::one())),  // psi' = T_33 r + ...
    ];
    for i in 0..3 {
        for j in 0..3 {
            sigma.push((effect(i, j), pair(3 + i, 6 + j, Q::one())));
        }
    }
    ErrorStructure {
        names,
        p,
        k,
        constant,
        sigma,
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBehavior {
    k: [Num; 9],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFilters {
    outer: [RawFilter; 3],
    velocity: [RawFilter; 3],
    actuator: [RawFilter; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGains {
    ki: [Num; 3],
    weights: [Num; 7],
    line: RawBehavior,
    turn: RawBehavior,
    planner: gains::RawPlanner,
    filters: RawFilters,
    envelope: BTreeMap<String, [Num; 2]>,
}

/// The box each coefficient is stated to stay in: `(lowest, highest)`.
#[derive(Clone, Debug, PartialEq)]
pub struct StatedEnvelope {
    /// By coefficient name, in [`coefficient_names`] order.
    pub boxes: Vec<(String, Q, Q)>,
}

impl StatedEnvelope {
    /// The statement the claims quote.
    pub fn statement(&self) -> String {
        let each: Vec<String> = self
            .boxes
            .iter()
            .map(|(n, lo, hi)| format!("{n} in [{}, {}]", rational::to_string(lo), rational::to_string(hi)))
            .collect();
        format!("as the gains file states it: {}", each.join(", "))
    }

    /// The envelope of `st`'s coefficients.
    pub fn coefficients(&self, st: &ErrorStructure) -> Coefficients {
        let statement = self.statement();
        let box_of = |name: &str| {
            self.boxes
                .iter()
                .find(|(n, _, _)| n == name)
                .map(|(_, lo, hi)| ((lo + hi) / Q::from_integer(2.into()), (hi - lo) / Q::from_integer(2.into())))
        };
        Coefficients::Envelope {
            envelope: Envelope::of(st, &statement, box_of),
            statement,
        }
    }
}

/// The REMUS 100's gains, exact: per behavior (line, turn), the filters, the envelope and
/// the dwell.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactGains {
    /// Line, turn.
    pub behaviors: [RemusGains<Q>; 2],
    /// The outer, velocity and actuator filters, each level in [`COORDINATES`] order (a
    /// `limit` is symmetric: `[-limit, limit]`).
    pub filters: [[Filter; 3]; 3],
    /// The envelope the certificates are about.
    pub envelope: StatedEnvelope,
    /// The planner's dwell.
    pub dwell: Dwell,
}

fn positive<const N: usize>(field: &str, xs: &[Num; N]) -> Result<[Q; N], FieldError> {
    gains::positive_all(&format!("{SYSTEM}.{field}"), xs)
}

fn envelope(raw: &BTreeMap<String, [Num; 2]>) -> Result<StatedEnvelope, FieldError> {
    let names = coefficient_names();
    if let Some(other) = raw.keys().find(|k| !names.contains(k)) {
        return Err(FieldError::new(
            format!("{SYSTEM}.envelope.{other}"),
            format!("unknown coefficient (expected {})", names.join(", ")),
        ));
    }
    let boxes = names
        .iter()
        .map(|n| {
            let field = format!("{SYSTEM}.envelope.{n}");
            let [lo, hi] = raw
                .get(n)
                .ok_or_else(|| FieldError::new(&field, "missing: give [lowest, highest]"))?;
            if lo.0 > hi.0 {
                return Err(FieldError::new(
                    field,
                    format!(
                        "lowest {} is above highest {}",
                        rational::to_string(&lo.0),
                        rational::to_string(&hi.0)
                    ),
                ));
            }
            Ok((n.clone(), lo.0.clone(), hi.0.clone()))
        })
        .collect::<Result<_, _>>()?;
    let env = StatedEnvelope { boxes };
    // the inversions divide by u, cos(theta) cos(phi) and T_33: each box keeps its sign
    for (n, lo, hi) in env.boxes.iter().filter(|(n, _, _)| DIVISORS.contains(&n.as_str())) {
        if !lo.is_positive() {
            return Err(FieldError::new(
                format!("{SYSTEM}.envelope.{n}"),
                format!(
                    "must be > 0 over its box (the controller divides by it), got [{}, {}]",
                    rational::to_string(lo),
                    rational::to_string(hi)
                ),
            ));
        }
    }
    effect_invertible(&env)?;
    Ok(env)
}

/// The coefficients the controller divides by (C2-C4).
const DIVISORS: [&str; 3] = ["u", "cos_theta_cos_phi", "T_33"];

/// `G`, which the controller inverts (C5), is invertible at every point of its box: its
/// determinant is affine in each entry, so over the box it is least and greatest at the
/// 2^9 corners, and it must have one strict sign at all of them (exactly).
fn effect_invertible(env: &StatedEnvelope) -> Result<(), FieldError> {
    let bounds: Vec<(&Q, &Q)> = (0..3)
        .flat_map(|i| (0..3).map(move |j| effect(i, j)))
        .map(|n| {
            let (_, lo, hi) = env.boxes.iter().find(|(m, _, _)| *m == n).expect("every coefficient has its box");
            (lo, hi)
        })
        .collect();
    let det = |corner: usize| {
        let g = |i: usize, j: usize| {
            let (lo, hi) = bounds[3 * i + j];
            if corner >> (3 * i + j) & 1 == 0 {
                lo
            } else {
                hi
            }
        };
        g(0, 0) * (g(1, 1) * g(2, 2) - g(1, 2) * g(2, 1)) - g(0, 1) * (g(1, 0) * g(2, 2) - g(1, 2) * g(2, 0))
            + g(0, 2) * (g(1, 0) * g(2, 1) - g(1, 1) * g(2, 0))
    };
    let signs: Vec<Q> = (0..1usize << 9).map(det).collect();
    if signs.iter().all(Q::is_positive) || signs.iter().all(Q::is_negative) {
        Ok(())
    } else {
        Err(FieldError::new(
            format!("{SYSTEM}.envelope"),
            "the boxes of G_r_delta_r .. G_u_n admit a singular G (its determinant is not of one strict sign at every corner of the box), which the controller inverts",
        ))
    }
}

impl ExactGains {
    /// Reads the `[remus100]` table (canonical form), every gain and filter parameter > 0.
    pub fn read(table: &Value) -> Result<Self, FieldError> {
        let raw: RawGains = crate::table::read(SYSTEM, table)?;
        let ki = positive("ki", &raw.ki)?;
        let w = positive("weights", &raw.weights)?;
        let p: [Q; 9] = std::array::from_fn(|i| if i < 2 { Q::one() } else { w[i - 2].clone() });
        let behavior = |name: &str, b: &RawBehavior| -> Result<RemusGains<Q>, FieldError> {
            Ok(RemusGains {
                k: positive(&format!("{name}.k"), &b.k)?,
                ki: ki.clone(),
                p: p.clone(),
            })
        };
        let filters = |name: &str, fs: &[RawFilter; 3]| -> Result<[Filter; 3], FieldError> {
            let v: Vec<_> = fs
                .iter()
                .enumerate()
                .map(|(k, f)| gains::filter(&format!("{SYSTEM}.filters.{name}[{k}]"), f))
                .collect::<Result<_, _>>()?;
            Ok(std::array::from_fn(|k| v[k].clone()))
        };
        let dwell = gains::dwell(&format!("{SYSTEM}.planner"), &Some(raw.planner))?.expect("the planner is given");
        let [r, q, u] = filters("velocity", &raw.filters.velocity)?;
        let turn = |k: usize, f| crate::units::turn_rate(&format!("{SYSTEM}.filters.velocity[{k}]"), f);
        Ok(ExactGains {
            behaviors: [behavior("line", &raw.line)?, behavior("turn", &raw.turn)?],
            filters: [
                filters("outer", &raw.filters.outer)?,
                [turn(0, r)?, turn(1, q)?, u],
                filters("actuator", &raw.filters.actuator)?,
            ],
            envelope: envelope(&raw.envelope)?,
            dwell,
        })
    }

    /// The `[remus100]` table of a gains file's text.
    pub fn parse(text: &str) -> Result<Self, FieldError> {
        let canonical = gains::canonical_toml(text)?;
        Self::read(canonical.get(SYSTEM).ok_or_else(|| FieldError::new(SYSTEM, "missing"))?)
    }
}

/// How the REMUS 100's claims follow from its `[remus100]` gains table.
pub struct Claims;

impl Derivation for Claims {
    fn system(&self) -> &str {
        SYSTEM
    }

    fn derive(&self, table: &Value) -> Result<SystemClaims, FieldError> {
        let g = ExactGains::read(table)?;
        let name = |s: &str| Name::new(s).expect("a name");
        let behaviors = g
            .behaviors
            .iter()
            .zip(BEHAVIORS)
            .map(|(b, n)| {
                let st = structure(b);
                BehaviorClaims {
                    behavior: name(n),
                    loops: VELOCITY
                        .iter()
                        .enumerate()
                        .map(|(i, l)| IntegralLoop {
                            name: Some(name(l)),
                            symbols: (format!("Ki{l}"), format!("K{l}")),
                            ki: b.ki[i].clone(),
                            k: b.k[3 + i].clone(),
                        })
                        .collect(),
                    coefficients: g.envelope.coefficients(&st),
                    structure: st,
                }
            })
            .collect();
        Ok(SystemClaims {
            system: name(SYSTEM),
            behaviors,
            coupling: Coupling::IntegralWeights {
                coordinates: VELOCITY.iter().map(|l| format!("e_{l}")).collect(),
                weights: g
                    .behaviors
                    .iter()
                    .map(|b| (0..3).map(|i| &b.p[3 + i] * &b.ki[i]).collect())
                    .collect(),
            },
            dwell: Some(g.dwell),
        })
    }
}
