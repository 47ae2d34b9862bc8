//! # cfbs-kernel: the trusted base of cfbs's stability certificates
//!
//! Everything a reader must trust to believe a `cfbs check` verdict is in this crate, its
//! dependencies (num-bigint/num-rational for exact arithmetic, serde/serde_json/toml for
//! reading files, sha2 for the gains hash) and the derivation of each system the
//! certificate is about (`cfbs-derivations` for the built-in systems, a vehicle's own crate
//! for its own). It knows no vehicle. It has no solver, simulator or plotter:
//! certificates are *found* elsewhere (cfbs's `certify`, with floating point and clarabel)
//! and only *checked* here.
//!
//! Data flows one way:
//! - [`gains`]: a gains file or a certificate's gains, every number an exact rational from
//!   its decimal text, in canonical form with its SHA-256;
//! - [`system`]: what each system's claims are derived from, read from its gains table by
//!   its [`system::Derivation`];
//! - [`statement`]: the complete list of claims those gains give, with the exact objects
//!   each is about ([`structure`] matrices, loop matrices, the [`envelope`]);
//! - [`verify`]: a claim's verdict from the evidence a certificate offers (`P`, `alpha`,
//!   `eps`, `tau`), decided by exact LDL^T ([`rational`], [`rate`]), or from the derived
//!   objects alone ([`margin`]: an actuator's commands within its limits);
//! - [`certificate`]: the file format, and [`certificate::check_with`], which trusts
//!   nothing in a file that it can derive itself.

pub mod certificate;
pub mod claim;
pub mod code;
pub mod envelope;
pub mod gains;
pub mod margin;
pub mod modp;
pub mod rate;
pub mod rational;
pub mod statement;
pub mod structure;
pub mod system;
pub mod unique_keys;
pub mod verify;

use std::fmt;

/// An error in one field of an input file: the field's dotted path and the reason.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldError {
    /// Dotted path of the field.
    pub field: String,
    /// What is wrong.
    pub reason: String,
}

impl FieldError {
    /// An error on `field`.
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// Prefixes the field path with `parent.`.
    pub fn within(mut self, parent: &str) -> Self {
        self.field = format!("{parent}.{}", self.field);
        self
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.reason)
    }
}

impl std::error::Error for FieldError {}

/// Why an exact check did not establish what it checks (the reason names the matrix and,
/// where there is one, the exact counter-witness).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NotShown {
    /// Why.
    pub reason: String,
}

impl NotShown {
    /// A failed check, for `reason`.
    pub fn new(reason: impl Into<String>) -> Self {
        Self { reason: reason.into() }
    }
}

impl fmt::Display for NotShown {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.reason)
    }
}

impl std::error::Error for NotShown {}
