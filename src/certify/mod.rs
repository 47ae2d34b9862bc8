//! Stability certificates: claims about a gain set, found with a floating-point solver
//! (clarabel) and then re-verified in exact rational arithmetic, so that a verdict never
//! rests on a solver tolerance. Each claim ends `proved`, `refuted` (only with an exact
//! counter-witness) or `undecided`.
//!
//! A certificate (`docs/CERTIFICATE.md`) holds the gains, a SHA-256 of their canonical
//! form, and every claim with its exact data; [`check`] re-verifies all of it without any
//! solver, re-deriving every matrix from the gains.

pub mod claims;
pub mod rates;
pub mod regress;

use crate::gains::{self, GainSet};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The certificate format's version.
pub const FORMAT_VERSION: u32 = 1;

/// A claim's verdict.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Verified exactly.
    Proved,
    /// Disproved by an exact counter-witness (in the claim's data).
    Refuted,
    /// Neither (the reason says why).
    Undecided,
}

/// One claim.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// Identifier, e.g. `auv/B2/rate/integral/q`.
    pub id: String,
    /// Kind: `structure`, `integral-rate`, `error-rate`, `switching`, `zeno`.
    pub kind: String,
    /// What is claimed, in words.
    pub statement: String,
    /// The exact data (rationals as strings) the verifier needs besides the gains.
    pub data: Value,
    /// The verdict.
    pub verdict: Verdict,
    /// Why (for refuted and undecided), or the margin (for proved).
    pub detail: String,
    /// Solver statistics (informative; the verdict does not use them).
    #[serde(default)]
    pub solver: Value,
}

/// A certificate file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// `"cfbs-certificate"`.
    pub format: String,
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// cfbs version that made it.
    pub cfbs_version: String,
    /// The gains, canonical form.
    pub gains: Value,
    /// SHA-256 of the canonical gains.
    pub gains_sha256: String,
    /// The claims.
    pub claims: Vec<Claim>,
}

impl Certificate {
    /// Whether every claim is proved.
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
    pub fn claim(&self, id: &str) -> Option<&Claim> {
        self.claims.iter().find(|c| c.id == id)
    }
}

/// Certifies every claim about `g`.
pub fn certify(g: &GainSet) -> Certificate {
    Certificate {
        format: "cfbs-certificate".into(),
        version: FORMAT_VERSION,
        cfbs_version: env!("CARGO_PKG_VERSION").into(),
        gains: g.canonical.clone(),
        gains_sha256: g.sha256(),
        claims: claims::all(g),
    }
}

/// Reads a gains file and certifies it.
pub fn certify_file(path: &std::path::Path) -> Result<Certificate, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let g = gains::parse(&text).map_err(|e| format!("{}: {}: {}", path.display(), e.field, e.reason))?;
    Ok(certify(&g))
}

/// The result of re-checking a certificate.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// One line per problem found (empty when everything re-verified as proved).
    pub problems: Vec<String>,
    /// Claims re-verified as proved.
    pub proved: usize,
    /// Claims in the certificate.
    pub total: usize,
}

/// Re-verifies `cert` exactly, without a solver: the hash of its gains, that `gains` (when
/// given, e.g. from `--gains FILE`) are the certified ones, and every claim from its data
/// and the gains. A claim passes only if it re-verifies as proved.
pub fn check(cert: &Certificate, gains_file: Option<&GainSet>) -> CheckReport {
    let mut problems = Vec::new();
    if cert.format != "cfbs-certificate" || cert.version != FORMAT_VERSION {
        problems.push(format!(
            "not a cfbs certificate of version {FORMAT_VERSION} (format {:?}, version {})",
            cert.format, cert.version
        ));
    }
    let hash = gains::sha256_hex(&cert.gains);
    if hash != cert.gains_sha256 {
        problems.push(format!(
            "gains altered: their SHA-256 is {hash}, the certificate says {}",
            cert.gains_sha256
        ));
    }
    if let Some(g) = gains_file {
        if g.sha256() != cert.gains_sha256 {
            problems.push(format!(
                "the gains file (SHA-256 {}) is not the certified gain set ({})",
                g.sha256(),
                cert.gains_sha256
            ));
        }
    }
    let g = match gains::from_canonical_json(&cert.gains) {
        Ok(g) => g,
        Err(e) => {
            problems.push(format!("gains unreadable: {}: {}", e.field, e.reason));
            return CheckReport {
                problems,
                proved: 0,
                total: cert.claims.len(),
            };
        }
    };
    let expected: Vec<String> = claims::all_ids(&g);
    for id in &expected {
        if cert.claim(id).is_none() {
            problems.push(format!("{id}: missing from the certificate"));
        }
    }
    let mut proved = 0;
    for c in &cert.claims {
        let (verdict, detail) = claims::verify(&g, c);
        if verdict == Verdict::Proved && c.verdict == Verdict::Proved {
            proved += 1;
        } else if c.verdict == Verdict::Proved {
            problems.push(format!("{}: claimed proved, re-verification gives {verdict:?}: {detail}", c.id));
        } else {
            problems.push(format!("{}: {:?} ({})", c.id, c.verdict, c.detail));
        }
    }
    CheckReport {
        problems,
        proved,
        total: cert.claims.len(),
    }
}
