//! No Zeno behavior: the planner's minimum dwell holds between switches, and any window of
//! length `T` holds at most `1 + T/dwell` switches.

use super::result::Figure;
use super::result::{num, CheckId, CheckResult};
use crate::sim::trace::Trace;

/// Times of the switches, with the mission start first.
fn switch_times(trace: &Trace) -> Vec<f64> {
    trace.switches.iter().map(|s| s.t).collect()
}

/// Largest number of switches in any window `[s, s + window)`.
pub fn max_in_window(times: &[f64], window: f64) -> usize {
    let mut best = 0;
    let mut j = 0;
    for i in 0..times.len() {
        while j < times.len() && times[j] < times[i] + window {
            j += 1;
        }
        best = best.max(j - i);
    }
    best
}

/// The check against the mission's required minimum dwell `dwell` (the specification,
/// not what a possibly broken planner enforced) and window length `window`.
pub fn check(trace: &Trace, dwell: f64, window: f64) -> CheckResult {
    let times = switch_times(trace);
    let mut gaps: Vec<f64> = Vec::with_capacity(times.len());
    let mut previous = trace.t.first().copied().unwrap_or(0.0);
    for &t in &times {
        gaps.push(t - previous);
        previous = t;
    }
    let min_gap = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    let in_window = max_in_window(&times, window);
    let bound = 1.0 + window / dwell;
    let dwell_ok = min_gap >= dwell - 1e-9;
    let window_ok = (in_window as f64) <= bound;
    let passed = dwell_ok && window_ok && trace.stopped_early.is_none();
    let summary = if let Some(why) = &trace.stopped_early {
        format!(
            "Zeno: {why}; {} switches, smallest time between switches {min_gap:.3e} s < dwell {dwell} s",
            times.len()
        )
    } else if passed {
        format!(
            "{} switches; smallest time between switches {} (dwell {dwell} s); at most {in_window} in any {window} s window (bound {bound:.1})",
            times.len(),
            if min_gap.is_finite() { format!("{min_gap:.3} s") } else { "n/a".into() }
        )
    } else {
        format!("{} switches; smallest time between switches {min_gap:.3e} s (dwell {dwell} s); {in_window} in a {window} s window (bound {bound:.1})", times.len())
    };
    CheckResult::new(
        CheckId::NoZeno,
        None,
        passed,
        summary,
        vec![
            (Figure::SWITCHES, times.len().into()),
            (Figure::MIN_TIME_BETWEEN_SWITCHES, num(min_gap)),
            (Figure::MIN_DWELL, num(dwell)),
            (Figure::WINDOW, num(window)),
            (Figure::MAX_SWITCHES_IN_WINDOW, in_window.into()),
            (Figure::WINDOW_BOUND, num(bound)),
        ],
    )
}
