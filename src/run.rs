//! The run engine: simulate a mission of any structured closed loop, run every check
//! (nominal, robust, budgets) against its certified inequalities, and write its trace. A
//! vehicle's scenario runs through [`run_mission`].

use crate::checks::{self, CheckId, CheckResult};
use crate::report::{self, csv, OutputError, RunReport, SimStats};
use crate::scenario::{self, ScenarioError};
use crate::sim::trace::Trace;
use crate::sim::{Mission, SimError};
use crate::system::ClosedLoop;
use std::path::Path;
use std::time::Instant;

/// Why a run could not be carried out (as opposed to a check failing).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario or a fault is not usable.
    #[error("{0}")]
    Input(#[from] ScenarioError),
    /// An output could not be written.
    #[error("cannot write output: {0}")]
    Output(#[from] OutputError),
}

/// A scenario's field error (a fault it cannot take) as a run's input error; the run
/// names the file.
pub fn input(e: scenario::FieldError) -> RunError {
    RunError::Input(ScenarioError {
        file: String::new(),
        field: e.field,
        reason: e.reason,
    })
}

/// How a run writes its outputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// Time between `trace.csv` rows (s), besides the first and last row of every
    /// activation; at least one row per integration step is never exceeded.
    pub trace_period: f64,
    /// Keep the trace's rows at that period in the report ([`RunReport::table`]), for a
    /// caller that reads them in memory (the Python package) rather than from `trace.csv`.
    pub table: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            trace_period: csv::OUTPUT_PERIOD,
            table: false,
        }
    }
}

/// A report of `checks` over a simulation of `steps` steps in `seconds`, its other fields
/// empty for the run to fill in.
pub fn empty_report(checks: Vec<CheckResult>, steps: usize, seconds: f64) -> RunReport {
    RunReport {
        cfbs_version: env!("CARGO_PKG_VERSION"),
        scenario: String::new(),
        file: String::new(),
        faults: Vec::new(),
        passed: false,
        verdict: report::RunVerdict::Failed,
        checks,
        switches: Vec::new(),
        notes: Vec::new(),
        simulation: SimStats {
            steps,
            seconds,
            steps_per_second: if seconds > 0.0 { steps as f64 / seconds } else { 0.0 },
        },
        files: Vec::new(),
        mission: None,
        table: None,
    }
}

/// A failed `simulation` check for a run that could not finish.
pub fn diverged(e: &SimError) -> CheckResult {
    CheckResult::new(CheckId::Simulation, None, false, e.to_string(), Vec::new())
}

/// Simulates `m`, timing it.
pub fn simulate_timed<S: ClosedLoop>(m: &Mission<S>) -> (Result<Trace, SimError>, f64) {
    let start = Instant::now();
    let trace = m.simulate();
    (trace, start.elapsed().as_secs_f64())
}

/// Every check of a simulated mission of a structured loop: the nominal ones
/// ([`checks::check_structured_mission`], with the exact derivative at every `thin`-th row
/// [`checks::check_mission`] samples; 1 for all of them) and the robust ones against
/// `certs` (the loop's own certified dissipation inequalities,
/// [`crate::certify::robust_certificates`]), each not-applicable check marked with the
/// counterpart that judged it. Returns the robust evaluation too (for the figures).
pub fn check_structured<S: crate::system::Structured>(
    m: &Mission<S>,
    trace: &Trace,
    certs: &[Option<checks::robust::RobustCertificate>],
    thin: usize,
) -> (Vec<CheckResult>, checks::robust::Evaluation) {
    let mut all = checks::check_structured_mission(m, trace, thin);
    let evaluation = checks::robust::evaluate(m, trace, certs);
    all.extend(evaluation.checks(trace, certs));
    all.extend(checks::budget::check(m, trace, certs));
    checks::robust::mark_covered(&mut all);
    (all, evaluation)
}

/// A run's robust evaluation and the certificates it was made against.
pub struct Robust {
    /// The evaluation.
    pub evaluation: checks::robust::Evaluation,
    /// The behaviors' certified dissipation inequalities.
    pub certs: Vec<Option<checks::robust::RobustCertificate>>,
}

/// Simulates a switching mission, runs every check and writes the trace; `extra` adds the
/// vehicle's own figures (and mission metrics) once the trace exists.
pub fn run_mission<S: crate::system::Structured>(
    description: &str,
    m: &Mission<S>,
    out: Option<&Path>,
    opts: &RunOptions,
    extra: impl FnOnce(&Trace, &Robust, &mut RunReport, Option<&Path>) -> Result<(), OutputError>,
) -> Result<RunReport, RunError> {
    let (trace, seconds) = simulate_timed(m);
    let trace = match trace {
        Ok(t) => t,
        Err(e) => return Ok(empty_report(vec![diverged(&e)], 0, seconds)),
    };
    let sets = crate::certify::robust_certificate_sets(&m.system);
    let certs = checks::robust::narrowest_holding(m, &trace, &sets);
    let (all, evaluation) = check_structured(m, &trace, &certs, 1);
    let mut report = empty_report(all, trace.steps, seconds);
    report.switches = trace.switches.clone();
    report.notes.extend(m.system.lyapunov_note());
    report.notes.extend(trace.stopped_early.clone());
    if !description.trim().is_empty() {
        report.notes.push(description.trim().replace('\n', " "));
    }
    // the rows' outputs are evaluated once: into the table when the run keeps one, and the
    // file written from it
    let table = opts.table.then(|| csv::trace_table(m, &trace, opts.trace_period));
    if let Some(dir) = out {
        csv::write_trace(&dir.join("trace.csv"), m, &trace, opts.trace_period, table.as_ref())?;
        report.files.push("trace.csv".into());
    }
    report.table = table;
    extra(&trace, &Robust { evaluation, certs }, &mut report, out)?;
    Ok(report)
}

/// Least-squares slope and intercept of `log10 y` against `log10 x`.
pub fn loglog_fit(x: &[f64], y: &[f64]) -> (f64, f64) {
    let lx: Vec<f64> = x.iter().map(|&v| libm::log10(v)).collect();
    let ly: Vec<f64> = y.iter().map(|&v| libm::log10(v)).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    let slope = sxy / sxx;
    (slope, my - slope * mx)
}
