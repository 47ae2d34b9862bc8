//! A user's own vehicle for cfbs, written outside the cfbs crate through its public traits
//! alone: a one-degree-of-freedom heave vehicle with two CFBS behaviors of its author's
//! writing ([`closed_loop`]), its gains file and the derivation its certificate is checked
//! with ([`gains`]), its scenario files ([`scenario`]) and its campaign generator
//! ([`campaign`]). [`Heave`] is what a registry lists: the `heave-cfbs` binary
//! (`examples/heave-cfbs`) is cfbs's command line with it added.

pub mod campaign;
pub mod closed_loop;
pub mod gains;
pub mod scenario;

use cfbs::campaign::Campaign;
use cfbs::kernel::system::Derivation;
use cfbs::scenario::{FieldError, Files};
use cfbs::vehicle::{Vehicle, VehicleScenario};

/// The heave vehicle, as a registry lists it (`example = "heave"`).
pub struct Heave;

impl Vehicle for Heave {
    fn example(&self) -> &'static str {
        "heave"
    }

    fn scenario(&self, text: &str, files: Files<'_>) -> Result<Box<dyn VehicleScenario>, FieldError> {
        Ok(Box::new(scenario::parse(text, files)?))
    }

    fn derivations(&self) -> Vec<&'static dyn Derivation> {
        vec![&gains::HeaveClaims]
    }

    fn flies_gains_file(&self) -> bool {
        true
    }

    fn campaign(&self, text: &str, files: Files<'_>) -> Option<Result<Box<dyn Campaign>, FieldError>> {
        Some(campaign::HeaveCampaign::parse(text, files).map(|c| Box::new(c) as Box<dyn Campaign>))
    }
}
