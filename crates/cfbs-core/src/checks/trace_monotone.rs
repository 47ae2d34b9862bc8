//! Along a simulated trace, `V_i` of the active behavior never rises during an activation
//! by more than the integration tolerance [`trace_tolerance`].

use super::result::Figure;
use super::result::{num, times, trace_tolerance, CheckId, CheckResult};
use crate::sim::trace::Trace;

/// Largest rise of `V_b` above its running minimum over the rows `rows` of `trace`, and the
/// row where it happened.
pub fn largest_rise(trace: &Trace, b: usize, rows: std::ops::Range<usize>) -> (f64, usize) {
    let mut running_min = f64::INFINITY;
    let (mut rise, mut at) = (0.0f64, rows.start);
    for k in rows {
        let v = trace.v(k, b);
        running_min = running_min.min(v);
        if v - running_min > rise {
            rise = v - running_min;
            at = k;
        }
    }
    (rise, at)
}

/// The check for behavior `b` over all of its activations in `trace`.
pub fn check(trace: &Trace, b: usize) -> CheckResult {
    let name = &trace.behavior_names[b];
    let (mut worst_rise, mut worst_ratio, mut worst_t) = (0.0f64, 0.0f64, f64::NAN);
    let mut count = 0;
    let mut non_finite = None;
    for a in trace.activations.iter().filter(|a| a.behavior == b) {
        count += 1;
        if non_finite.is_none() {
            non_finite = (a.row_start..a.row_end)
                .find(|&k| !trace.v(k, b).is_finite())
                .map(|k| format!("V of {name} is {} at t = {:.6} s", trace.v(k, b), trace.t[k]));
        }
        let rows = a.row_start..a.row_end;
        let v_max = rows.clone().map(|k| trace.v(k, b)).fold(0.0, f64::max);
        let (rise, at) = largest_rise(trace, b, rows);
        let ratio = rise / trace_tolerance(v_max);
        if ratio > worst_ratio {
            (worst_ratio, worst_rise, worst_t) = (ratio, rise, trace.t[at]);
        }
    }
    let passed = worst_ratio <= 1.0;
    let summary = if count == 0 {
        format!("{name} was never active")
    } else if passed {
        format!(
            "V never rose during {count} activations of {name}: largest rise {worst_rise:.2e} ({:.1}% of tolerance)",
            100.0 * worst_ratio
        )
    } else {
        format!(
            "V rose by {worst_rise:.3e} at t = {worst_t:.6} s during an activation of {name} ({} x the tolerance)",
            times(worst_ratio, 1)
        )
    };
    let result = CheckResult::new(
        CheckId::LyapunovTrace,
        Some(name.clone()),
        passed,
        summary,
        vec![
            (Figure::ACTIVATIONS, count.into()),
            (Figure::MAX_RISE, num(worst_rise)),
            (Figure::MAX_RISE_T, num(worst_t)),
            (Figure::RISE_OVER_TOLERANCE, num(worst_ratio)),
        ],
    );
    match non_finite {
        Some(what) => result.not_finite(&what),
        None => result,
    }
}
