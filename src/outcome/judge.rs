//! What a vehicle's run did to its mission: the metrics a vehicle computes from its trace
//! ([`Metrics`]) and the `mission_outcome` check that holds them to the scenario's tolerances and, where
//! the run left the theorem's assumptions, to the certified bounds (docs/CHECKS.md).

use super::metrics::MissionMetrics;
use super::{check, table, ErrorStat, Guarantee, GuaranteeRow, Measured, Signal, Tolerances};
use crate::checks::robust::{Evaluation, RobustCertificate};
use crate::checks::CheckResult;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::Structured;

/// A vehicle's mission metrics of a run (each vehicle's `metrics`); none by default.
pub trait Metrics: Structured + Sized {
    /// The run's mission metrics, if the vehicle has any.
    fn metrics(_m: &Mission<Self>, _trace: &Trace) -> Option<MissionMetrics> {
        None
    }

    /// The signals the mission holds behavior `b` to (`mission_outcome` judges their
    /// compensated errors; the metrics report every tracking error): each signal, the
    /// error coordinates of [`Structured::errors`] whose Euclidean norm it is, and the
    /// factor to its unit (none by default).
    fn mission_signals(&self, _b: Self::Behavior) -> Vec<(Signal, Vec<usize>, f64)> {
        Vec::new()
    }
}

/// The `mission_outcome` check of `trace`, a run of `m` whose other checks gave the robust
/// `evaluation` against `certs`: its `metrics` against `tol`, and under a departure from
/// the theorem's assumptions (a departure, or a thruster at its limit) the certified
/// bounds the vehicle maps to its signals ([`Metrics::mission_signals`]).
pub fn judge<S: Metrics>(
    m: &Mission<S>,
    trace: &Trace,
    evaluation: &Evaluation,
    certs: &[Option<RobustCertificate>],
    tol: &Tolerances,
    metrics: &MissionMetrics,
) -> (CheckResult, Vec<GuaranteeRow>) {
    let departed = !m.system.departures().is_empty() || crate::checks::saturated_anywhere(m, trace);
    let (mut measured, mut guarantees) = (Measured::new(), Vec::new());
    for (b, name) in trace.behavior_names.iter().enumerate() {
        let behavior = crate::system::behavior::<S>(b);
        let signals = m.system.mission_signals(behavior);
        let mut nu = Vec::new();
        for a in trace.activations.iter().filter(|a| a.behavior == b) {
            for k in (a.row_start..a.row_end).filter(|&k| trace.t[k] - a.t_start >= metrics.settle) {
                m.system.errors_into(behavior, trace.state(k), &mut nu);
                for (s, coords, scale) in &signals {
                    // a coordinate the errors do not have (a vehicle's wrong index) is NaN: it fails
                    let x = scale * coords.iter().map(|&i| nu.get(i).map_or(f64::NAN, |v| v * v)).sum::<f64>().sqrt();
                    measured.entry(name.clone()).or_default().entry(*s).or_default().add(x, trace.t[k]);
                }
            }
        }
        if !departed {
            continue;
        }
        for (s, coords, scale) in signals {
            let g = match evaluation.bound_after(trace, certs, b, &coords, scale, metrics.settle) {
                Ok(Some(v)) => Guarantee::Bound(v),
                Ok(None) => continue,
                Err(why) => Guarantee::None(why),
            };
            guarantees.push((name.clone(), s, g));
        }
    }
    measured.values_mut().flat_map(|m| m.values_mut()).for_each(ErrorStat::finish);
    let guarantees = departed.then_some(guarantees);
    (
        check(tol, &measured, &metrics.excursions, &guarantees),
        table(tol, &measured, &guarantees),
    )
}
