//! What is claimed about a gain set, derived from the gains alone: the complete list of
//! claims, each with its id, its statement in words and the exact objects it is about
//! (structure matrices, loop matrices, envelopes, weights, dwell). Nothing here reads a
//! certificate.

use crate::claim::{Behavior, ClaimId, ClaimKind, Loop, System};
use crate::envelope::{self, Envelope};
use crate::gains::{Dwell, GainSet};
use crate::rational::{self, QMatrix, Q};
use crate::structure::{self, ErrorStructure};
use num_traits::{One, Zero};
use serde_json::{json, Value};

/// What a claim is about.
#[derive(Clone, Debug, PartialEq)]
pub enum Subject {
    /// A behavior's compensated-error structure.
    Structure(ErrorStructure),
    /// The decay rate of `x' = a x` for a fixed matrix.
    LinearRate {
        /// The matrix.
        a: QMatrix,
    },
    /// The decay rate of a behavior's whole error system on an envelope; `envelope` is
    /// `Err` when the envelope does not bound one of the structure's coefficients.
    EnvelopeRate {
        /// The behavior's structure.
        structure: ErrorStructure,
        /// The envelope.
        envelope: Result<Envelope, envelope::Unbounded>,
    },
    /// The dissipation inequality of `x' = a x + d` for a fixed matrix.
    LinearDissipation {
        /// The matrix.
        a: QMatrix,
    },
    /// The dissipation inequality of a behavior's whole error system with a disturbance,
    /// `nu' = A(sigma) nu + d`, on an envelope (`Err` as for [`Subject::EnvelopeRate`]).
    EnvelopeDissipation {
        /// The behavior's structure.
        structure: ErrorStructure,
        /// The envelope.
        envelope: Result<Envelope, envelope::Unbounded>,
    },
    /// `V_i` at successive starts of each behavior (it needs each behavior's structure
    /// claim, which comes before it).
    Switching {
        /// How the behaviors' Lyapunov functions meet at a switch.
        coupling: Coupling,
    },
    /// No Zeno switching.
    Zeno {
        /// The planner's dwell from the gains, if given.
        dwell: Option<Dwell>,
    },
}

/// How the behaviors' `V_i` are tied together at a switch.
#[derive(Clone, Debug, PartialEq)]
pub enum Coupling {
    /// One integral error shared by all behaviors (second-order example), with each
    /// behavior's weight `Ki p2` on it.
    SharedIntegrator {
        /// `Ki p2` per behavior.
        weights: Vec<Q>,
    },
    /// One integral error per inner loop, weighted `p2k Kik` in each behavior.
    IntegralWeights {
        /// Per behavior, per loop.
        weights: Vec<Vec<Q>>,
    },
}

/// One derived claim.
#[derive(Clone, Debug, PartialEq)]
pub struct Statement {
    /// Its id.
    pub id: ClaimId,
    /// What is claimed, in words.
    pub text: String,
    /// What it is about.
    pub subject: Subject,
}

/// A rational as a certificate writes it (`"n"` or `"n/d"`).
pub(crate) fn q(x: &Q) -> Value {
    Value::String(rational::to_string(x))
}

fn matrix_json(m: &QMatrix) -> Value {
    Value::Array(m.iter().map(|r| Value::Array(r.iter().map(q).collect())).collect())
}

fn sparse_json(m: &QMatrix) -> Value {
    let mut out = Vec::new();
    for (i, r) in m.iter().enumerate() {
        for (j, x) in r.iter().enumerate() {
            if !x.is_zero() {
                out.push(json!([i, j, rational::to_string(x)]));
            }
        }
    }
    Value::Array(out)
}

/// A structure as JSON (sparse matrices).
pub fn structure_json(st: &ErrorStructure) -> Value {
    json!({
        "coordinates": st.names,
        "p": st.p.iter().map(q).collect::<Vec<_>>(),
        "k": st.k.iter().map(q).collect::<Vec<_>>(),
        "s0": sparse_json(&st.constant),
        "sigma": st.sigma.iter().map(|(n, m)| json!({"name": n, "s": sparse_json(m)})).collect::<Vec<_>>(),
    })
}

/// Where the disturbance of a dissipation claim enters (the derived `input`).
pub const DISTURBANCE_INPUT: &str =
    "d enters every coordinate of nu (B = I): d = nu' - A(sigma) nu is whatever the nominal structure leaves out";

