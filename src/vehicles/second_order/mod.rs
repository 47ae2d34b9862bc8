//! The second-order example of chapter 2: `x1' = x2`, `x2' = f(x) + g(x) u` with two CFBS
//! behaviors (B1 position, B2 velocity) sharing one integral error.

pub mod closed_loop;
pub mod controller;
pub mod figures;
pub mod plant;
pub mod scenario;

use crate::kernel::system::Derivation;
use crate::scenario::{from_toml, FieldError, Files};
use crate::vehicle::{Vehicle, VehicleScenario};

/// The second-order example, as the registry lists it (`example = "second-order"`).
pub struct SecondOrder;

impl Vehicle for SecondOrder {
    fn example(&self) -> &'static str {
        "second-order"
    }

    fn scenario(&self, text: &str, _files: Files<'_>) -> Result<Box<dyn VehicleScenario>, FieldError> {
        Ok(Box::new(scenario::build(from_toml(text)?)?))
    }

    fn derivations(&self) -> Vec<&'static dyn Derivation> {
        vec![&crate::derivations::second_order::SecondOrder]
    }

    /// Both behaviors in the paper's mission, with its `[b1]` and `[b2]` tables those of
    /// the gains' `[second_order]`.
    fn code_proofs(&self, gains: &str) -> Vec<crate::vehicle::CodeClaimProof> {
        let system = crate::derivations::second_order::SecondOrder.system();
        let (Ok(g), Ok(mut paper)) = (
            gains.parse::<toml::Table>(),
            crate::scenario::SECOND_ORDER_PAPER.parse::<toml::Table>(),
        ) else {
            return Vec::new();
        };
        let Some(table) = g.get(system).and_then(toml::Value::as_table) else {
            return Vec::new();
        };
        for b in ["b1", "b2"] {
            if let Some(x) = table.get(b) {
                paper.insert(b.into(), x.clone());
            }
        }
        match toml::to_string(&paper)
            .map_err(|e| FieldError::new("(gains)", e.to_string()))
            .and_then(|t| from_toml(&t))
            .and_then(scenario::build)
        {
            Ok(s) => crate::vehicle::code_proofs(&s.mission, system),
            Err(_) => Vec::new(),
        }
    }
}
