//! The certificate file and its check.
//!
//! [`check_with`] derives the complete list of claims from the certificate's gains alone and
//! takes from the file only evidence. The file is refused, with a named reason, for a claim
//! the kernel did not derive, a derived claim it lacks, a duplicate, a kind, statement,
//! derived object, verdict or detail that differs from the kernel's, an unknown key, gains
//! that are not in canonical form or do not match their hash (or the `--gains` file).

use crate::claim::ClaimId;
use crate::gains;
use crate::statement::{self, Statement};
use crate::system::{self, Derivation, SystemClaims};
use crate::verify::{self, Evidence, Outcome, Verdict};
use crate::FieldError;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::{HashMap, HashSet};

/// `format` of a certificate.
pub const FORMAT: &str = "cfbs-certificate";

/// The certificate format's version.
pub const FORMAT_VERSION: u32 = 3;

/// The largest certificate file [`read`] accepts.
pub const MAX_BYTES: usize = 16 << 20;

/// The most claims a certificate may list.
pub const MAX_CLAIMS: usize = 1000;

/// One claim as the file records it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClaimRecord {
    /// The claim's id (see [`ClaimId`]).
    pub id: String,
    /// Its kind.
    pub kind: String,
    /// What is claimed (the kernel's words).
    pub statement: String,
    /// The objects the claim is about, as the kernel derives them from the gains.
    pub derived: Value,
    /// The evidence: the only part of a claim the kernel takes from the file.
    pub evidence: Value,
    /// The verdict.
    pub verdict: Verdict,
    /// Why (the kernel's words, from verified numbers).
    pub detail: String,
    /// How the evidence was found (informative: the kernel never reads it).
    #[serde(default)]
    pub solver: SolverNotes,
}

/// A claim's solver notes: kept as the file wrote them and never parsed, so that notes of
/// any depth (valid JSON the kernel has no use for) neither reject a certificate nor cost
/// a recursion.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SolverNotes(Box<serde_json::value::RawValue>);

impl SolverNotes {
    /// The notes of `v`.
    pub fn of(v: &Value) -> Self {
        Self(serde_json::value::to_raw_value(v).expect("a JSON value serializes"))
    }

    /// The notes' JSON text.
    pub fn text(&self) -> &str {
        self.0.get()
    }
}

impl Default for SolverNotes {
    fn default() -> Self {
        Self::of(&Value::Null)
    }
}

impl PartialEq for SolverNotes {
    fn eq(&self, other: &Self) -> bool {
        self.text() == other.text()
    }
}

/// A certificate file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Certificate {
    /// [`FORMAT`].
    pub format: String,
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// The cfbs version that wrote it (informative).
    pub cfbs_version: String,
    /// The gains in canonical form.
    pub gains: Value,
    /// SHA-256 of the canonical gains' compact JSON.
    pub gains_sha256: String,
    /// The claims.
    pub claims: Vec<ClaimRecord>,
}

impl Certificate {
    /// Writes the certificate of `systems` from `evidence` (one per derived statement, in
    /// order) with the kernel's own verdicts and texts; `solver` notes are informative.
    /// `canonical` is the gains in canonical form ([`gains::canonical_toml`]) and `systems` what their derivations read from it
    /// ([`system::derive_all`]).
    pub fn assemble_systems(
        canonical: &Value,
        systems: &[SystemClaims],
        evidence: Vec<(Evidence, Value)>,
        cfbs_version: &str,
    ) -> Certificate {
        Certificate::assemble(statement::derive_systems(systems), canonical, evidence, cfbs_version)
    }

    /// [`Certificate::assemble_systems`], then the claims proved through the code
    /// ([`statement::derive_code`]) of each behavior `code` gives evidence for, with the
    /// kernel's verdicts: a claim without evidence is left out (only the tool that runs a
    /// vehicle's code can make it).
    pub fn assemble_with_code(
        canonical: &Value,
        systems: &[SystemClaims],
        evidence: Vec<(Evidence, Value)>,
        code: impl Fn(&statement::Statement) -> Option<(Evidence, Value)>,
        cfbs_version: &str,
    ) -> Certificate {
        let mut statements = statement::derive_systems(systems);
        let mut evidence = evidence;
        for s in systems.iter().flat_map(statement::derive_code) {
            if let Some(e) = code(&s) {
                statements.push(s);
                evidence.push(e);
            }
        }
        Certificate::assemble(statements, canonical, evidence, cfbs_version)
    }

