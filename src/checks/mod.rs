//! The stability checks. Each evaluates the closed loop's own code (its vector field and
//! Lyapunov functions) or the simulator's trace of it; none has a copy of the equations.
//!
//! - [`lyapunov_derivative`]: at a state, `V_i'` by forward-mode automatic
//!   differentiation along the implemented vector field, against `-W_i`;
//! - [`trace_monotone`]: along a trace, `V_i` never rises during an activation;
//! - [`switching`]: `V_i` at successive starts of behavior `i` is non-increasing
//!   (Branicky's multiple-Lyapunov condition, Theorems 2 and 4);
//! - [`zeno`]: finitely many switches: the dwell between switches and the number in any
//!   window.

pub mod lyapunov_derivative;
pub mod switching;
pub mod trace_monotone;
pub mod zeno;

use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::ClosedLoop;
use serde::Serialize;
use serde_json::{Map, Value};

/// Largest relative residual `|V' + W| / scale` accepted as the identity `V' = -W`.
pub const DERIVATIVE_TOLERANCE: f64 = 1e-9;

/// Rise of `V` accepted along a trace, relative to the largest `V` of the activation
/// (plus [`TRACE_ABS_TOLERANCE`]): the RK4 local error at the scenario's step, not slack
/// in the theorem. See `docs/CHECKS.md` for how it was measured.
pub const TRACE_REL_TOLERANCE: f64 = 1e-9;

/// Absolute floor of the trace tolerance, for activations where `V` is ~0.
pub const TRACE_ABS_TOLERANCE: f64 = 1e-12;

/// Outcome of one check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckResult {
    /// Check name: `lyapunov_derivative`, `lyapunov_trace`, `switching_nonincreasing`, `no_zeno`.
    pub name: &'static str,
    /// The behavior it is about, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub behavior: Option<String>,
    /// Whether it passed.
    pub passed: bool,
    /// One line a person reads.
    pub summary: String,
    /// The measured figures.
    #[serde(flatten)]
    pub figures: Map<String, Value>,
}

impl CheckResult {
    fn new(name: &'static str, behavior: Option<String>, passed: bool, summary: String, figures: Vec<(&str, Value)>) -> Self {
        Self {
            name,
            behavior,
            passed,
            summary,
            figures: figures.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
        }
    }
}

/// `V`-rise tolerance along a trace for an activation whose largest `V` is `v_max`.
pub fn trace_tolerance(v_max: f64) -> f64 {
    TRACE_REL_TOLERANCE * v_max.abs() + TRACE_ABS_TOLERANCE
}

/// JSON number, or `null` for a non-finite value.
fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// Most states at which [`check_mission`] evaluates the exact derivative along a trace.
pub const MAX_DERIVATIVE_SAMPLES: usize = 20_000;

/// Every check of a simulated mission: per behavior the exact derivative at states along
/// the trace, `V` along the trace and `V` at the starts; then Zeno.
pub fn check_mission<S: ClosedLoop>(m: &Mission<S>, trace: &Trace) -> Vec<CheckResult> {
    let nb = trace.behavior_names.len();
    let stride = trace.len().div_ceil(MAX_DERIVATIVE_SAMPLES).max(1);
    let mut samples: Vec<Vec<lyapunov_derivative::DerivativeSample>> = vec![Vec::new(); nb];
    for a in &trace.activations {
        let mode = &m.planner.segments[a.segment].mode;
        for k in (a.row_start..a.row_end).step_by(stride) {
            samples[a.behavior].push(lyapunov_derivative::derivative_at(&m.system, mode, trace.t[k], trace.state(k)));
        }
    }
    let mut out = Vec::new();
    for (b, s) in samples.iter().enumerate() {
        if s.is_empty() {
            continue;
        }
        out.push(lyapunov_derivative::check(&trace.behavior_names[b], s, "states along the trace"));
        out.push(trace_monotone::check(trace, b));
        out.push(switching::check(trace, b));
    }
    out.push(zeno::check(trace, m.required_dwell, m.zeno_window));
    out
}
