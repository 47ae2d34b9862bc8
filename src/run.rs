//! One `cfbs run`: simulate a scenario (with any faults), run every check, and write the
//! outputs. The CLI and the library's users call [`run_scenario`].

use crate::checks::{self, CheckId, CheckResult};
use crate::fault::Fault;
use crate::report::{self, csv, OutputError, RunReport, SimStats};
use crate::scenario::{self, Scenario, ScenarioError};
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
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            trace_period: csv::OUTPUT_PERIOD,
        }
    }
}

/// Runs `scn` (read from `file`) with `faults` added to the file's; writes the outputs into
/// the folder `out` when given, in one step ([`report::staging`]: all of one run's files or
/// none). Returns the report (its `verdict` says passed, failed or not verified).
pub fn run_scenario(scn: &Scenario, file: &str, faults: &[Fault], out: Option<&Path>) -> Result<RunReport, RunError> {
    run_scenario_with(scn, file, faults, out, &RunOptions::default())
}

/// [`run_scenario`] with output options (`cfbs run --trace-period`).
pub fn run_scenario_with(
    scn: &Scenario,
    file: &str,
    faults: &[Fault],
    out: Option<&Path>,
    opts: &RunOptions,
) -> Result<RunReport, RunError> {
    if !(opts.trace_period.is_finite() && opts.trace_period > 0.0) {
        return Err(RunError::Input(ScenarioError {
            file: file.to_string(),
            field: "--trace-period".into(),
            reason: format!("must be a finite number of seconds > 0, got {}", opts.trace_period),
        }));
    }
    let period = opts.trace_period;
    let staging = out.map(report::staging::Staging::begin).transpose()?;
    let out = staging.as_ref().map(|s| s.path());
    let faults = scenario::merge_faults(scn.vehicle().faults(), faults);
    let mut report = scn.vehicle().run(&faults, out, period).map_err(|e| match e {
        RunError::Input(e) => RunError::Input(ScenarioError {
            file: file.to_string(),
            ..e
        }),
        other => other,
    })?;
    report.scenario = scn.name().to_string();
    report.file = file.to_string();
    report.faults = faults.iter().map(|f| f.to_string()).collect();
    for f in &faults {
        report
            .notes
            .push(format!("fault {f} injected on purpose; it must make {} fail", f.caught_by()));
    }
    report.passed = !report.checks.iter().any(|c| c.fails());
    report.verdict = report::RunVerdict::of(&report.checks);
    if let Some(dir) = out {
        report.files.push("report.md".into());
        let json = serde_json::to_vec_pretty(&report).map_err(|e| OutputError::encode("report.json", e))?;
        let write =
            |name: &str, bytes: &[u8]| report::write_atomic(&dir.join(name), bytes).map_err(|e| OutputError::io(&dir.join(name), e));
        write("report.json", &json)?;
        write("report.md", report.markdown().as_bytes())?;
    }
    if let Some(s) = staging {
        s.commit()?;
    }
    Ok(report)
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
    period: f64,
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
    if let Some(dir) = out {
        csv::write_trace(&dir.join("trace.csv"), m, &trace, period)?;
        report.files.push("trace.csv".into());
    }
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
