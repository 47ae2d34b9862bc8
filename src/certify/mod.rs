//! Stability certificates, found here and decided by the trusted kernel
//! ([`crate::kernel`]). [`certify`] asks the kernel for the complete list of claims a gain
//! set gives, searches evidence for each in floating point ([`rates`]), and lets the kernel
//! write every verdict and text; [`check`] is the kernel's, and trusts nothing in a file
//! that it can derive itself. A verdict is `proved` (exact), `refuted` (an exact
//! counter-witness) or `undecided`; nothing is `proved` on a floating tolerance.

pub mod rates;
pub mod regress;

use crate::gains::{self, GainSet};
use crate::kernel::statement::{self, Statement, Subject};
use crate::kernel::verify::Evidence;
use serde_json::{json, Value};
use std::path::Path;
use std::time::Instant;

pub use crate::kernel::certificate::{check, read, Certificate, CheckReport, ClaimRecord};
pub use crate::kernel::verify::Verdict;

/// The evidence for one claim, and how it was found (informative).
fn search(s: &Statement) -> (Evidence, Value) {
    let start = Instant::now();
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
            Some((alpha, eps, tau)) => (
                Evidence::EnvelopeRate { alpha, eps, tau },
                json!({"method": "generalized eigenvalue over a grid and pattern search of (eps, tau)", "seconds": start.elapsed().as_secs_f64()}),
            ),
            None => (
                Evidence::None,
                json!({"note": "no positive rate found with P~ = P + eps E on this envelope"}),
            ),
        },
        _ => (Evidence::None, Value::Null),
    }
}

/// Certifies every claim about `g`.
pub fn certify(g: &GainSet) -> Certificate {
    let evidence = statement::derive(g).iter().map(search).collect();
    Certificate::assemble(g, evidence, env!("CARGO_PKG_VERSION"))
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

/// Reads a gains file.
pub fn read_gains(path: &Path) -> Result<GainSet, CertifyError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| CertifyError::Unreadable {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    gains::parse(&text).map_err(|error| CertifyError::Field { file, error })
}

/// Reads a gains file and certifies it.
pub fn certify_file(path: &Path) -> Result<Certificate, CertifyError> {
    Ok(certify(&read_gains(path)?))
}
