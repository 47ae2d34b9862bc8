//! The BlueROV2's gains file (`[bluerov2]`) and what its claims are derived from: each
//! behavior's compensated-error structure (proofs/bluerov2.md, R15), its six integral
//! loops, the envelope of its coefficients, the switching weights and the dwell. This is
//! the vehicle's part of the trusted base: a [`Derivation`] the kernel calls.

pub mod margins;
pub mod vehicle;

use cfbs_kernel::claim::Name;
use cfbs_kernel::envelope::Envelope;
use cfbs_kernel::gains::{self, Dwell, Filter, Num, RawFilter};
use cfbs_kernel::rational::{zeros, Q};
use cfbs_kernel::structure::ErrorStructure;
use cfbs_kernel::system::{BehaviorClaims, Coefficients, Coupling, Derivation, IntegralLoop, SystemClaims};
use cfbs_kernel::FieldError;
use num_traits::{One, Zero};
use serde::Deserialize;
use serde_json::Value;

/// The gains table's name, and the claims' system name.
pub const SYSTEM: &str = "bluerov2";

/// The entries `(i, j)` of `T(Theta)` that vary with the attitude (`T_11 = 1`,
/// `T_21 = T_31 = 0` are constant), in the order of the structure's coefficients.
pub const ANGULAR_COEFFICIENTS: [(usize, usize); 6] = [(0, 1), (0, 2), (1, 1), (1, 2), (2, 1), (2, 2)];

/// The envelope in words.
pub const ENVELOPE: &str =
    "|roll|, |pitch| <= 30 deg (sin 30 = 1/2, cos 30 >= 866/1000, tan 30 <= 5774/10000, 1/cos 30 <= 11548/10000), any heading";

const INNER: [&str; 6] = ["u", "v", "w", "p", "q", "r"];

/// One behavior's gains: pose-loop `K1`, velocity-loop `K2`, integral `Ki` and the
/// Lyapunov weights `p2` (each in the order x, y, z, phi, theta, psi / u, v, w, p, q, r).
/// Exact (`Q`) for the certificates; the simulator's controller uses the same type over
/// `f64`.
#[derive(Clone, Debug, PartialEq)]
pub struct RovGains<T = Q> {
    /// `K1`.
    pub k1: [T; 6],
    /// `K2`.
    pub k2: [T; 6],
    /// `Ki`.
    pub ki: [T; 6],
    /// `p2`.
    pub p2: [T; 6],
}

impl<T> RovGains<T> {
    /// The same gains with `f` applied to each.
    pub fn map<U>(&self, f: impl Fn(&T) -> U) -> RovGains<U> {
        RovGains {
            k1: self.k1.each_ref().map(&f),
            k2: self.k2.each_ref().map(&f),
            ki: self.ki.each_ref().map(&f),
            p2: self.p2.each_ref().map(&f),
        }
    }
}
const OUTER: [&str; 6] = ["x", "y", "z", "phi", "theta", "psi"];

fn q(n: i64, d: i64) -> Q {
    Q::new(n.into(), d.into())
}

/// `nu' = (-K + S(sigma)) nu` over `nu = [nub (6), z2 (6), e (6)]` (R15): `S` pairs each
/// pose error with each velocity error through `J = diag(R, T)` (`+J` in the pose rows,
/// `-P2^-1 J^T` in the velocity rows) and each velocity error with its integral error.
pub fn structure(g: &RovGains<Q>) -> ErrorStructure {
    let n = 18;
    let mut names: Vec<String> = OUTER.iter().map(|s| format!("nu_{s}")).collect();
    names.extend(INNER.iter().map(|s| format!("nu_{s}")));
    names.extend(INNER.iter().map(|s| format!("e_{s}")));
    let mut p = vec![Q::one(); 6];
    p.extend(g.p2.iter().cloned());
    p.extend((0..6).map(|k| &g.p2[k] * &g.ki[k]));
    let mut k: Vec<Q> = g.k1.iter().chain(&g.k2).cloned().collect();
    k.extend((0..6).map(|_| Q::zero()));
    // a J entry coupling pose error `a` with velocity error `b`
    let pair = |m: &mut Vec<Vec<Q>>, a: usize, b: usize, v: &Q| {
        m[a][6 + b] = v.clone();
        m[6 + b][a] = -v / &g.p2[b];
    };
    let mut constant = zeros(n, n);
    for kk in 0..6 {
        constant[6 + kk][12 + kk] = -g.ki[kk].clone();
        constant[12 + kk][6 + kk] = Q::one();
    }
    pair(&mut constant, 3, 3, &Q::one()); // T_11 = 1
    let mut sigma = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            let mut m = zeros(n, n);
            pair(&mut m, i, j, &Q::one());
            sigma.push((format!("R_{}{}", i + 1, j + 1), m));
        }
    }
    for (i, j) in ANGULAR_COEFFICIENTS {
        let mut m = zeros(n, n);
        pair(&mut m, 3 + i, 3 + j, &Q::one());
        sigma.push((format!("T_{}{}", i + 1, j + 1), m));
    }
    ErrorStructure {
        names,
        p,
        k,
        constant,
        sigma,
    }
}

