//! The navigation block a loop holds in its state vector: what the controller reads (the
//! estimate's error in the controller's own quantities, held between samples) and what
//! the checks and figures read (standard deviations, NEES, each sensor's NIS, the biases).
//! Every entry's derivative is 0; only the navigator writes them.

use super::sensor::SensorId;

/// The controller's 12 measured quantities: position, attitude, body velocity, body rates.
pub const QUANTITIES: [&str; 12] = ["n", "e", "d", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"];

/// Error of each measured quantity (estimate minus truth).
pub const ERR: usize = 0;
/// One standard deviation of each, as the filter states it.
pub const SIGMA: usize = 12;
/// The NEES of the full error state.
pub const NEES: usize = 24;
/// Per aiding sensor: the last NIS, its degrees of freedom, the number of innovations so
/// far and how many the gate rejected.
pub const SENSORS: usize = 25;
/// Entries per sensor.
pub const PER_SENSOR: usize = 4;
/// Estimated biases `ba, bg`.
pub const BIAS_HAT: usize = SENSORS + PER_SENSOR * 4;
/// True biases.
pub const BIAS: usize = BIAS_HAT + 6;
/// Standard deviations of the bias estimates.
pub const BIAS_SIGMA: usize = BIAS + 6;
/// The three altimeters' ranges, then the DVL's four beams' ([`super::ranges`]).
pub const RANGES: usize = BIAS_SIGMA + 6;
/// Length of the block.
pub const LEN: usize = RANGES + 7;

const BIASES: [&str; 6] = ["ba_x", "ba_y", "ba_z", "bg_x", "bg_y", "bg_z"];

/// The block's entry names, in order (prefixed `nav_`).
pub fn names() -> Vec<String> {
    let mut v: Vec<String> = QUANTITIES.iter().map(|q| format!("nav_err_{q}")).collect();
    v.extend(QUANTITIES.iter().map(|q| format!("nav_sigma_{q}")));
    v.push("nav_nees".into());
    for s in SensorId::ALL {
        for what in ["nis", "dof", "count", "rejected"] {
            v.push(format!("nav_{what}_{}", s.name()));
        }
    }
    v.extend(BIASES.iter().map(|b| format!("nav_{b}_hat")));
    v.extend(BIASES.iter().map(|b| format!("nav_{b}")));
    v.extend(BIASES.iter().map(|b| format!("nav_sigma_{b}")));
    v.extend((0..3).map(|k| format!("nav_range_altimeter{k}")));
    v.extend((0..4).map(|k| format!("nav_range_dvl{k}")));
    v
}

/// Offset of sensor `s`'s entries.
pub fn sensor(s: SensorId) -> usize {
    SENSORS + PER_SENSOR * s as usize
}
