//! The REMUS 100's gains file (`[remus100]`) and what its claims are derived from: the
//! trusted derivation is `cfbs_derivations::remus100` (proofs/remus100.md, C9); this
//! module gives the simulator its `f64` view of the exact gains.

use super::controller::{RemusFilters, RemusGains};
pub use crate::derivations::remus100::{structure, Claims, ExactGains, SYSTEM};
use crate::kernel::rational::to_f64;

/// The gains the simulator flies.
pub fn flown(g: &ExactGains) -> [RemusGains; 2] {
    [g.behaviors[0].map(to_f64), g.behaviors[1].map(to_f64)]
}

/// The command filters the simulator flies, in the chains' order.
pub fn command_filters(g: &ExactGains) -> RemusFilters {
    let all: Vec<_> = g.filters.iter().flatten().map(crate::gains::filter).collect();
    RemusFilters(std::array::from_fn(|k| all[k]))
}
