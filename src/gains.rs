//! Gains files (`scenarios/gains/*.toml`): the gain sets a user certifies, regression-checks
//! and flies. They are read by the trusted kernel ([`crate::kernel::gains`]), every number
//! an exact rational from its decimal text; this module gives the simulator its `f64`
//! views of them, the only place the gains pass through floating point.

use crate::filter::{CommandFilter, FilterLimits};
use crate::kernel::gains as exact;
use crate::kernel::rational::to_f64;
use crate::kernel::FieldError;
use crate::vehicles::auv::controller::AuvFilters;
use crate::vehicles::second_order::controller::{B1Gains, B2Gains};

pub use exact::{GainSet, RawSoB1, RawSoB2};

/// Parses a gains file's text.
pub fn parse(text: &str) -> Result<GainSet, FieldError> {
    exact::from_toml(text)
}

/// The planner's dwell in seconds, for the simulator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DwellSpec {
    /// Minimum dwell (s).
    pub min_dwell: f64,
    /// Guard hysteresis.
    pub hysteresis: f64,
}

impl From<&exact::Dwell> for DwellSpec {
    fn from(d: &exact::Dwell) -> Self {
        Self {
            min_dwell: to_f64(&d.min_dwell),
            hysteresis: to_f64(&d.hysteresis),
        }
    }
}

/// A command filter for the simulator.
pub fn filter(f: &exact::Filter) -> CommandFilter {
    CommandFilter::of_valid(
        to_f64(&f.wn),
        to_f64(&f.zeta),
        FilterLimits {
            magnitude: f.magnitude.as_ref().map(|(lo, hi)| (to_f64(lo), to_f64(hi))),
            rate: f.rate.as_ref().map(to_f64),
        },
    )
}

/// The AUV's command filters for the simulator.
pub fn auv_filters(f: &exact::AuvFilters) -> AuvFilters {
    AuvFilters {
        ne: filter(&f.ne),
        d: filter(&f.d),
        a: filter(&f.a),
        att: f.att.each_ref().map(filter),
        vel: f.vel.each_ref().map(filter),
        rate: f.rate.each_ref().map(filter),
    }
}

/// The second-order example's B1 for the simulator.
pub fn b1_gains(g: &exact::SoB1Gains) -> B1Gains {
    B1Gains {
        k1: to_f64(&g.k1),
        k2: to_f64(&g.k2),
        ki: to_f64(&g.ki),
        p2: to_f64(&g.p2),
        x1c_filter: filter(&g.x1c_filter),
        x2c_filter: filter(&g.x2c_filter),
    }
}

/// The second-order example's B2 for the simulator.
pub fn b2_gains(g: &exact::SoB2Gains) -> B2Gains {
    B2Gains {
        k2: to_f64(&g.k2),
        ki: to_f64(&g.ki),
        p2: to_f64(&g.p2),
        x2c_filter: filter(&g.x2c_filter),
    }
}

/// Builds and checks B1's and B2's gains as written in a scenario; `prefix` starts every
/// field name in errors.
pub fn second_order_gains(b1: &RawSoB1, b2: &RawSoB2, prefix: &str) -> Result<(B1Gains, B2Gains), FieldError> {
    let (g1, g2) = exact::second_order(b1, b2, prefix)?;
    Ok((b1_gains(&g1), b2_gains(&g2)))
}
