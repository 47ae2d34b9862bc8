//! # cfbs-derivations: the built-in systems' part of the trusted base
//!
//! The kernel (`cfbs-kernel`) knows no vehicle: it reads what a system's claims are about
//! from a [`Derivation`], the function from the system's gains table to its exact error
//! structures, integral loops, envelopes, switching weights and dwell. This crate holds
//! the derivations of the systems cfbs ships, each in its module, and nothing else:
//! - [`second_order`]: the second-order example (ch. 2), `[second_order]`;
//! - [`auv`]: the CETUS II AUV (ch. 3-5), `[auv]`;
//! - [`bluerov2`]: the BlueROV2 Heavy, `[bluerov2]`;
//! - [`remus100`]: the REMUS 100, `[remus100]`.
//!
//! Together with the kernel this is everything a reader must trust to believe a `cfbs check`
//! verdict about these systems; its size is stated in docs/CERTIFICATE.md. A vehicle of a
//! user's own brings its own derivation (the heave example's is in its crate).

pub mod auv;
pub mod bluerov2;
pub mod names;
pub mod remus100;
pub mod second_order;
pub mod table;
pub mod units;

use auv::gains::{AuvGains, RawAuv};
use cfbs_kernel::certificate::{self, Certificate, CheckReport};
use cfbs_kernel::gains;
use cfbs_kernel::statement::{self, Statement};
use cfbs_kernel::structure::ErrorStructure;
use cfbs_kernel::system::{Derivation, SystemClaims};
use cfbs_kernel::verify::Evidence;
use cfbs_kernel::FieldError;
use second_order::{RawSecondOrder, SecondOrderGains};
use serde::Deserialize;
use serde_json::Value;

/// Every built-in system's derivation: the second-order example, the AUV, the BlueROV2,
/// the REMUS 100.
pub const BUILT_IN: [&dyn Derivation; 4] = [&second_order::SecondOrder, &auv::Auv, &bluerov2::Claims, &remus100::Claims];

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[serde(default)]
    auv: Option<RawAuv>,
    #[serde(default)]
    second_order: Option<RawSecondOrder>,
}

/// A gains file of the second-order example and the AUV, typed, with its canonical form.
#[derive(Clone, Debug, PartialEq)]
pub struct GainSet {
    /// `[auv]`, if given.
    pub auv: Option<AuvGains>,
    /// `[second_order]`, if given.
    pub second_order: Option<SecondOrderGains>,
    /// The canonical form (see the module doc).
    pub canonical: Value,
}

impl GainSet {
    /// SHA-256 (hex) of the canonical form.
    pub fn sha256(&self) -> String {
        gains::sha256_hex(&self.canonical)
    }
}

/// Reads a TOML gains file of the built-in systems, every number from its literal text.
pub fn from_toml(text: &str) -> Result<GainSet, FieldError> {
    from_canonical(&gains::canonical_toml(text)?)
}

/// Builds a gain set from gains JSON (a certificate's `gains`, or a TOML file's tables),
/// checking every field. Its `canonical` is the canonical form of `v` (equal to `v` when
/// `v` is canonical).
pub fn from_canonical(v: &Value) -> Result<GainSet, FieldError> {
    let canonical = gains::canonicalize(v)?;
    let raw: RawFile = serde_path_to_error::deserialize(&canonical).map_err(|e| {
        let path = e.path().to_string();
        FieldError::new(if path == "." { "(gains file)".into() } else { path }, e.into_inner().to_string())
    })?;
    let auv = raw.auv.as_ref().map(auv::gains::read).transpose()?;
    let second_order = raw.second_order.as_ref().map(second_order::gains).transpose()?;
    if auv.is_none() && second_order.is_none() {
        return Err(FieldError::new("(gains file)", "needs an [auv] or a [second_order] table"));
    }
    Ok(GainSet {
        auv,
        second_order,
        canonical,
    })
}

/// The systems of a typed gain set, in a fixed order (second-order example, then AUV).
pub fn systems(g: &GainSet) -> Vec<SystemClaims> {
    let mut out = Vec::new();
    if let Some(so) = &g.second_order {
        out.push(second_order::claims(so));
    }
    if let Some(a) = &g.auv {
        out.push(auv::claims(a));
    }
    out
}

/// Every claim about the gain set `g`, in a fixed order.
pub fn derive(g: &GainSet) -> Vec<Statement> {
    statement::derive_systems(&systems(g))
}

/// Every behavior's structure of `g`'s `system` table, in behavior order; empty when the
/// gains do not have that system.
pub fn structures(g: &GainSet, system: &str) -> Vec<ErrorStructure> {
    systems(g)
        .into_iter()
        .filter(|s| s.system.as_str() == system)
        .flat_map(|s| s.behaviors.into_iter().map(|b| b.structure))
        .collect()
}

/// The certificate of `g` from `evidence` (one per derived statement, in order), with the
/// kernel's own verdicts and texts ([`Certificate::assemble_systems`]).
pub fn assemble(g: &GainSet, evidence: Vec<(Evidence, Value)>, cfbs_version: &str) -> Certificate {
    Certificate::assemble_systems(&g.canonical, &systems(g), evidence, cfbs_version)
}

/// Re-verifies a certificate of the built-in systems ([`certificate::check_with`] and
/// [`BUILT_IN`]), against the gains file when one is given.
pub fn check(cert: &Certificate, gains_file: Option<&GainSet>) -> CheckReport {
    certificate::check_with(cert, gains_file.map(|g| &g.canonical), &BUILT_IN)
}
