//! What is claimed about a gain set, derived from the gains alone: the complete list of
//! claims, each with its id, its statement in words and the exact objects it is about
//! (structure matrices, loop matrices, envelopes, weights, dwell). Nothing here reads a
//! certificate.

use crate::claim::{ClaimId, ClaimKind, Name};
use crate::envelope::{self, Envelope};
use crate::gains::Dwell;
use crate::margin::BehaviorMargins;
use crate::rational::{self, QMatrix, Q};
use crate::structure::ErrorStructure;
pub use crate::system::Coupling;
use crate::system::{BehaviorClaims, Coefficients, Derivation, SystemClaims};
use crate::FieldError;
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
    /// A behavior's code against its structure ([`crate::code`]): the structure itself
    /// (code-structure) or `V' + W = 0` (code-identity).
    Code {
        /// The behavior's structure.
        structure: ErrorStructure,
        /// Which claim: the identity, else the structure.
        identity: bool,
    },
    /// A behavior's actuator commands on its level set ([`crate::margin`]).
    Margins(BehaviorMargins),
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
                Coupling::SharedIntegrator { weights, .. } => json!({
                    "coupling": "shared-integrator",
                    "weights": weights.iter().map(q).collect::<Vec<_>>(),
                }),
                Coupling::IntegralWeights { weights, .. } => json!({
                    "coupling": "integral-weights",
                    "weights": weights.iter().map(|r| r.iter().map(q).collect::<Vec<_>>()).collect::<Vec<_>>(),
                }),
            },
            Subject::Zeno { dwell } => match dwell {
                Some(d) => json!({ "min_dwell": q(&d.min_dwell), "hysteresis": q(&d.hysteresis) }),
                None => json!({ "min_dwell": Value::Null }),
            },
            Subject::Code { structure, .. } => structure_json(structure),
            Subject::Margins(m) => m.to_json(),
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

fn structure_statement(id: ClaimId, st: &ErrorStructure) -> Statement {
    let name = id.behavior.as_ref().map_or(String::new(), Name::to_string);
    Statement {
        id,
        text: format!(
            "{name}'s compensated errors obey nu' = (-K + S(sigma)) nu with S linear in {} state-dependent coefficients, and P S(sigma) + S(sigma)^T P = 0 for every sigma, so V = 1/2 nu^T P nu has V' = -nu^T P K nu <= 0 (Theorems 1, 3)",
            st.sigma.len()
        ),
        subject: Subject::Structure(st.clone()),
    }
}