/// The box of each coefficient on the envelope ([`ENVELOPE`]), by name.
fn coefficient_box(name: &str) -> Option<(Q, Q)> {
    let interval = |lo: Q, hi: Q| ((&lo + &hi) / q(2, 1), (&hi - &lo) / q(2, 1));
    let sym = |r: Q| (Q::zero(), r);
    let (half, cos_min, tan_max, sec_max) = (q(1, 2), q(866, 1000), q(5774, 10000), q(11548, 10000));
    Some(match name {
        // rows of R are unit vectors; R_31 = -sin(theta), R_32 = cos(theta) sin(phi), R_33 = cos(theta) cos(phi)
        "R_11" | "R_12" | "R_13" | "R_21" | "R_22" | "R_23" => sym(Q::one()),
        "R_31" | "R_32" => sym(half),
        "R_33" => interval(q(3, 4), Q::one()),
        // T_12 = sin(phi) tan(theta), T_13 = cos(phi) tan(theta), T_22 = cos(phi),
        // T_23 = -sin(phi), T_32 = sin(phi)/cos(theta), T_33 = cos(phi)/cos(theta)
        "T_12" => sym(&half * &tan_max),
        "T_13" => sym(tan_max),
        "T_22" => interval(cos_min, Q::one()),
        "T_23" => sym(half),
        "T_32" => sym(&half * &sec_max),
        "T_33" => interval(cos_min, sec_max),
        _ => return None,
    })
}

