//! Verdicts: a derived [`Statement`] and the evidence a certificate offers for it give an
//! [`Outcome`], decided in exact arithmetic. The evidence is only ever numbers to check
//! (`P`, `alpha`, `eps`, `tau`, `gamma`); what they must satisfy comes from the statement.

use crate::claim::{ClaimKind, Name};
use crate::rate::{self, Augmentation};
use crate::rational::{self, QMatrix, Q};
use crate::statement::{q, Coupling, Statement, Subject};
use crate::structure::ErrorStructure;
use crate::{FieldError, NotShown};
use num_traits::{Signed, Zero};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

/// A claim's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Verified exactly.
    Proved,
    /// Disproved by an exact counter-witness.
    Refuted,
    /// Neither (the detail says why).
    Undecided,
}

/// The longest rational text accepted as evidence.
pub const MAX_EVIDENCE_TEXT: usize = 1000;

/// What a certificate offers in support of a claim.
#[derive(Clone, Debug, PartialEq)]
pub enum Evidence {
    /// Nothing (structure, switching and zeno claims need none; a rate claim without
    /// evidence is undecided).
    None,
    /// `V = x^T P x` decays at `alpha`.
    Rate {
        /// The rate.
        alpha: Q,
        /// `P`.
        p: QMatrix,
    },
    /// `P~ = P + sum_k eps_k E_k` decays at `alpha` on the envelope, with bound parameters
    /// `tau_k`.
    EnvelopeRate {
        /// The rate.
        alpha: Q,
        /// `eps_k` and `tau_k` per integral error.
        aug: Augmentation,
    },
    /// `V = x^T P x` satisfies `V' <= -2 alpha V + gamma |d|^2`.
    Dissipation {
        /// The rate.
        alpha: Q,
        /// The gain on `|d|^2`.
        gamma: Q,
        /// `P`.
        p: QMatrix,
    },
    /// `V~ = nu^T P~ nu` satisfies `V~' <= -2 alpha V~ + gamma |d_nu|^2 + gamma_e |d_e|^2`
    /// on the envelope.
    EnvelopeDissipation {
        /// The rate.
        alpha: Q,
        /// `eps_k` and `tau_k` per integral error.
        aug: Augmentation,
        /// The gain on `|d_nu|^2` (the compensated errors).
        gamma: Q,
        /// The gain on `|d_e|^2` (the integral errors).
        gamma_e: Q,
    },
    /// The code's values at random points of `F_p` ([`crate::code`]).
    Code(crate::code::CodeEvidence),
}

fn matrix_of(p: &QMatrix) -> Value {
    Value::Array(p.iter().map(|r| Value::Array(r.iter().map(q).collect())).collect())
}

impl Evidence {
    /// As a certificate writes it.
    pub fn to_json(&self) -> Value {
        match self {
            Evidence::None => json!({}),
            Evidence::Rate { alpha, p } => json!({"alpha": q(alpha), "p": matrix_of(p)}),
            Evidence::EnvelopeRate { alpha, aug } => json!({"alpha": q(alpha), "eps": list(&aug.eps), "tau": list(&aug.tau)}),
            Evidence::Dissipation { alpha, gamma, p } => json!({"alpha": q(alpha), "gamma": q(gamma), "p": matrix_of(p)}),
            Evidence::EnvelopeDissipation {
                alpha,
                aug,
                gamma,
                gamma_e,
            } => {
                json!({"alpha": q(alpha), "eps": list(&aug.eps), "tau": list(&aug.tau), "gamma": q(gamma), "gamma_integral": q(gamma_e)})
            }
            Evidence::Code(ev) => ev.to_json(),
        }
    }