    /// The certificate of `statements` (as the kernel derives them: [`statement::derive_systems`],
    /// then [`statement::derive_margins`], then any claims through the code) from `evidence`,
    /// one per statement, with the kernel's own verdicts and texts.
    pub fn assemble(
        statements: Vec<statement::Statement>,
        canonical: &Value,
        evidence: Vec<(Evidence, Value)>,
        cfbs_version: &str,
    ) -> Certificate {
        let (ev, notes): (Vec<Evidence>, Vec<Value>) = evidence.into_iter().unzip();
        let outcomes = verify::evaluate(&statements, &ev);
        let claims = statements
            .iter()
            .zip(ev.iter().zip(notes))
            .zip(outcomes)
            .map(|((s, (e, solver)), o)| ClaimRecord {
                id: s.id.to_string(),
                kind: s.id.kind.name().into(),
                statement: s.text.clone(),
                derived: s.subject.to_json(),
                evidence: e.to_json(),
                verdict: o.verdict,
                detail: o.detail,
                solver: SolverNotes::of(&solver),
            })
            .collect();
        Certificate {
            format: FORMAT.into(),
            version: FORMAT_VERSION,
            cfbs_version: cfbs_version.into(),
            gains: canonical.clone(),
            gains_sha256: gains::sha256_hex(canonical),
            claims,
        }
    }

    /// Whether every claim is recorded as proved (use [`check_with`] to know whether it is).
    pub fn all_proved(&self) -> bool {
        self.claims.iter().all(|c| c.verdict == Verdict::Proved)
    }

    /// Panics with the list of claims that are not proved: for users' own tests.
    pub fn assert_proved(&self) {
        let open: Vec<String> = self
            .claims
            .iter()
            .filter(|c| c.verdict != Verdict::Proved)
            .map(|c| format!("{} ({:?}: {})", c.id, c.verdict, c.detail))
            .collect();
        assert!(open.is_empty(), "claims not proved: {}", open.join("; "));
    }

    /// A claim by id.
    pub fn claim(&self, id: &str) -> Option<&ClaimRecord> {
        self.claims.iter().find(|c| c.id == id)
    }
}

/// Why a certificate could not be read at all.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadError {
    /// Where (a JSON path, or `(file)`).
    pub field: String,
    /// Why.
    pub reason: String,
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.reason)
    }
}

/// Reads a certificate file's bytes: at most [`MAX_BYTES`] and [`MAX_CLAIMS`] claims, no
/// unknown key, every field of its type.
pub fn read(bytes: &[u8]) -> Result<Certificate, ReadError> {
    if bytes.len() > MAX_BYTES {
        return Err(ReadError {
            field: "(file)".into(),
            reason: format!("{} bytes; a certificate is at most {MAX_BYTES}", bytes.len()),
        });
    }
    let walked = crate::unique_keys::walk(bytes);
    if let crate::unique_keys::Walked::Repeat(at, key) = walked {
        return Err(ReadError {
            field: at,
            reason: format!("the key \"{key}\" appears twice in one object: a reader and the kernel could take different values"),
        });
    }
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let cert: Certificate = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        ReadError {
            field: if path == "." || path == "?" { "(file)".into() } else { path },
            reason: e.into_inner().to_string(),
        }
    })?;
    de.end().map_err(|e| ReadError {
        field: "(file)".into(),
        reason: e.to_string(),
    })?;
    if let crate::unique_keys::Walked::Unread(reason) = walked {
        return Err(ReadError {
            field: "(file)".into(),
            reason: format!("cannot be checked for repeated keys: {reason}"),
        });
    }
    if cert.claims.len() > MAX_CLAIMS {
        return Err(ReadError {
            field: "claims".into(),
            reason: format!("{} claims; a certificate lists at most {MAX_CLAIMS}", cert.claims.len()),
        });
    }
    Ok(cert)
}

/// One thing wrong with a certificate.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// The claim id or field it is about.
    pub at: String,
    /// Why.
    pub reason: String,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.at, self.reason)
    }
}

/// One derived claim as the kernel decided it.
#[derive(Clone, Debug, PartialEq)]
pub struct Checked {
    /// The claim.
    pub id: ClaimId,
    /// The kernel's outcome (undecided when the file's record of it was refused).
    pub outcome: Outcome,
}

/// The result of [`check_with`].
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// Every derived claim, in order (empty when the gains could not be read).
    pub claims: Vec<Checked>,
    /// Everything that is wrong with the file (empty for an honest certificate).
    pub problems: Vec<Problem>,
}

impl CheckReport {
    /// Claims proved.
    pub fn proved(&self) -> usize {
        self.claims.iter().filter(|c| c.outcome.verdict == Verdict::Proved).count()
    }

    /// Whether the certificate is honest and proves every claim.
    pub fn passed(&self) -> bool {
        self.problems.is_empty() && !self.claims.is_empty() && self.proved() == self.claims.len()
    }
}

fn problem(at: impl Into<String>, reason: impl Into<String>) -> Problem {
    Problem {
        at: at.into(),
        reason: reason.into(),
    }
}

/// Compares one record with the kernel's statement; `Err` names the first difference.
fn record_matches(s: &Statement, r: &ClaimRecord) -> Result<Evidence, FieldError> {
    if r.kind != s.id.kind.name() {
        return Err(FieldError::new(
            "kind",
            format!("{:?}, but this claim is of kind {:?}", r.kind, s.id.kind.name()),
        ));
    }
    if r.statement != s.text {
        return Err(FieldError::new("statement", "not the kernel's"));
    }
    if r.derived != s.subject.to_json() {
        return Err(FieldError::new("derived", "not the objects the gains give"));
    }
    Evidence::from_json(&s.subject, &r.evidence)
}

