//! Branicky's multiple-Lyapunov condition (Theorems 2 and 4): for each behavior, `V_i` at
//! its successive activation starts (after the reset) is non-increasing.

use super::result::Figure;
use super::result::{num, trace_tolerance, CheckId, CheckResult};
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::ClosedLoop;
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

/// How far the state at each start of behavior `b` is from a fixed point of the
/// Theorem-2/4 reset: the largest `|z_i - reset(z)_i| / (1 + |z_i|)` over the starts and
/// the state's entries, and where. 0 when the planner applied the reset at every start
/// (the reset is idempotent: it sets the filters, their rates and `xi` from the plant's
/// state, which it leaves alone), positive when it did not, whether or not `V` (which does
/// not depend on every entry the reset sets, such as the filter rates) shows it.
pub fn reset_defect<S: ClosedLoop>(m: &Mission<S>, trace: &Trace, b: usize) -> (f64, f64) {
    let mut worst = (0.0f64, f64::NAN);
    for a in trace.activations.iter().filter(|a| a.behavior == b) {
        let mode = &m.planner.segments[a.segment].mode;
        let z = trace.state(a.row_start);
        let mut reset = z.to_vec();
        m.system.reset(mode, a.t_start, &mut reset);
        let d = z
            .iter()
            .zip(&reset)
            .map(|(x, r)| (x - r).abs() / (1.0 + x.abs()))
            .fold(0.0f64, f64::max);
        if d > worst.0 {
            worst = (d, a.t_start);
        }
    }
    worst
}

/// The largest rise of `V` between successive starts beyond [`trace_tolerance`] of the
/// larger value, as `(index of the later start, rise)`; `None` when the values are
/// non-increasing.
pub fn worst_rise(starts: &[(f64, f64)]) -> Option<(usize, f64)> {
    let mut worst: Option<(usize, f64)> = None;
    for k in 1..starts.len() {
        let rise = starts[k].1 - starts[k - 1].1;
        // of the larger value: the later one, wherever V rose
        let tol = trace_tolerance(starts[k].1);
        if rise > tol && worst.is_none_or(|(_, r)| rise > r) {
            worst = Some((k, rise));
        }
    }
    worst
}

/// The check for behavior `b`: the reset was applied at every start (a planner property,
/// judged even outside the theorem's other assumptions), and `V_b` at successive starts is
/// non-increasing.
pub fn check<S: ClosedLoop>(m: &Mission<S>, trace: &Trace, b: usize) -> CheckResult {
    let name = &trace.behavior_names[b];
    let s = starts(trace, b);
    let worst = worst_rise(&s);
    let (defect, defect_t) = reset_defect(m, trace, b);
    let reset_ok = defect <= RESET_TOLERANCE;
    let passed = worst.is_none() && reset_ok;
    let mut summary = match worst {
        None => format!("V of {name} at its {} starts is non-increasing", s.len()),
        Some((k, rise)) => format!(
            "V of {name} rose from {:.6e} (start at t = {:.6} s) to {:.6e} (start at t = {:.6} s), by {rise:.3e}",
            s[k - 1].1,
            s[k - 1].0,
            s[k].1,
            s[k].0
        ),
    };
    if !reset_ok {
        summary = format!("the Theorem-2/4 reset was not applied at the start at t = {defect_t:.6} s (the state differs from its reset by {defect:.3e} relative); {summary}");
    }
    let clamped = trace.activations.iter().filter(|a| a.behavior == b).find_map(|a| {
        let mode = &m.planner.segments[a.segment].mode;
        m.system
            .reset_outside_assumptions(mode, a.t_start, trace.state(a.row_start))
            .map(|why| format!("{why} at the start at t = {:.3} s", a.t_start))
    });
    let values: Vec<Value> = s.iter().map(|(t, v)| serde_json::json!({"t": num(*t), "v": num(*v)})).collect();
    let result = CheckResult::new(
        CheckId::SwitchingNonincreasing,
        Some(name.clone()),
        passed,
        summary,
        vec![
            (Figure::STARTS, Value::Array(values)),
            (Figure::RESET_APPLIED, reset_ok.into()),
            (Figure::RESET_DEFECT, num(defect)),
        ],
    );
    if let Some((t, v)) = s.iter().find(|(_, v)| !v.is_finite()) {
        return result.not_finite(&format!("V of {name} at the start at t = {t:.6} s is {v}"));
    }
    // a planner that skipped the reset is judged whatever the state; a reset the loop
    // cannot carry out at that state is outside the theorem
    match clamped {
        Some(why) if reset_ok => result.outside(&why),
        _ => result,
    }
}

/// Largest relative `|z_i - reset(z)_i|` accepted at a start (rounding only).
pub const RESET_TOLERANCE: f64 = 1e-12;