    /// Reads the evidence a certificate gives for `subject`: exactly the keys that kind of
    /// claim takes (or none), every number an exact rational of bounded size.
    pub fn from_json(subject: &Subject, v: &Value) -> Result<Evidence, FieldError> {
        let obj = v.as_object().ok_or_else(|| FieldError::new("evidence", "must be an object"))?;
        if obj.is_empty() {
            return Ok(Evidence::None);
        }
        if let Subject::Code { structure, .. } = subject {
            return crate::code::CodeEvidence::from_json(obj, structure).map(Evidence::Code);
        }
        let keys: &[&str] = match subject {
            Subject::LinearRate { .. } => &["alpha", "p"],
            Subject::EnvelopeRate { .. } => &["alpha", "eps", "tau"],
            Subject::LinearDissipation { .. } => &["alpha", "gamma", "p"],
            Subject::EnvelopeDissipation { .. } => &["alpha", "eps", "tau", "gamma", "gamma_integral"],
            _ => &[],
        };
        if let Some(k) = obj.keys().find(|k| !keys.contains(&k.as_str())) {
            return Err(FieldError::new(
                format!("evidence.{k}"),
                format!(
                    "not a key of this kind of claim, which takes {}",
                    if keys.is_empty() { "none".to_string() } else { keys.join(", ") }
                ),
            ));
        }
        if let Some(k) = keys.iter().find(|k| !obj.contains_key(**k)) {
            return Err(FieldError::new(format!("evidence.{k}"), "missing"));
        }
        let key = |k: &str| number(&obj[k], &format!("evidence.{k}"));
        Ok(match subject {
            Subject::LinearRate { a } => Evidence::Rate {
                alpha: key("alpha")?,
                p: square(&obj["p"], a.len())?,
            },
            Subject::EnvelopeRate { structure, .. } => Evidence::EnvelopeRate {
                alpha: key("alpha")?,
                aug: augmentation(obj, structure)?,
            },
            Subject::LinearDissipation { a } => Evidence::Dissipation {
                alpha: key("alpha")?,
                gamma: key("gamma")?,
                p: square(&obj["p"], a.len())?,
            },
            Subject::EnvelopeDissipation { structure, .. } => Evidence::EnvelopeDissipation {
                alpha: key("alpha")?,
                aug: augmentation(obj, structure)?,
                gamma: key("gamma")?,
                gamma_e: key("gamma_integral")?,
            },
            _ => unreachable!("no keys are allowed for the other kinds"),
        })
    }
}

fn list(v: &[Q]) -> Value {
    Value::Array(v.iter().map(q).collect())
}

/// `evidence.eps` and `evidence.tau`: one rational per integral error of `structure`.
fn augmentation(obj: &serde_json::Map<String, Value>, structure: &ErrorStructure) -> Result<Augmentation, FieldError> {
    let n = rate::integral_coordinates(structure).len();
    let read = |k: &str| -> Result<Vec<Q>, FieldError> {
        let items = obj[k].as_array().filter(|a| a.len() == n).ok_or_else(|| {
            FieldError::new(
                format!("evidence.{k}"),
                format!("must be a list of {n} rationals, one per integral error"),
            )
        })?;
        items
            .iter()
            .enumerate()
            .map(|(i, x)| number(x, &format!("evidence.{k}[{i}]")))
            .collect()
    };
    Ok(Augmentation {
        eps: read("eps")?,
        tau: read("tau")?,
    })
}

/// `evidence.p`: an `n x n` matrix of rationals.
fn square(v: &Value, n: usize) -> Result<QMatrix, FieldError> {
    let size = || FieldError::new("evidence.p", format!("must be {n}x{n}"));
    let rows = v.as_array().filter(|r| r.len() == n).ok_or_else(size)?;
    rows.iter()
        .enumerate()
        .map(|(i, r)| {
            let r = r.as_array().filter(|r| r.len() == n).ok_or_else(size)?;
            r.iter()
                .enumerate()
                .map(|(j, x)| number(x, &format!("evidence.p[{i}][{j}]")))
                .collect()
        })
        .collect()
}

fn number(v: &Value, field: &str) -> Result<Q, FieldError> {
    let s = v.as_str().ok_or_else(|| FieldError::new(field, "must be a rational as a string"))?;
    if s.len() > MAX_EVIDENCE_TEXT {
        return Err(FieldError::new(field, format!("longer than {MAX_EVIDENCE_TEXT} characters")));
    }
    rational::parse(s).ok_or_else(|| FieldError::new(field, format!("{s:?} is not a rational")))
}

/// The kernel's verdict on one claim.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The verdict.
    pub verdict: Verdict,
    /// Why, in words (regenerated from verified numbers).
    pub detail: String,
    /// The verified decay rate (rate and dissipation claims that are proved).
    pub rate: Option<Q>,
    /// The verified gain `gamma` on `|d|^2` (dissipation claims that are proved).
    pub gain: Option<Q>,
}

