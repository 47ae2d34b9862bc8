//! Stability certificates, found here and decided by the trusted kernel
//! ([`crate::kernel`]). [`certify`] asks the kernel for the complete list of claims a gain
//! set gives, searches evidence for each in floating point ([`rates`]), and lets the kernel
//! write every verdict and text; [`check`] is the kernel's, and trusts nothing in a file
//! that it can derive itself. A verdict is `proved` (exact), `refuted` (an exact
//! counter-witness) or `undecided`; nothing is `proved` on a floating tolerance.

pub mod rates;

use crate::gains::GainSet;
use crate::kernel::statement::{self, Statement, Subject};
use crate::kernel::verify::Evidence;
use serde_json::{json, Value};
use std::path::Path;
use std::time::Instant;

pub use crate::derivations::check;
pub use crate::kernel::certificate::{check_with, read, Certificate, CheckReport, ClaimRecord};
use crate::kernel::system::{Coefficients, Derivation, SystemClaims};
pub use crate::kernel::verify::Verdict;

/// The evidence for one claim, and how it was found (informative). A dissipation claim
/// builds on `rate`, the evidence found for the same behavior's error-rate claim.
fn search(s: &Statement, rate: Option<&Evidence>) -> (Evidence, Value) {
    let start = Instant::now();
    let none = |note: &str| (Evidence::None, json!({ "note": note }));
    match &s.subject {
        Subject::LinearRate { a } => match rates::linear(a) {
            Some(r) => (
                Evidence::Rate { alpha: r.alpha, p: r.p },
                json!({"method": "spectral abscissa, exact Lyapunov equation", "spectral_abscissa": r.abscissa, "seconds": start.elapsed().as_secs_f64()}),
            ),
            None => (Evidence::None, json!({"note": "the matrix is not Hurwitz: no positive rate"})),
        },
        Subject::EnvelopeRate {
            structure,
            envelope: Ok(env),
        } => match rates::envelope(structure, env) {
            Some((alpha, aug)) => (
                Evidence::EnvelopeRate { alpha, aug },
                json!({"method": "generalized eigenvalue over a grid of one (eps, tau) for all loops, then a pattern search of each loop's own", "seconds": start.elapsed().as_secs_f64()}),
            ),
            None => (
                Evidence::None,
                json!({"note": "no positive rate found with P~ = P + sum_k eps_k E_k on this envelope"}),
            ),
        },
        Subject::LinearDissipation { a } => match rate {
            Some(Evidence::Rate { alpha, .. }) => match rates::linear_dissipation(a, alpha) {
                Some((d, p)) => (
                    Evidence::Dissipation {
                        alpha: d.alpha,
                        gamma: d.gamma,
                        p,
                    },
                    json!({"method": "exact Lyapunov equation at fractions of the rate, gamma = lambda_max(P)^2", "ultimate_bound_per_unit_disturbance": d.bound_per_disturbance, "seconds": start.elapsed().as_secs_f64()}),
                ),
                None => none("no gamma found"),
            },
            _ => none("the error-rate claim has no evidence, so there is no rate to trade for a gain"),
        },
        Subject::EnvelopeDissipation {
            structure,
            envelope: Ok(env),
        } => match rate {
            Some(Evidence::EnvelopeRate { alpha, aug }) => match rates::envelope_dissipation(structure, env, alpha, aug) {
                Some(d) => (
                    Evidence::EnvelopeDissipation {
                        alpha: d.alpha,
                        aug: d.aug,
                        gamma: d.gamma,
                        gamma_e: d.gamma_e,
                    },
                    json!({"method": "Schur complement of the bounded LMI at fractions of the rate, gamma = lambda_max(P~ D (-M)^-1 P~ D) with gamma_integral = 64 gamma, each fraction's augmentation by a pattern search of the ultimate bound", "ultimate_bound_per_unit_disturbance": d.bound_per_disturbance, "seconds": start.elapsed().as_secs_f64()}),
                ),
                None => none("no gamma found on this envelope"),
            },
            _ => none("the error-rate claim has no evidence, so there is no rate to trade for a gain"),
        },
        Subject::Margins(_) => (
            Evidence::None,
            json!({"method": "none: the kernel decides the derived bounds exactly"}),
        ),
        _ => (Evidence::None, Value::Null),
    }
}