/// Re-verifies `cert` exactly: the gains (canonical form and hash, and `gains_file`'s, a
/// canonical form, when given), the complete list of claims `derivations` derive from them
/// (a table none of them reads is refused), and each claim from its evidence.
pub fn check_with(cert: &Certificate, gains_file: Option<&Value>, derivations: &[&dyn Derivation]) -> CheckReport {
    let mut problems = Vec::new();
    if cert.format != FORMAT || cert.version != FORMAT_VERSION {
        problems.push(problem(
            "format",
            format!(
                "not a {FORMAT} of version {FORMAT_VERSION} (format {:?}, version {})",
                cert.format, cert.version
            ),
        ));
    }
    let derived = gains::canonicalize(&cert.gains).and_then(|c| system::derive_all(&c, derivations).map(|s| (c, s)));
    let (canonical, systems) = match derived {
        Ok(x) => x,
        Err(e) => {
            problems.push(problem(format!("gains.{}", e.field), e.reason));
            return CheckReport {
                claims: Vec::new(),
                problems,
            };
        }
    };
    if canonical != cert.gains {
        problems.push(problem(
            "gains",
            "not in canonical form (numbers as exact decimals without exponent or trailing zeros)",
        ));
    }
    let hash = gains::sha256_hex(&canonical);
    if hash != cert.gains_sha256 {
        problems.push(problem(
            "gains_sha256",
            format!(
                "the gains' SHA-256 is {hash}, the certificate says {} (gains altered)",
                cert.gains_sha256
            ),
        ));
    }
    if let Some(f) = gains_file {
        let theirs = gains::sha256_hex(f);
        if theirs != hash {
            problems.push(problem(
                "gains",
                format!("the gains file (SHA-256 {theirs}) is not the certified gain set ({hash})"),
            ));
        }
    }
    // the claims through the code are checked where the certificate holds them
    let mut statements = statement::derive_systems(&systems);
    match statement::derive_margins(&canonical, derivations) {
        Ok(m) => statements.extend(m),
        Err(e) => problems.push(problem(format!("gains.{}", e.field), e.reason)),
    }
    let held: HashSet<&str> = cert.claims.iter().map(|c| c.id.as_str()).collect();
    statements.extend(
        systems
            .iter()
            .flat_map(statement::derive_code)
            .filter(|s| held.contains(s.id.to_string().as_str())),
    );
    let mut by_id: HashMap<&str, &ClaimRecord> = HashMap::with_capacity(cert.claims.len());
    for (k, r) in cert.claims.iter().enumerate() {
        if by_id.insert(r.id.as_str(), r).is_some() {
            problems.push(problem(format!("claims[{k}]"), format!("{} is listed twice", r.id)));
        }
    }
    let derived: HashSet<String> = statements.iter().map(|s| s.id.to_string()).collect();
    for (k, r) in cert.claims.iter().enumerate() {
        if !derived.contains(&r.id) {
            let why = match r.id.parse::<ClaimId>() {
                Err(e) => e.0,
                Ok(_) => "not a claim these gains give".into(),
            };
            problems.push(problem(format!("claims[{k}]"), format!("{}: {why}", r.id)));
        }
    }
    let mut evidence = Vec::with_capacity(statements.len());
    let mut refused = vec![false; statements.len()];
    for (i, s) in statements.iter().enumerate() {
        let id = s.id.to_string();
        match by_id.get(id.as_str()) {
            None => {
                problems.push(problem(&id, "missing from the certificate"));
                refused[i] = true;
                evidence.push(Evidence::None);
            }
            Some(r) => match record_matches(s, r) {
                Ok(e) => evidence.push(e),
                Err(why) => {
                    problems.push(problem(&id, why.to_string()));
                    refused[i] = true;
                    evidence.push(Evidence::None);
                }
            },
        }
    }
    let outcomes = verify::evaluate(&statements, &evidence);
    let mut claims = Vec::with_capacity(statements.len());
    for ((s, o), refused) in statements.iter().zip(outcomes).zip(refused) {
        let id = s.id.to_string();
        let outcome = if refused {
            Outcome {
                verdict: Verdict::Undecided,
                detail: "the certificate's record of this claim was refused".into(),
                rate: None,
                gain: None,
            }
        } else {
            let r = by_id[id.as_str()];
            if r.verdict != o.verdict {
                problems.push(problem(
                    &id,
                    format!("recorded as {:?}, the kernel finds {:?}: {}", r.verdict, o.verdict, o.detail),
                ));
            } else if r.detail != o.detail {
                problems.push(problem(&id, format!("the detail is not the kernel's (which reads: {})", o.detail)));
            }
            o
        };
        claims.push(Checked { id: s.id.clone(), outcome });
    }
    CheckReport { claims, problems }
}