/// The envelope of `st`'s coefficients (every one of [`structure`]'s is bounded).
pub fn envelope(st: &ErrorStructure) -> Coefficients {
    Coefficients::Envelope {
        statement: ENVELOPE.into(),
        envelope: Envelope::of(st, ENVELOPE, coefficient_box),
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBehavior {
    k1: [Num; 6],
    k2: [Num; 6],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFilters {
    pose: [RawFilter; 6],
    velocity: [RawFilter; 6],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGains {
    ki: [Num; 6],
    p2: [Num; 6],
    station: RawBehavior,
    track: RawBehavior,
    planner: gains::RawPlanner,
    filters: RawFilters,
    #[serde(default)]
    saturation: Option<RawSaturation>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSaturation {
    level: Num,
    #[serde(default)]
    vehicle: Option<Value>,
}

/// `[bluerov2.saturation]`: the level of the saturation margins' claims and the vehicle
/// they are about (a vehicle file's tables, which `cfbs certify --vehicle` writes in).
#[derive(Clone, Debug, PartialEq)]
pub struct Saturation {
    /// The level `c` of `V <= c`.
    pub level: Q,
    /// The vehicle, when the gains carry one (the claims are derived only then).
    pub vehicle: Option<vehicle::ExactVehicle>,
}

/// The BlueROV2's gains, exact: per behavior (station, track), the filters and the dwell.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactGains {
    /// Station keeping, trajectory tracking.
    pub behaviors: [RovGains<Q>; 2],
    /// The pose and velocity filters (a `limit` is symmetric: `[-limit, limit]`).
    pub filters: [[Filter; 6]; 2],
    /// The planner's dwell.
    pub dwell: Dwell,
    /// The saturation margins' level and vehicle, if stated.
    pub saturation: Option<Saturation>,
}

fn positive6(field: &str, xs: &[Num; 6]) -> Result<[Q; 6], FieldError> {
    gains::positive_all(&format!("{SYSTEM}.{field}"), xs)
}

impl ExactGains {
    /// Reads the `[bluerov2]` table (canonical form), every gain and filter parameter > 0.
    pub fn read(table: &Value) -> Result<Self, FieldError> {
        let raw: RawGains = crate::table::read(SYSTEM, table)?;
        let (ki, p2) = (positive6("ki", &raw.ki)?, positive6("p2", &raw.p2)?);
        let behavior = |name: &str, b: &RawBehavior| -> Result<RovGains<Q>, FieldError> {
            Ok(RovGains {
                k1: positive6(&format!("{name}.k1"), &b.k1)?,
                k2: positive6(&format!("{name}.k2"), &b.k2)?,
                ki: ki.clone(),
                p2: p2.clone(),
            })
        };
        let filters = |name: &str, fs: &[RawFilter; 6]| -> Result<[Filter; 6], FieldError> {
            let v: Vec<_> = fs
                .iter()
                .enumerate()
                .map(|(k, f)| gains::filter(&format!("{SYSTEM}.filters.{name}[{k}]"), f))
                .collect::<Result<_, _>>()?;
            Ok(std::array::from_fn(|k| v[k].clone()))
        };
        let dwell = gains::dwell(&format!("{SYSTEM}.planner"), &Some(raw.planner))?.expect("the planner is given");
        let field = format!("{SYSTEM}.saturation");
        let saturation = raw
            .saturation
            .map(|s| {
                Ok::<_, FieldError>(Saturation {
                    level: margins::level(&field, &s.level.0)?,
                    vehicle: s
                        .vehicle
                        .as_ref()
                        .map(|v| vehicle::ExactVehicle::read(&format!("{field}.vehicle"), v))
                        .transpose()?,
                })
            })
            .transpose()?;
        Ok(ExactGains {
            behaviors: [behavior("station", &raw.station)?, behavior("track", &raw.track)?],
            filters: [filters("pose", &raw.filters.pose)?, {
                let [u, v, w, p, q, r] = filters("velocity", &raw.filters.velocity)?;
                let turn = |k: usize, f| crate::units::turn_rate(&format!("{SYSTEM}.filters.velocity[{k}]"), f);
                [u, v, w, turn(3, p)?, turn(4, q)?, turn(5, r)?]
            }],
            dwell,
            saturation,
        })
    }

    /// The `[bluerov2]` table of a gains file's text.
    pub fn parse(text: &str) -> Result<Self, FieldError> {
        let canonical = gains::canonical_toml(text)?;
        Self::read(canonical.get(SYSTEM).ok_or_else(|| FieldError::new(SYSTEM, "missing"))?)
    }
}

/// How the BlueROV2's claims follow from its `[bluerov2]` gains table.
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
            .zip(["station", "track"])
            .map(|(b, n)| {
                let st = structure(b);
                BehaviorClaims {
                    behavior: name(n),
                    loops: INNER
                        .iter()
                        .enumerate()
                        .map(|(k, l)| IntegralLoop {
                            name: Some(name(l)),
                            symbols: (format!("Ki{l}"), format!("K2{l}")),
                            ki: b.ki[k].clone(),
                            k: b.k2[k].clone(),
                        })
                        .collect(),
                    coefficients: envelope(&st),
                    structure: st,
                }
            })
            .collect();
        Ok(SystemClaims {
            system: name(SYSTEM),
            behaviors,
            coupling: Coupling::IntegralWeights {
                coordinates: INNER.iter().map(|l| format!("e_{l}")).collect(),
                weights: g.behaviors.iter().map(|b| (0..6).map(|k| &b.p2[k] * &b.ki[k]).collect()).collect(),
            },
            dwell: Some(g.dwell),
        })
    }

    fn margins(&self, table: &Value) -> Result<Vec<cfbs_kernel::margin::BehaviorMargins>, FieldError> {
        let g = ExactGains::read(table)?;
        match &g.saturation {
            Some(Saturation { level, vehicle: Some(v) }) => {
                let loops: Vec<margins::Loops<'_>> = g
                    .behaviors
                    .iter()
                    .zip(["station", "track"])
                    .map(|(b, behavior)| margins::Loops {
                        behavior,
                        k2: &b.k2,
                        ki: &b.ki,
                        p2: &b.p2,
                    })
                    .collect();
                let box_of = |name: &str| coefficient_box(name).expect("an envelope coefficient");
                margins::margins(
                    &loops,
                    &g.filters[1],
                    v,
                    level,
                    (ENVELOPE, &box_of),
                    &format!("{SYSTEM}.saturation"),
                )
            }
            _ => Ok(Vec::new()),
        }
    }
}