/// Certifies every claim about the built-in gain set `g`.
pub fn certify(g: &GainSet) -> Certificate {
    certify_systems(&g.canonical, &crate::derivations::systems(g))
}

/// Certifies every claim about `systems`, read from the gains `canonical` (in canonical
/// form) by their derivations ([`crate::kernel::system::derive_all`]): a vehicle's own
/// systems as well as the built-in ones. [`check_with`] re-checks the result given the
/// same derivations.
pub fn certify_systems(canonical: &Value, systems: &[SystemClaims]) -> Certificate {
    certify_with_code(canonical, systems, &[], &|_, _| None)
}

/// [`certify_systems`] with the claims proved through the code ([`crate::kernel::code`]) of
/// each behavior `code` gives evidence for (its system's and behavior's names; the
/// vehicle's code run by the caller, [`crate::vehicle::Vehicle::code_proofs`]), decided by
/// the kernel like every other claim, and the saturation margins `margins` the gains give
/// ([`crate::kernel::statement::derive_margins`]), which the kernel decides from their derived
/// bounds alone.
pub fn certify_with_code(
    canonical: &Value,
    systems: &[SystemClaims],
    margins: &[Statement],
    code: &dyn Fn(&str, &str) -> Option<crate::kernel::code::CodeEvidence>,
) -> Certificate {
    let mut statements = statement::derive_systems(systems);
    statements.extend(margins.iter().cloned());
    let mut evidence: Vec<(Evidence, Value)> = Vec::new();
    let mut rate: Option<Evidence> = None;
    for s in &statements {
        let found = search(s, rate.as_ref());
        if s.id.kind == crate::kernel::claim::ClaimKind::ErrorRate {
            rate = Some(found.0.clone());
        }
        evidence.push(found);
    }
    let through_code = |s: &Statement| {
        let behavior = s.id.behavior.as_ref()?;
        let ev = code(s.id.system.as_str(), behavior.as_str())?;
        Some((
            Evidence::Code(ev),
            json!({"method": "the behavior's closed-loop code evaluated over F_p at random points (cfbs proof)"}),
        ))
    };
    for s in systems.iter().flat_map(statement::derive_code) {
        if let Some(e) = through_code(&s) {
            statements.push(s);
            evidence.push(e);
        }
    }
    Certificate::assemble(statements, canonical, evidence, env!("CARGO_PKG_VERSION"))
}

/// Why a gains file could not be certified.
#[derive(Debug, thiserror::Error)]
pub enum CertifyError {
    /// The file could not be read.
    #[error("{file}: cannot read: {reason}")]
    Unreadable {
        /// The file.
        file: String,
        /// Why.
        reason: String,
    },
    /// A field is wrong.
    #[error("{file}: {error}")]
    Field {
        /// The file.
        file: String,
        /// The field and why.
        error: crate::kernel::FieldError,
    },
}

/// A gains file as the registered vehicles read it: its canonical form, and what each of
/// its tables' claims are derived from.
#[derive(Clone, Debug, PartialEq)]
pub struct Gains {
    /// The canonical form (what a certificate stores and hashes).
    pub canonical: Value,
    /// One entry per table, read by that vehicle's derivation.
    pub systems: Vec<SystemClaims>,
    /// The saturation margins the tables give ([`crate::kernel::statement::derive_margins`]).
    pub margins: Vec<Statement>,
}

/// Reads a gains file's text with `derivations` (each vehicle's): a table none of them
/// reads is refused by name.
pub fn parse_gains(text: &str, derivations: &[&dyn Derivation]) -> Result<Gains, crate::kernel::FieldError> {
    let canonical = crate::kernel::gains::canonical_toml(text)?;
    of_canonical(canonical, derivations)
}

/// A gains file's canonical form read with `derivations` ([`parse_gains`]).
pub fn of_canonical(canonical: Value, derivations: &[&dyn Derivation]) -> Result<Gains, crate::kernel::FieldError> {
    let systems = crate::kernel::system::derive_all(&canonical, derivations)?;
    let margins = crate::kernel::statement::derive_margins(&canonical, derivations)?;
    Ok(Gains {
        canonical,
        systems,
        margins,
    })
}