fn envelope_json(structure: &ErrorStructure, envelope: &Result<Envelope, envelope::Unbounded>) -> Value {
    match envelope {
        Ok(env) => json!({
            "envelope": env.statement,
            "boxes": env.boxes.iter().zip(&structure.sigma).map(|((c, r), (n, _))| json!({"coefficient": n, "centre": q(c), "radius": q(r)})).collect::<Vec<_>>(),
        }),
        Err(e) => json!({ "envelope": Value::Null, "reason": e.to_string() }),
    }
}

impl Subject {
    /// The objects the claim is about, as a certificate shows them (`derived`).
    pub fn to_json(&self) -> Value {
        match self {
            Subject::Structure(st) => structure_json(st),
            Subject::LinearRate { a } => json!({ "a": matrix_json(a) }),
            Subject::LinearDissipation { a } => json!({ "a": matrix_json(a), "input": DISTURBANCE_INPUT }),
            Subject::EnvelopeRate { structure, envelope } => envelope_json(structure, envelope),
            Subject::EnvelopeDissipation { structure, envelope } => {
                let mut v = envelope_json(structure, envelope);
                v["input"] = DISTURBANCE_INPUT.into();
                v
            }
            Subject::Switching { coupling, .. } => match coupling {
                Coupling::SharedIntegrator { weights } => json!({
                    "coupling": "shared-integrator",
                    "weights": weights.iter().map(q).collect::<Vec<_>>(),
                }),
                Coupling::IntegralWeights { weights } => json!({
                    "coupling": "integral-weights",
                    "weights": weights.iter().map(|r| r.iter().map(q).collect::<Vec<_>>()).collect::<Vec<_>>(),
                }),
            },
            Subject::Zeno { dwell } => match dwell {
                Some(d) => json!({ "min_dwell": q(&d.min_dwell), "hysteresis": q(&d.hysteresis) }),
                None => json!({ "min_dwell": Value::Null }),
            },
        }
    }
}

/// `[[0, 1], [-ki, -k]]`: an integral loop `e' = nu`, `nu' = -k nu - ki e`.
fn loop_matrix(ki: &Q, k: &Q) -> QMatrix {
    vec![vec![Q::zero(), Q::one()], vec![-ki.clone(), -k.clone()]]
}

/// `-K + S_0`: a structure without state-dependent coefficients as one matrix.
pub fn constant_matrix(st: &ErrorStructure) -> QMatrix {
    let mut a = st.constant.clone();
    for (i, row) in a.iter_mut().enumerate() {
        row[i] -= &st.k[i];
    }
    a
}

/// Every behavior's structure of `system`, in behavior order; empty when the gains do not
/// have that system.
pub fn structures(g: &GainSet, system: System) -> Vec<ErrorStructure> {
    match system {
        System::SecondOrder => g.second_order.as_ref().map_or(Vec::new(), |so| {
            vec![
                structure::second_order_b1(&so.b1.k1, &so.b1.k2, &so.b1.ki, &so.b1.p2),
                structure::second_order_b2(&so.b2.k2, &so.b2.ki, &so.b2.p2),
            ]
        }),
        System::Auv => g.auv.as_ref().map_or(Vec::new(), |a| {
            vec![
                structure::auv_trajectory(&a.behaviors[0], false),
                structure::auv_depth(&a.behaviors[1]),
                structure::auv_trajectory(&a.behaviors[2], true),
            ]
        }),
    }
}

fn structure_statement(id: ClaimId, st: &ErrorStructure) -> Statement {
    let name = id.behavior.map_or("", Behavior::name);
    Statement {
        id,
        text: format!(
            "{name}'s compensated errors obey nu' = (-K + S(sigma)) nu with S linear in {} state-dependent coefficients, and P S(sigma) + S(sigma)^T P = 0 for every sigma, so V = 1/2 nu^T P nu has V' = -nu^T P K nu <= 0 (Theorems 1, 3)",
            st.sigma.len()
        ),
        subject: Subject::Structure(st.clone()),
    }
}

fn system_statements(system: System, coupling: Coupling, dwell: Option<Dwell>) -> [Statement; 2] {
    [
        Statement {
            id: ClaimId::system_wide(system, ClaimKind::Switching),
            text: "V_i at successive starts of each behavior i is non-increasing (Theorems 2 and 4), given the reset at every start".into(),
            subject: Subject::Switching { coupling },
        },
        Statement {
            id: ClaimId::system_wide(system, ClaimKind::Zeno),
            text: "with the planner's minimum dwell tau_d, any window of length T holds at most 1 + T/tau_d switches (no Zeno behavior), and tau_d meets the switching claim's dwell bound".into(),
            subject: Subject::Zeno { dwell },
        },
    ]
}