impl Outcome {
    fn undecided(why: impl Into<String>) -> Self {
        Outcome {
            verdict: Verdict::Undecided,
            detail: why.into(),
            rate: None,
            gain: None,
        }
    }
}

/// `P S + S^T P` for diagonal `P`: the first nonzero entry.
fn skew_defect(p: &[Q], m: &QMatrix) -> Option<(usize, usize)> {
    let n = p.len();
    for i in 0..n {
        for j in 0..n {
            if (!m[i][j].is_zero() || !m[j][i].is_zero()) && !(&p[i] * &m[i][j] + &p[j] * &m[j][i]).is_zero() {
                return Some((i, j));
            }
        }
    }
    None
}

/// Theorems 1 and 3's structure: `P > 0`, `K >= 0`, every `P S_j + S_j^T P = 0`.
pub fn structure_holds(st: &ErrorStructure) -> Result<String, NotShown> {
    if let Some(i) = st.p.iter().position(|x| !x.is_positive()) {
        return Err(NotShown::new(format!("P entry {} is not positive", st.names[i])));
    }
    if let Some(i) = st.k.iter().position(|x| x.is_negative()) {
        return Err(NotShown::new(format!("K entry {} is negative", st.names[i])));
    }
    if let Some((i, j)) = skew_defect(&st.p, &st.constant) {
        return Err(NotShown::new(format!(
            "P S0 + S0^T P is not 0 at ({}, {})",
            st.names[i], st.names[j]
        )));
    }
    for (name, m) in &st.sigma {
        if let Some((i, j)) = skew_defect(&st.p, m) {
            return Err(NotShown::new(format!(
                "P S_{name} + S_{name}^T P is not 0 at ({}, {})",
                st.names[i], st.names[j]
            )));
        }
    }
    Ok(format!(
        "exact: P > 0 diagonal, K >= 0, P S_j + S_j^T P = 0 for S_0 and all {} coefficient matrices, so V' = -nu^T P K nu <= 0 for every sigma",
        st.sigma.len()
    ))
}

fn rate_outcome(alpha: &Q, result: Result<String, NotShown>, refuted: impl FnOnce(NotShown) -> String) -> Outcome {
    match result {
        Ok(d) => Outcome {
            verdict: Verdict::Proved,
            detail: format!("alpha = {} ({:.6}); {d}", rational::to_string(alpha), rational::to_f64(alpha)),
            rate: Some(alpha.clone()),
            gain: None,
        },
        Err(e) => Outcome {
            verdict: Verdict::Refuted,
            detail: refuted(e),
            rate: None,
            gain: None,
        },
    }
}

/// A dissipation claim's outcome: `alpha` and `gamma` must be positive, then `check`
/// decides it exactly.
fn dissipation_outcome(alpha: &Q, gamma: &Q, check: impl FnOnce() -> Result<String, NotShown>) -> Outcome {
    if !alpha.is_positive() {
        return Outcome::undecided("alpha is not positive");
    }
    if !gamma.is_positive() {
        return Outcome::undecided("gamma is not positive");
    }
    match check() {
        Ok(d) => Outcome {
            verdict: Verdict::Proved,
            detail: format!(
                "alpha = {} ({:.6}), gamma = {} ({:.6}); {d}",
                rational::to_string(alpha),
                rational::to_f64(alpha),
                rational::to_string(gamma),
                rational::to_f64(gamma)
            ),
            rate: Some(alpha.clone()),
            gain: Some(gamma.clone()),
        },
        Err(e) => Outcome {
            verdict: Verdict::Refuted,
            detail: format!(
                "V' <= -2 alpha V + gamma |d|^2 does not hold with alpha = {}, gamma = {}: {e}",
                rational::to_string(alpha),
                rational::to_string(gamma)
            ),
            rate: None,
            gain: None,
        },
    }
}