/// Reads the gains file at `path` ([`parse_gains`]).
pub fn read_gains(path: &Path, derivations: &[&dyn Derivation]) -> Result<Gains, CertifyError> {
    let file = path.display().to_string();
    let text = crate::input::read_text(path).map_err(|e| CertifyError::Unreadable {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    parse_gains(&text, derivations).map_err(|error| CertifyError::Field { file, error })
}

/// Certifies a gains file read by [`read_gains`].
pub fn certify_gains(g: &Gains) -> Certificate {
    certify_with_code(&g.canonical, &g.systems, &g.margins, &|_, _| None)
}

/// The gains `g` with the vehicle file at `path` written into the one system table that
/// states saturation margins (`[SYSTEM.saturation]`, whose claims need the vehicle's
/// model), read again with `derivations`: what `cfbs certify --vehicle` certifies.
pub fn with_vehicle(g: &Gains, path: &Path, derivations: &[&dyn Derivation]) -> Result<Gains, CertifyError> {
    let file = path.display().to_string();
    let text = crate::input::read_text(path).map_err(|e| CertifyError::Unreadable {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    let field = |error| CertifyError::Field { file: file.clone(), error };
    let vehicle = crate::kernel::gains::canonical_toml(&text).map_err(field)?;
    let mut canonical = g.canonical.clone();
    let tables: Vec<String> = canonical
        .as_object()
        .map(|t| {
            t.iter()
                .filter(|(_, v)| v.get("saturation").is_some_and(Value::is_object))
                .map(|(k, _)| k.clone())
                .collect()
        })
        .unwrap_or_default();
    let [system] = tables.as_slice() else {
        return Err(field(crate::kernel::FieldError::new(
            "(vehicle file)",
            format!(
                "the gains state saturation margins ([SYSTEM.saturation] level = ...) in {} tables ({}), and a vehicle file goes with exactly one",
                tables.len(),
                tables.join(", ")
            ),
        )));
    };
    let saturation = &mut canonical[system.as_str()]["saturation"];
    if saturation.get("vehicle").is_some() {
        return Err(field(crate::kernel::FieldError::new(
            "(vehicle file)",
            format!("{system}.saturation already holds a vehicle"),
        )));
    }
    saturation["vehicle"] = vehicle;
    of_canonical(canonical, derivations).map_err(field)
}

/// Each behavior's dissipation inequality for the robust trace checks, certified from the
/// closed loop's own structure (the gains it flies) and its coefficients' envelope
/// ([`crate::system::Structured::coefficients`]) by the same searches as [`certify`], every
/// one re-checked exactly by the kernel; `None` for a behavior whose inequality is not
/// proved (no positive rate, or coefficients its envelope does not bound).
pub fn robust_certificates<S: crate::system::Structured>(sys: &S) -> Vec<Option<crate::checks::robust::RobustCertificate>> {
    use crate::system::{Behavior, ClosedLoop};
    <S as ClosedLoop>::Behavior::ALL
        .iter()
        .map(|&b| robust_certificate(&sys.structure(b), &sys.coefficients(b)))
        .collect()
}

/// Each behavior's dissipation inequalities on its envelope and on each of its wider ones
/// ([`crate::system::Structured::wider_coefficients`]), narrowest first, each certified as
/// [`robust_certificates`] certifies the first; the robust checks use the narrowest that
/// holds a run ([`crate::checks::robust::narrowest_holding`]).
pub fn robust_certificate_sets<S: crate::system::Structured>(sys: &S) -> Vec<Vec<crate::checks::robust::RobustCertificate>> {
    use crate::system::{Behavior, ClosedLoop};
    <S as ClosedLoop>::Behavior::ALL
        .iter()
        .map(|&b| {
            let st = sys.structure(b);
            std::iter::once(sys.coefficients(b))
                .chain(sys.wider_coefficients(b))
                .filter_map(|c| robust_certificate(&st, &c))
                .collect()
        })
        .collect()
}

/// Most coefficients whose box corners [`vertex_rate`] enumerates (2^20 vertices).
pub const MAX_VERTEX_COEFFICIENTS: usize = 20;

/// Each behavior that ran in `trace` and has a certificate in `certs`: its certified rate
/// beside the best rate the envelope's vertices allow for the same `P~` ([`vertex_rate`]).
pub fn vertex_rates<S: crate::system::Structured>(
    sys: &S,
    certs: &[Option<crate::checks::robust::RobustCertificate>],
    trace: &crate::sim::trace::Trace,
) -> Vec<crate::outcome::RateRow> {
    let mut out = Vec::new();
    for (b, name) in trace.behavior_names.iter().enumerate() {
        let Some(Some(c)) = certs.get(b) else { continue };
        if !trace.activations.iter().any(|a| a.behavior == b) || c.boxes.is_empty() {
            continue;
        }
        let st = sys.structure(crate::system::behavior::<S>(b));
        out.push(crate::outcome::RateRow {
            behavior: name.clone(),
            certified: c.alpha,
            vertex_best: vertex_rate(&st, &c.p, &c.boxes),
            decay: c.decay.as_ref().map(|d| (d.alpha, vertex_rate(&st, &d.p, &c.boxes))),
        });
    }
    out
}

/// The largest `alpha` with `A(sigma)^T P~ + P~ A(sigma) + 2 alpha P~ <= 0` at every vertex
/// of the envelope `boxes` (the coefficients that enter it at their box corners, the others
/// at their centres), for `P~ = pt`: since the inequality is affine in `sigma`, the best
/// rate the envelope allows for that `P~`. Floating point (`None` past
/// [`MAX_VERTEX_COEFFICIENTS`] entering coefficients or for a `P~` that is not positive
/// definite); a report figure, not a claim.
pub fn vertex_rate(st: &crate::kernel::structure::ErrorStructure, pt: &[Vec<f64>], boxes: &[(f64, f64)]) -> Option<f64> {
    use nalgebra::DMatrix;
    let n = pt.len();
    let p = DMatrix::from_fn(n, n, |i, j| 0.5 * (pt[i][j] + pt[j][i]));
    let l_inv = p.clone().cholesky()?.l().try_inverse()?;
    let entering: Vec<usize> = (0..boxes.len()).filter(|&j| boxes[j].1.is_finite()).collect();
    if entering.len() > MAX_VERTEX_COEFFICIENTS || st.sigma.len() != boxes.len() {
        return None;
    }
    // W(sigma) = L^-1 (-(A^T P + P A)/2) L^-T is affine in sigma: W0 at the centres (the
    // coefficients that do not enter at theirs, 0 if unbounded) plus +-radius_j W_j
    let w_of = |a: &[Vec<f64>]| {
        let a = DMatrix::from_fn(n, n, |i, j| a[i][j]);
        let m = -(a.transpose() * &p + &p * &a) * 0.5;
        let w = &l_inv * m * l_inv.transpose();
        (&w + w.transpose()) * 0.5
    };
    let centre: Vec<f64> = boxes.iter().map(|b| if b.0.is_finite() { b.0 } else { 0.0 }).collect();
    let mut low = centre.clone();
    for &j in &entering {
        low[j] -= boxes[j].1;
    }
    let w_low = w_of(&st.matrix_at(&low));
    // the change of W as sigma_j goes from its low corner to its high one
    let steps: Vec<DMatrix<f64>> = entering
        .iter()
        .map(|&j| {
            let mut high = low.clone();
            high[j] += 2.0 * boxes[j].1;
            w_of(&st.matrix_at(&high)) - &w_low
        })
        .collect();
    // every corner once, in Gray-code order: one coefficient changes from one to the next
    let mut w = w_low;
    let mut at_high = vec![false; entering.len()];
    let mut best = f64::INFINITY;
    for k in 0u64..(1u64 << entering.len()) {
        if k > 0 {
            let bit = k.trailing_zeros() as usize;
            if at_high[bit] {
                w -= &steps[bit];
            } else {
                w += &steps[bit];
            }
            at_high[bit] = !at_high[bit];
        }
        // a Cholesky factorization of W - best I says whether this corner can lower the
        // least eigenvalue; only then is it computed
        let shifted = &w - DMatrix::identity(n, n) * if best.is_finite() { best } else { 0.0 };
        if !best.is_finite() || shifted.cholesky().is_none() {
            let least = w.clone().symmetric_eigenvalues().iter().copied().fold(f64::INFINITY, f64::min);
            best = best.min(least);
        }
    }
    Some(best)
}

/// Whether coefficient matrix `sj` enters the certified inequality: `S_j^T P~ + P~ S_j`
/// (exact) is not 0. The structure claim gives `S_j^T P + P S_j = 0`, so where also
/// `S_j^T E + E S_j = 0` the coefficient drops out of the LMI and the inequality holds for
/// every value of it (the AUV's `C g` couplings, whatever the speed): the trace checks then
/// do not hold the run to that coefficient's box.
fn enters(sj: &crate::kernel::rational::QMatrix, pt: &crate::kernel::rational::QMatrix) -> bool {
    use crate::kernel::rational::{add_scaled, mul, transpose, Q};
    use num_traits::{One, Zero};
    let n = add_scaled(&mul(&transpose(sj), pt), &mul(pt, sj), &Q::one());
    n.iter().flatten().any(|x| !x.is_zero())
}

fn robust_certificate(
    st: &crate::kernel::structure::ErrorStructure,
    coefficients: &Coefficients,
) -> Option<crate::checks::robust::RobustCertificate> {
    use crate::kernel::rational::{to_f64, QMatrix};
    let f64s = |m: &QMatrix| m.iter().map(|r| r.iter().map(to_f64).collect()).collect();
    let statement = match coefficients {
        Coefficients::Envelope { statement, .. } => statement.clone(),
        Coefficients::Constant => "none needed (constant coefficients)".to_string(),
    };
    let (alpha, gamma, gamma_integral, p, boxes, decay) = if st.sigma.is_empty() {
        let a = statement::constant_matrix(st);
        let rate = rates::linear(&a)?;
        let (d, p) = rates::linear_dissipation(&a, &rate.alpha)?;
        let decay = crate::checks::robust::Decay {
            alpha: to_f64(&rate.alpha),
            p: f64s(&rate.p),
        };
        (d.alpha, d.gamma.clone(), d.gamma, f64s(&p), Vec::new(), decay)
    } else {
        let Coefficients::Envelope { envelope: Ok(env), .. } = coefficients else {
            return None;
        };
        if env.boxes.len() != st.sigma.len() {
            return None;
        }
        let (alpha, aug) = rates::envelope(st, env)?;
        let d = rates::envelope_dissipation(st, env, &alpha, &aug)?;
        let pt = crate::kernel::rate::augmented_p(st, &d.aug);
        let boxes = env
            .boxes
            .iter()
            .zip(&st.sigma)
            .map(|((c, r), (_, sj))| (to_f64(c), if enters(sj, &pt) { to_f64(r) } else { f64::INFINITY }))
            .collect();
        let decay = crate::checks::robust::Decay {
            alpha: to_f64(&alpha),
            p: f64s(&crate::kernel::rate::augmented_p(st, &aug)),
        };
        (d.alpha, d.gamma, d.gamma_e, f64s(&pt), boxes, decay)
    };
    Some(crate::checks::robust::RobustCertificate {
        alpha: crate::kernel::rational::to_f64(&alpha),
        gamma: crate::kernel::rational::to_f64(&gamma),
        gamma_integral: crate::kernel::rational::to_f64(&gamma_integral),
        p,
        boxes,
        names: st.names.clone(),
        sigma_names: st.sigma.iter().map(|(n, _)| n.clone()).collect(),
        envelope_statement: statement,
        decay: Some(decay),
    })
}

/// The report of re-checking the certificate `certificate` (`cfbs check --json`, the
/// Python package's `check`): every claim's verdict and detail, every exact number as its
/// rational text beside its float, and the problems.
pub fn check_json(certificate: &str, gains_sha256: &str, report: &CheckReport) -> serde_json::Value {
    use crate::kernel::rational::{to_f64, to_string};
    let number = |x: &Option<crate::kernel::rational::Q>| match x {
        Some(q) => serde_json::json!({"exact": to_string(q), "float": to_f64(q)}),
        None => serde_json::Value::Null,
    };
    let claims: Vec<serde_json::Value> = report
        .claims
        .iter()
        .map(|c| {
            serde_json::json!({
                "id": c.id.to_string(),
                "verdict": c.outcome.verdict,
                "detail": c.outcome.detail,
                "rate": number(&c.outcome.rate),
                "gamma": number(&c.outcome.gain),
            })
        })
        .collect();
    let problems: Vec<serde_json::Value> = report
        .problems
        .iter()
        .map(|p| serde_json::json!({"at": p.at, "reason": p.reason}))
        .collect();
    serde_json::json!({
        "certificate": certificate,
        "gains_sha256": gains_sha256,
        "passed": report.passed(),
        "proved": report.proved(),
        "claims": claims,
        "problems": problems,
    })
}
