//! Branicky's multiple-Lyapunov condition (Theorems 2 and 4): for each behavior, `V_i` at
//! its successive activation starts (after the reset) is non-increasing.

use super::{num, trace_tolerance, CheckResult};
use crate::sim::trace::Trace;
use serde_json::Value;

/// `(t, V_b)` at every start of behavior `b`.
pub fn starts(trace: &Trace, b: usize) -> Vec<(f64, f64)> {
    trace
        .activations
        .iter()
        .filter(|a| a.behavior == b)
        .map(|a| (a.t_start, trace.v(a.row_start, b)))
        .collect()
}

/// The check for behavior `b`.
pub fn check(trace: &Trace, b: usize) -> CheckResult {
    let name = &trace.behavior_names[b];
    let s = starts(trace, b);
    let mut worst: Option<(usize, f64)> = None;
    for k in 1..s.len() {
        let rise = s[k].1 - s[k - 1].1;
        let tol = trace_tolerance(s[k - 1].1.max(s[k].1));
        if rise > tol && worst.is_none_or(|(_, r)| rise > r) {
            worst = Some((k, rise));
        }
    }
    let passed = worst.is_none();
    let summary = match worst {
        None => format!("V of {name} at its {} starts is non-increasing", s.len()),
        Some((k, rise)) => format!(
            "V of {name} rose from {:.6e} (start at t = {:.6} s) to {:.6e} (start at t = {:.6} s), by {rise:.3e}",
            s[k - 1].1,
            s[k - 1].0,
            s[k].1,
            s[k].0
        ),
    };
    let values: Vec<Value> = s.iter().map(|(t, v)| serde_json::json!({"t": num(*t), "v": num(*v)})).collect();
    CheckResult::new(
        "switching_nonincreasing",
        Some(name.clone()),
        passed,
        summary,
        vec![("starts", Value::Array(values))],
    )
}