/// The switching claim, given the outcomes of the same system's structure claims (one per
/// behavior, in order).
fn switching(structures: &[(&Name, &Outcome)], coupling: &Coupling) -> Outcome {
    let behaviors = match coupling {
        Coupling::SharedIntegrator { weights, .. } => weights.len(),
        Coupling::IntegralWeights { weights, .. } => weights.len(),
    };
    if structures.is_empty() || structures.len() != behaviors {
        return Outcome::undecided("not every behavior's structure claim is there to build on");
    }
    if let Some((b, _)) = structures.iter().find(|(_, o)| o.verdict != Verdict::Proved) {
        return Outcome::undecided(format!(
            "the structure claim of {} is not proved, so V_i' <= 0 is not established",
            b
        ));
    }
    match coupling {
        // the weights Ki p2 are positive: the gains reader refuses any gain that is not
        Coupling::SharedIntegrator { weights, .. } if weights.iter().any(|w| !w.is_positive()) => {
            Outcome::undecided("a behavior's weight on the shared integral error is not positive")
        }
        Coupling::SharedIntegrator { .. } => Outcome {
            verdict: Verdict::Proved,
            detail: "one shared integrator: after the reset V_i = 1/2 w_i e^2 with w_i > 0; V_i >= 1/2 w_i e^2 and V_i' <= 0 keep |e| non-increasing in every behavior, so each V_i(start) is non-increasing".into(),
            rate: None,
            gain: None,
        },
        Coupling::IntegralWeights { weights, .. } if weights.windows(2).all(|p| p[0] == p[1]) => Outcome {
            verdict: Verdict::Proved,
            detail: "the integral-error weights p2k Kik agree exactly across the behaviors: after the reset every V_i equals the same 1/2 sum_k w_k e_k^2, and V_i' <= 0 in between".into(),
            rate: None,
            gain: None,
        },
        Coupling::IntegralWeights { coordinates, weights } => {
            let diff: Vec<String> = coordinates
                .iter()
                .enumerate()
                .filter(|&(k, _)| weights.iter().any(|r| r[k] != weights[0][k]))
                .map(|(k, c)| {
                    format!(
                        "{c}: {}",
                        weights.iter().map(|r| rational::to_string(&r[k])).collect::<Vec<_>>().join(" / ")
                    )
                })
                .collect();
            Outcome::undecided(format!(
                "the integral-error weights p2k Kik differ between behaviors ({}); V at the starts of one behavior can then rise after another ran. The average-dwell-time fallback needs a common quadratic V over the behaviors' different error coordinates, which cfbs does not construct",
                diff.join("; ")
            ))
        }
    }
}

fn zeno(subject_dwell: Option<&crate::gains::Dwell>, system: &str, switching: Option<&Outcome>) -> Outcome {
    let Some(d) = subject_dwell else {
        return Outcome::undecided(format!("no [{system}.planner] min_dwell in the gains"));
    };
    if !d.min_dwell.is_positive() {
        return Outcome::undecided("the minimum dwell is not positive");
    }
    match switching.map(|s| s.verdict) {
        Some(Verdict::Proved) => Outcome {
            verdict: Verdict::Proved,
            detail: format!(
                "tau_d = {} > 0 (hysteresis {}): switches are at least tau_d apart, so at most 1 + T/tau_d in any window T; the switching claim holds for every switching signal (mu = 1), so any tau_d > 0 meets it",
                rational::to_string(&d.min_dwell),
                rational::to_string(&d.hysteresis)
            ),
            rate: None,
            gain: None,
        },
        _ => Outcome::undecided("the switching claim is not proved, so there is no dwell bound to meet"),
    }
}

