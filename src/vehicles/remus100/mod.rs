//! The REMUS 100 (Hydroid): a 1.6 m torpedo AUV, underactuated, steered by a tail rudder
//! and stern planes and driven by one propeller. Its plant is the one Fossen's Marine
//! Systems Simulator gives (proofs/remus100.md, M1-M8), with the numbers of
//! `scenarios/vehicles/remus100.toml`; its controller is three command-filtered
//! backstepping chains (heading, depth, speed; C1-C9) and its behaviors fly a lawn-mower
//! survey's lines and turns by line of sight.

pub mod claims;
pub mod closed_loop;
pub mod controller;
pub mod figures;
pub mod metrics;
pub mod plant;
pub mod scenario;

use crate::kernel::system::Derivation;
use crate::scenario::{from_toml, FieldError, Files};
use crate::vehicle::{Vehicle, VehicleScenario};

/// The REMUS 100, as the registry lists it (`example = "remus100"`).
pub struct Remus100;

impl Vehicle for Remus100 {
    fn example(&self) -> &'static str {
        "remus100"
    }

    fn scenario(&self, text: &str, files: Files<'_>) -> Result<Box<dyn VehicleScenario>, FieldError> {
        Ok(Box::new(scenario::build(from_toml(text)?, files)?))
    }

    fn derivations(&self) -> Vec<&'static dyn Derivation> {
        vec![&claims::Claims]
    }

    /// Both behaviors in the shipped survey, flying `gains`.
    fn code_proofs(&self, gains: &str) -> Vec<crate::vehicle::CodeClaimProof> {
        let files = crate::scenario::embedded_with("gains/remus100.toml", gains);
        match from_toml(crate::scenario::REMUS100_SURVEY).and_then(|raw| scenario::build(raw, Files::Memory(&files))) {
            Ok(s) => crate::vehicle::code_proofs(&s.mission, claims::SYSTEM),
            Err(_) => Vec::new(),
        }
    }

    fn flies_gains_file(&self) -> bool {
        true
    }
}
