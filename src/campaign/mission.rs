//! One mission of a campaign, simulated and checked by the same code as `cfbs run`
//! ([`crate::run::check_structured`]), with the robust certificates shared between the
//! missions that fly the same gains ([`CertificateCache`]).

use super::margin::Margin;
use super::summary::{CheckEntry, MissionResult};
use crate::checks::robust::RobustCertificate;
use crate::checks::{CheckId, CheckResult, Status};
use crate::kernel::structure::ErrorStructure;
use crate::outcome::metrics;
use crate::report::RunVerdict;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::{Behavior, Structured};
use std::sync::{Arc, Mutex};

/// The structures of a loop's behaviors and their certificates (per behavior, on each of
/// its envelopes, narrowest first).
type Entry = (Vec<ErrorStructure>, Arc<Vec<Vec<RobustCertificate>>>);

/// The robust certificates of every loop structure seen so far: they depend on the
/// structures alone ([`crate::certify::robust_certificate_sets`]), so missions with equal
/// structures share one search and one exact check.
#[derive(Default)]
pub struct CertificateCache {
    seen: Mutex<Vec<Entry>>,
}

impl CertificateCache {
    /// The certificates of `sys`'s behaviors.
    pub fn get<S: Structured>(&self, sys: &S) -> Arc<Vec<Vec<RobustCertificate>>> {
        let key: Vec<ErrorStructure> = S::Behavior::ALL.iter().map(|&b| sys.structure(b)).collect();
        if let Some((_, c)) = self.lock().iter().find(|(k, _)| *k == key) {
            return c.clone();
        }
        // certified outside the lock (tens of ms); two threads may both certify a new
        // structure once, with the same result
        let certs = Arc::new(crate::certify::robust_certificate_sets(sys));
        let mut seen = self.lock();
        if !seen.iter().any(|(k, _)| *k == key) {
            seen.push((key, certs.clone()));
        }
        certs
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<Entry>> {
        // a panic while holding the lock cannot leave the list half-changed: push is the
        // only write
        self.seen.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// A checked mission: its checks, verdict and figures.
pub struct Checked {
    /// Every check.
    pub checks: Vec<CheckResult>,
    /// The run's verdict.
    pub verdict: RunVerdict,
    /// Tracking figures.
    pub metrics: Option<metrics::MissionMetrics>,
    /// The trace (for the detection comparison), if the simulation finished.
    pub trace: Option<Trace>,
}

/// Simulates `m` and runs every check, `mission_outcome` against `tol` among them.
pub fn check<S: crate::outcome::judge::Metrics>(
    m: &Mission<S>,
    thin: usize,
    cache: &CertificateCache,
    tol: &crate::outcome::Tolerances,
) -> Checked {
    let trace = match m.simulate() {
        Ok(t) => t,
        Err(e) => {
            let checks = vec![CheckResult::new(CheckId::Simulation, None, false, e.to_string(), Vec::new())];
            return Checked {
                verdict: RunVerdict::of(&checks),
                checks,
                metrics: None,
                trace: None,
            };
        }
    };
    let certs = crate::checks::robust::narrowest_holding(m, &trace, &cache.get(&m.system));
    let (mut checks, evaluation) = crate::run::check_structured(m, &trace, &certs, thin);
    let metrics = S::metrics(m, &trace);
    if let Some(mm) = &metrics {
        checks.push(crate::outcome::judge::judge(m, &trace, &evaluation, &certs, tol, mm).0);
    }
    Checked {
        verdict: RunVerdict::of(&checks),
        metrics,
        checks,
        trace: Some(trace),
    }
}

/// The failed checks of a run, as one line (`"iss_trace B1, no_zeno"`).
pub fn failed_checks(checks: &[CheckResult]) -> String {
    let names: Vec<String> = checks.iter().filter(|c| c.fails()).map(key).collect();
    names.join(", ")
}

/// Why a mission that did not pass is listed: the failed checks and the first one's
/// summary, or a check nothing judged and its summary (`mission_outcome`'s first, then a
/// robust check's, then the first); `None` for a passed one.
pub fn reason(checks: &[CheckResult], verdict: RunVerdict) -> Option<String> {
    let first = |c: &CheckResult| {
        let mut s: String = c.summary.chars().take(240).collect();
        if s.len() < c.summary.len() {
            s.push_str(" ...");
        }
        format!("{}: {s}", key(c))
    };
    match verdict {
        RunVerdict::Passed => None,
        RunVerdict::Failed => {
            let c = checks.iter().find(|c| c.fails())?;
            Some(format!("failed {} ({})", failed_checks(checks), first(c)))
        }
        RunVerdict::NotVerified => {
            // the mission's answer says most (a bound too wide, or none since the run left
            // the envelope), then a robust check's (where the run left it), then the first
            let rank = |c: &&CheckResult| match c.name {
                CheckId::MissionOutcome => 0,
                CheckId::IssTrace | CheckId::UltimateBound | CheckId::SwitchingIss => 1,
                _ => 2,
            };
            let c = checks
                .iter()
                .filter(|c| c.status == Status::OutsideAssumptions && c.covered_by.is_none())
                .min_by_key(rank)?;
            Some(format!("not verified ({})", first(c)))
        }
    }
}

/// `"check behavior"` or `"check"`.
pub fn key(c: &CheckResult) -> String {
    match &c.behavior {
        Some(b) => format!("{} {b}", c.name),
        None => c.name.to_string(),
    }
}

/// What the summary takes from a checked mission.
pub fn result(index: u64, checked: &Checked) -> MissionResult {
    let checks = checked
        .checks
        .iter()
        .map(|c| CheckEntry {
            key: key(c),
            status: c.status,
            covered: c.covered_by.is_some(),
            figure: Margin::for_check(c.name)
                .filter(|_| c.status != Status::OutsideAssumptions)
                .and_then(|m| m.of_check(c)),
        })
        .collect();
    let margins = Margin::ALL
        .into_iter()
        .filter_map(|m| m.of_mission(&checked.checks, checked.metrics.as_ref()).map(|v| (m, v)))
        .collect();
    MissionResult {
        index,
        verdict: checked.verdict,
        checks,
        margins,
        failure: None,
        detection: None,
    }
}

/// Whether two runs differ anywhere: length, switches or any state at any row.
pub fn traces_differ(a: &Trace, b: &Trace) -> bool {
    a.len() != b.len() || a.switches != b.switches || (0..a.len()).any(|k| a.state(k) != b.state(k))
}
