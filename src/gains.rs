//! Gains files (`scenarios/gains/*.toml`): the gain sets a user certifies, regression-checks
//! and flies. They are read by the trusted kernel ([`crate::kernel::gains`]), every number
//! an exact rational from its decimal text; this module gives the simulator its `f64`
//! views of them, the only place the gains pass through floating point.

use crate::filter::{CommandFilter, FilterLimits};
use crate::kernel::gains as exact;
use crate::kernel::rational::to_f64;
use crate::kernel::FieldError;

pub use crate::derivations::GainSet;

/// Parses a gains file's text.
pub fn parse(text: &str) -> Result<GainSet, FieldError> {
    crate::derivations::from_toml(text)
}

/// A gains file's text from its canonical form (every exact decimal written as a number):
/// what a vehicle flies a certificate's gains as ([`crate::vehicle::Vehicle::code_proofs`]).
pub fn canonical_text(canonical: &serde_json::Value) -> String {
    fn value(v: &serde_json::Value) -> Option<toml::Value> {
        Some(match v {
            serde_json::Value::String(s) => match crate::kernel::rational::parse(s) {
                Some(q) if !s.contains('/') => toml::Value::Float(to_f64(&q)),
                _ => toml::Value::String(s.clone()),
            },
            serde_json::Value::Bool(b) => toml::Value::Boolean(*b),
            serde_json::Value::Number(n) => toml::Value::Float(n.as_f64()?),
            serde_json::Value::Array(a) => toml::Value::Array(a.iter().filter_map(value).collect()),
            serde_json::Value::Object(o) => toml::Value::Table(o.iter().filter_map(|(k, x)| Some((k.clone(), value(x)?))).collect()),
            serde_json::Value::Null => return None,
        })
    }
    match value(canonical) {
        Some(toml::Value::Table(t)) => toml::to_string(&t).unwrap_or_default(),
        _ => String::new(),
    }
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