/// Every claim about `g`, in a fixed order.
pub fn derive(g: &GainSet) -> Vec<Statement> {
    let mut out = Vec::new();
    if let Some(so) = &g.second_order {
        let sts = structures(g, System::SecondOrder);
        let loops = [(&so.b1.ki, &so.b1.k2), (&so.b2.ki, &so.b2.k2)];
        for (b, st) in System::SecondOrder.behaviors().iter().zip(&sts) {
            let name = b.name();
            out.push(structure_statement(ClaimId::of(System::SecondOrder, *b, ClaimKind::Structure), st));
            let (ki, k2) = loops[b.index()];
            out.push(Statement {
                id: ClaimId::of(System::SecondOrder, *b, ClaimKind::IntegralRate),
                text: format!("the integral loop [[0, 1], [-Ki, -K2]] of {name} decays at rate alpha: V = q^T P q, V' <= -2 alpha V"),
                subject: Subject::LinearRate { a: loop_matrix(ki, k2) },
            });
            out.push(Statement {
                id: ClaimId::of(System::SecondOrder, *b, ClaimKind::ErrorRate),
                text: format!("the whole compensated-error system of {name} decays at rate alpha: V = nu^T P nu, V' <= -2 alpha V"),
                subject: Subject::LinearRate { a: constant_matrix(st) },
            });
            out.push(Statement {
                id: ClaimId::of(System::SecondOrder, *b, ClaimKind::Dissipation),
                text: format!("{name}'s compensated-error system with a disturbance d in every coordinate, nu' = A nu + d, is input-to-state stable: V = nu^T P nu, V' <= -2 alpha V + gamma |d|^2, so V(t) <= V(t0) e^(-2 alpha (t - t0)) + gamma sup|d|^2 / (2 alpha)"),
                subject: Subject::LinearDissipation { a: constant_matrix(st) },
            });
        }
        let weights = vec![&so.b1.ki * &so.b1.p2, &so.b2.ki * &so.b2.p2];
        out.extend(system_statements(
            System::SecondOrder,
            Coupling::SharedIntegrator { weights },
            so.dwell.clone(),
        ));
    }
    if let Some(a) = &g.auv {
        let sts = structures(g, System::Auv);
        for (b, st) in System::Auv.behaviors().iter().zip(&sts) {
            let name = b.name();
            let gb = &a.behaviors[b.index()];
            out.push(structure_statement(ClaimId::of(System::Auv, *b, ClaimKind::Structure), st));
            for l in Loop::ALL {
                let k = l.index();
                let kk = if k < 2 { &gb.k_vel[k] } else { &gb.k_rate[k - 2] };
                let ln = l.name();
                out.push(Statement {
                    id: ClaimId::auv_loop(*b, l),
                    text: format!("the integral loop of {ln} in {name}, [[0, 1], [-Ki{ln}, -K{ln}]], decays at rate alpha: V = q^T P q, V' <= -2 alpha V"),
                    subject: Subject::LinearRate { a: loop_matrix(&gb.ki[k], kk) },
                });
            }
            out.push(Statement {
                id: ClaimId::of(System::Auv, *b, ClaimKind::ErrorRate),
                text: format!(
                    "the whole compensated-error system of {name} (with its integral errors) decays exponentially at rate alpha on the envelope {}: V~ = nu^T P~ nu, P~ = P + eps E, V~' <= -2 alpha V~",
                    envelope::AUV_ENVELOPE
                ),
                subject: Subject::EnvelopeRate {
                    structure: st.clone(),
                    envelope: envelope::auv(st),
                },
            });
            out.push(Statement {
                id: ClaimId::of(System::Auv, *b, ClaimKind::Dissipation),
                text: format!(
                    "{name}'s whole compensated-error system with a disturbance d in every coordinate (current, model error, measurement error, saturation defect), nu' = A(sigma) nu + d, is input-to-state stable on the envelope {}: V~ = nu^T P~ nu, V~' <= -2 alpha V~ + gamma |d|^2, so V~(t) <= V~(t0) e^(-2 alpha (t - t0)) + gamma sup|d|^2 / (2 alpha)",
                    envelope::AUV_ENVELOPE
                ),
                subject: Subject::EnvelopeDissipation {
                    structure: st.clone(),
                    envelope: envelope::auv(st),
                },
            });
        }
        let weights = a.behaviors.iter().map(|b| (0..5).map(|k| &b.p2[k] * &b.ki[k]).collect()).collect();
        out.extend(system_statements(
            System::Auv,
            Coupling::IntegralWeights { weights },
            a.dwell.clone(),
        ));
    }
    out
}