/// Decides every claim of `statements` (as [`crate::statement::derive_systems`] gives them) from its
/// evidence. Switching claims use the structure verdicts the kernel reaches itself, zeno
/// claims the switching verdict of the same system.
pub fn evaluate(statements: &[Statement], evidence: &[Evidence]) -> Vec<Outcome> {
    let mut out: Vec<Outcome> = Vec::with_capacity(statements.len());
    for (s, e) in statements.iter().zip(evidence) {
        let outcome = match (&s.subject, e) {
            (Subject::Structure(st), _) => match structure_holds(st) {
                Ok(d) => Outcome {
                    verdict: Verdict::Proved,
                    detail: d,
                    rate: None,
                    gain: None,
                },
                Err(e) => Outcome::undecided(e.reason),
            },
            (Subject::LinearRate { .. } | Subject::EnvelopeRate { .. }, Evidence::None) => {
                Outcome::undecided("the certificate offers no evidence for this rate")
            }
            (Subject::LinearDissipation { .. } | Subject::EnvelopeDissipation { .. }, Evidence::None) => {
                Outcome::undecided("the certificate offers no evidence for this dissipation inequality")
            }
            (Subject::LinearDissipation { a }, Evidence::Dissipation { alpha, gamma, p }) => {
                dissipation_outcome(alpha, gamma, || rate::verify_dissipation(a, p, alpha, gamma))
            }
            (
                Subject::EnvelopeDissipation { structure, envelope },
                Evidence::EnvelopeDissipation {
                    alpha,
                    aug,
                    gamma,
                    gamma_e,
                },
            ) => match envelope.as_ref().map(|env| (env, rate::envelope_premises(structure, env, aug))) {
                Err(why) => Outcome::undecided(why.to_string()),
                Ok((_, Err(premise))) => Outcome::undecided(premise.reason),
                Ok(_) if !gamma_e.is_positive() => Outcome::undecided("gamma_integral is not positive"),
                Ok((env, Ok(()))) => dissipation_outcome(alpha, gamma, || {
                    rate::verify_robust_dissipation(structure, env, aug, alpha, gamma, gamma_e).map(|d| {
                        format!(
                            "gamma_integral = {} ({:.6}); {d}",
                            rational::to_string(gamma_e),
                            rational::to_f64(gamma_e)
                        )
                    })
                }),
            },
            (Subject::LinearRate { a }, Evidence::Rate { alpha, p }) => {
                if alpha.is_positive() {
                    rate_outcome(alpha, rate::verify(a, p, alpha), |e| {
                        format!("V = q^T P q does not decay at rate alpha = {}: {e}", rational::to_string(alpha))
                    })
                } else {
                    Outcome::undecided("alpha is not positive")
                }
            }
            (Subject::EnvelopeRate { structure, envelope }, Evidence::EnvelopeRate { alpha, aug }) => {
                match envelope.as_ref().map(|env| (env, rate::envelope_premises(structure, env, aug))) {
                    Err(why) => Outcome::undecided(why.to_string()),
                    Ok(_) if !alpha.is_positive() => Outcome::undecided("alpha is not positive"),
                    Ok((_, Err(premise))) => Outcome::undecided(premise.reason),
                    Ok((env, Ok(()))) => rate_outcome(alpha, rate::verify_robust(structure, env, aug, alpha), |e| {
                        format!(
                            "V~ with eps = [{}] does not decay at rate {} on the box: {e}",
                            aug.eps.iter().map(rational::to_string).collect::<Vec<_>>().join(", "),
                            rational::to_string(alpha)
                        )
                    }),
                }
            }
            (Subject::Switching { coupling }, _) => {
                let structures: Vec<(&Name, &Outcome)> = statements
                    .iter()
                    .zip(&out)
                    .filter(|(x, _)| x.id.system == s.id.system && x.id.kind == ClaimKind::Structure)
                    .filter_map(|(x, o)| Some((x.id.behavior.as_ref()?, o)))
                    .collect();
                switching(&structures, coupling)
            }
            (Subject::Zeno { dwell }, _) => {
                let sw = statements
                    .iter()
                    .zip(&out)
                    .find(|(x, _)| x.id.system == s.id.system && x.id.kind == ClaimKind::Switching)
                    .map(|(_, o)| o);
                zeno(dwell.as_ref(), s.id.system.as_str(), sw)
            }
            (Subject::Code { .. }, Evidence::None) => {
                Outcome::undecided("the certificate offers no values of the code (only running the code gives them: cfbs certify)")
            }
            (Subject::Code { structure, identity }, Evidence::Code(ev)) => {
                let (verdict, detail) = match crate::code::verdict(structure, ev, *identity) {
                    crate::code::Decided::Proved(d) => (Verdict::Proved, d),
                    crate::code::Decided::Refuted(d) => (Verdict::Refuted, d),
                    crate::code::Decided::Undecided(d) => (Verdict::Undecided, d),
                };
                Outcome {
                    verdict,
                    detail,
                    rate: None,
                    gain: None,
                }
            }
            (Subject::Margins(m), Evidence::None) => match crate::margin::decide(m) {
                Ok(rooms) => Outcome {
                    verdict: Verdict::Proved,
                    detail: crate::margin::detail(m, &rooms),
                    rate: None,
                    gain: None,
                },
                Err(why) => Outcome::undecided(why),
            },
            (_, _) => Outcome::undecided("the evidence is not of the kind this claim takes"),
        };
        out.push(outcome);
    }
    out
}