fn system_statements(system: &Name, coupling: Coupling, dwell: Option<Dwell>) -> [Statement; 2] {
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

fn behavior_statements(system: &Name, b: &BehaviorClaims, out: &mut Vec<Statement>) {
    let name = b.behavior.as_str();
    let st = &b.structure;
    out.push(structure_statement(ClaimId::of(system, &b.behavior, ClaimKind::Structure), st));
    for l in &b.loops {
        let (ki, k) = (&l.symbols.0, &l.symbols.1);
        let (id, text) = match &l.name {
            None => (
                ClaimId::of(system, &b.behavior, ClaimKind::IntegralRate),
                format!("the integral loop [[0, 1], [-{ki}, -{k}]] of {name} decays at rate alpha: V = q^T P q, V' <= -2 alpha V"),
            ),
            Some(ln) => (
                ClaimId::integral_loop(system, &b.behavior, ln),
                format!(
                    "the integral loop of {ln} in {name}, [[0, 1], [-{ki}, -{k}]], decays at rate alpha: V = q^T P q, V' <= -2 alpha V"
                ),
            ),
        };
        out.push(Statement {
            id,
            text,
            subject: Subject::LinearRate {
                a: loop_matrix(&l.ki, &l.k),
            },
        });
    }
    let (rate, dissipation) = match &b.coefficients {
        Coefficients::Constant => (
            Statement {
                id: ClaimId::of(system, &b.behavior, ClaimKind::ErrorRate),
                text: format!("the whole compensated-error system of {name} decays at rate alpha: V = nu^T P nu, V' <= -2 alpha V"),
                subject: Subject::LinearRate { a: constant_matrix(st) },
            },
            Statement {
                id: ClaimId::of(system, &b.behavior, ClaimKind::Dissipation),
                text: format!("{name}'s compensated-error system with a disturbance d in every coordinate, nu' = A nu + d, is input-to-state stable: V = nu^T P nu, V' <= -2 alpha V + gamma |d|^2, so V(t) <= V(t0) e^(-2 alpha (t - t0)) + gamma sup|d|^2 / (2 alpha)"),
                subject: Subject::LinearDissipation { a: constant_matrix(st) },
            },
        ),
        Coefficients::Envelope { statement, envelope } => (
            Statement {
                id: ClaimId::of(system, &b.behavior, ClaimKind::ErrorRate),
                text: format!(
                    "the whole compensated-error system of {name} (with its integral errors) decays exponentially at rate alpha on the envelope {statement}: V~ = nu^T P~ nu, P~ = P + sum_k eps_k E_k, V~' <= -2 alpha V~"
                ),
                subject: Subject::EnvelopeRate {
                    structure: st.clone(),
                    envelope: envelope.clone(),
                },
            },
            Statement {
                id: ClaimId::of(system, &b.behavior, ClaimKind::Dissipation),
                text: format!(
                    "{name}'s whole compensated-error system with a disturbance d in every coordinate (current, model error, measurement error, saturation defect), nu' = A(sigma) nu + d, is input-to-state stable on the envelope {statement}: V~ = nu^T P~ nu, V~' <= -2 alpha V~ + gamma |d_nu|^2 + gamma_integral |d_e|^2 (d_nu on the compensated errors, d_e on the integral errors), so V~(t) <= V~(t0) e^(-2 alpha (t - t0)) + sup(gamma |d_nu|^2 + gamma_integral |d_e|^2) / (2 alpha)"
                ),
                subject: Subject::EnvelopeDissipation {
                    structure: st.clone(),
                    envelope: envelope.clone(),
                },
            },
        ),
    };
    out.push(rate);
    out.push(dissipation);
}

/// Every claim about one system, in a fixed order: per behavior its structure, integral
/// rates, error rate and dissipation; then switching and zeno.
pub fn derive_system(s: &SystemClaims) -> Vec<Statement> {
    let mut out = Vec::new();
    for b in &s.behaviors {
        behavior_statements(&s.system, b, &mut out);
    }
    out.extend(system_statements(&s.system, s.coupling.clone(), s.dwell.clone()));
    out
}

/// Every claim about the systems, in their order.
pub fn derive_systems(systems: &[SystemClaims]) -> Vec<Statement> {
    systems.iter().flat_map(derive_system).collect()
}

/// The claims proved through the code of one system's behaviors: per behavior its
/// code-structure and code-identity claims ([`crate::code`]). Only the tool that runs the
/// code makes them (`cfbs certify`), so a certificate may hold them or not: the kernel
/// checks each it holds.
pub fn derive_code(s: &SystemClaims) -> Vec<Statement> {
    let mut out = Vec::new();
    for b in &s.behaviors {
        let name = b.behavior.as_str();
        out.push(Statement {
            id: ClaimId::of(&s.system, &b.behavior, ClaimKind::CodeStructure),
            text: format!("{name}'s own code (its closed loop's field, errors and coefficients) has this structure: nu' = (-K + S(sigma)) nu and V = 1/2 nu^T P nu for every state on the path the code takes at its proof point, proved by evaluating the code over F_p"),
            subject: Subject::Code { structure: b.structure.clone(), identity: false },
        });
        out.push(Statement {
            id: ClaimId::of(&s.system, &b.behavior, ClaimKind::CodeIdentity),
            text: format!("{name}'s own code satisfies V' + W = 0 (V' = nu^T P nu' along its field) for every state on the path the code takes at its proof point, proved by evaluating the code over F_p"),
            subject: Subject::Code { structure: b.structure.clone(), identity: true },
        });
    }
    out
}

/// The saturation-margin claim of one behavior of `system` ([`crate::margin`]).
pub fn margin_statement(system: &Name, m: BehaviorMargins) -> Statement {
    let name = m.behavior.as_str();
    Statement {
        id: ClaimId::of(system, &m.behavior, ClaimKind::SaturationMargin),
        text: format!(
            "on {name}'s level set V = 1/2 nu^T P nu <= level, with {}, every command the controller gives an actuator lies within the actuator's limits: each is a fixed part within its stated range plus a part l^T nu linear in the compensated errors with l^T P^-1 l <= its stated gain, and |l^T nu| <= sqrt(2 level gain)",
            m.set
        ),
        subject: Subject::Margins(m),
    }
}

/// Every system's saturation margins of a gain set in canonical form, each read by the
/// derivation of its table ([`Derivation::margins`]), as statements in `derivations`' order.
pub fn derive_margins(canonical: &Value, derivations: &[&dyn Derivation]) -> Result<Vec<Statement>, FieldError> {
    let mut out = Vec::new();
    for d in derivations {
        if let Some(t) = canonical.get(d.system()) {
            let system = Name::new(d.system()).map_err(|e| FieldError::new(d.system(), e.0))?;
            out.extend(d.margins(t)?.into_iter().map(|m| margin_statement(&system, m)));
        }
    }
    Ok(out)
}
