//! The CETUS II AUV of chapters 3-5: the six-degree-of-freedom plant with five thrusters
//! (Table 3.1), behaviors B1 (trajectory), B2 (depth) and B3 (surface following), and the
//! surfaces B3 follows.

pub mod attitude;
pub mod campaign;
pub mod closed_loop;
pub mod controller;
pub mod figures;
pub mod hull;
pub mod metrics;
pub mod plant;
pub mod scenario;
pub mod scene;
pub mod surface;

use crate::kernel::system::Derivation;
use crate::scenario::{from_toml, FieldError, Files};
use crate::vehicle::{Vehicle, VehicleScenario};

/// The AUV, as the registry lists it (`example = "auv"`).
pub struct Auv;

impl Vehicle for Auv {
    fn example(&self) -> &'static str {
        "auv"
    }

    fn scenario(&self, text: &str, files: Files<'_>) -> Result<Box<dyn VehicleScenario>, FieldError> {
        Ok(Box::new(scenario::build(from_toml(text)?, files)?))
    }

    fn derivations(&self) -> Vec<&'static dyn Derivation> {
        vec![&crate::derivations::auv::Auv]
    }

    /// B1 and B2 in the default triangle, B3 over the pool bottom, flying `gains`.
    fn code_proofs(&self, gains: &str) -> Vec<crate::vehicle::CodeClaimProof> {
        let files = crate::scenario::embedded_with("gains/paper.toml", gains);
        let mut out: Vec<crate::vehicle::CodeClaimProof> = Vec::new();
        for text in [crate::scenario::DEFAULT_SCENARIO, crate::scenario::AUV_SURFACE] {
            let Ok(s) = from_toml(text).and_then(|raw| scenario::build(raw, Files::Memory(&files))) else {
                return Vec::new();
            };
            for c in crate::vehicle::code_proofs(&s.mission, crate::derivations::auv::Auv.system()) {
                if !out.iter().any(|o| o.behavior == c.behavior) {
                    out.push(c);
                }
            }
        }
        out
    }

    fn flies_gains_file(&self) -> bool {
        true
    }

    fn campaign(&self, text: &str, files: Files<'_>) -> Option<Result<Box<dyn crate::campaign::Campaign>, FieldError>> {
        Some(campaign::spec::Spec::parse(text, files).map(|s| Box::new(s) as Box<dyn crate::campaign::Campaign>))
    }
}
