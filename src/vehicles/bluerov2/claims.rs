//! The BlueROV2's gains file (`[bluerov2]`) and what its claims are derived from: the
//! trusted derivation is `cfbs_derivations::bluerov2` (proofs/bluerov2.md, R15); this
//! module gives the simulator its `f64` view of the exact gains.

use super::controller::{RovFilters, RovGains};
pub use crate::derivations::bluerov2::{envelope, structure, Claims, ExactGains, ANGULAR_COEFFICIENTS, ENVELOPE, SYSTEM};
use crate::kernel::rational::to_f64;

/// The gains the simulator flies.
pub fn flown(g: &ExactGains) -> [RovGains; 2] {
    [g.behaviors[0].map(to_f64), g.behaviors[1].map(to_f64)]
}

/// The command filters the simulator flies.
pub fn command_filters(g: &ExactGains) -> RovFilters {
    RovFilters {
        pose: g.filters[0].each_ref().map(crate::gains::filter),
        velocity: g.filters[1].each_ref().map(crate::gains::filter),
    }
}

/// The report's line on the saturation margins of the gains `gains` (a gains file's
/// canonical form) for the vehicle file `vehicle` (its canonical form), derived and decided
/// as `cfbs certify --vehicle` derives and decides them, and whether the mission starts
/// inside their level set (`start`, `V` at the first behavior's start) and flies with a
/// current or a model error (`departs`); `None` when the gains state no margins. An error
/// is the margins' field (a velocity filter without limits, say).
pub fn margins_note(
    gains: &serde_json::Value,
    vehicle: serde_json::Value,
    start: f64,
    departs: bool,
) -> Result<Option<String>, crate::kernel::FieldError> {
    use crate::kernel::system::Derivation;
    let mut table = gains.get(SYSTEM).cloned().unwrap_or_default();
    if table.get("saturation").is_none() {
        return Ok(None);
    }
    table["saturation"]["vehicle"] = vehicle;
    let margins = Claims.margins(&table)?;
    let mut proved = Vec::new();
    for m in &margins {
        let level = to_f64(&m.level);
        match crate::kernel::margin::decide(m) {
            Err(why) => {
                return Ok(Some(format!(
                    "saturation margins (as cfbs certify --vehicle finds them): not proved for {} on V <= {level}: {why}",
                    m.behavior
                )))
            }
            Ok(rooms) => {
                let least = rooms.iter().map(|r| r.above.min(r.below)).fold(f64::INFINITY, f64::min);
                proved.push(format!("{} {least:.2} N", m.behavior));
            }
        }
    }
    let Some(level) = margins.first().map(|m| to_f64(&m.level)) else {
        return Ok(None);
    };
    let inside = if start > level {
        format!("this mission starts at V = {start:.3e}, outside, so they do not cover it")
    } else if departs {
        format!("this mission starts at V = {start:.3e}, inside, but its current or model error moves V past the level, where they do not cover it (the robust checks carry the thrust delivered beside the thrust asked as a known input)")
    } else {
        format!("this mission starts at V = {start:.3e}, inside, so its nominal loop never asks a thrust beyond them (the propellers' lag is carried as a known input)")
    };
    Ok(Some(format!(
        "saturation margins (as cfbs certify --vehicle finds them): on V <= {level}, every thrust the controller asks is within the thrusters' limits, least room {}; {inside}",
        proved.join(", ")
    )))
}
