//! One `cfbs run`: simulate a scenario (with any faults), run every check, and write the
//! outputs. The CLI and the library's users call [`run_scenario`].

use crate::checks::{self, lyapunov_derivative, trace_monotone, CheckId, CheckResult};
use crate::fault::Fault;
use crate::report::{self, csv, figures, OutputError, RunReport, SimStats};
use crate::scenario::auv::AuvScenario;
use crate::scenario::second_order::SecondOrderScenario;
use crate::scenario::yaw::YawScenario;
use crate::scenario::{self, Scenario, ScenarioError};
use crate::sim::trace::Trace;
use crate::sim::{Mission, SimError};
use crate::system::auv::AuvLoop;
use crate::system::ClosedLoop;
use serde_json::json;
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
    let input = |e: scenario::FieldError| ScenarioError {
        file: file.to_string(),
        field: e.field,
        reason: e.reason,
    };
    let (faults, mut report) = match scn {
        Scenario::SecondOrder(s) => {
            let faults = scenario::merge_faults(&s.faults, faults);
            let mission = s.with_faults(&faults).map_err(input)?;
            (faults.clone(), run_second_order(s, &mission, out, period)?)
        }
        Scenario::Auv(s) => {
            let faults = scenario::merge_faults(&s.faults, faults);
            let mission = s.with_faults(&faults).map_err(input)?;
            let mut report = run_auv(s, &mission, out, period)?;
            report.notes.insert(0, s.dwell_source.clone());
            (faults.clone(), report)
        }
        Scenario::Yaw(s) => {
            let faults = scenario::merge_faults(&s.faults, faults);
            let study = s.with_faults(&faults).map_err(input)?;
            (faults.clone(), run_yaw(&study, out, period)?)
        }
    };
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

fn empty_report(checks: Vec<CheckResult>, steps: usize, seconds: f64) -> RunReport {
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
fn diverged(e: &SimError) -> CheckResult {
    CheckResult::new(CheckId::Simulation, None, false, e.to_string(), Vec::new())
}

fn simulate_timed<S: ClosedLoop>(m: &Mission<S>) -> (Result<Trace, SimError>, f64) {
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

/// Simulates a switching mission, runs every check and writes the trace; `extra` adds the
/// example's own figures (and mission metrics) once the trace exists.
fn run_mission<S: crate::system::Structured>(
    description: &str,
    m: &Mission<S>,
    out: Option<&Path>,
    period: f64,
    extra: impl FnOnce(&Trace, &checks::robust::Evaluation, &mut RunReport, Option<&Path>) -> Result<(), OutputError>,
) -> Result<RunReport, RunError> {
    let (trace, seconds) = simulate_timed(m);
    let trace = match trace {
        Ok(t) => t,
        Err(e) => return Ok(empty_report(vec![diverged(&e)], 0, seconds)),
    };
    let certs = crate::certify::robust_certificates(&m.system);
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
    extra(&trace, &evaluation, &mut report, out)?;
    Ok(report)
}

fn run_second_order(
    s: &SecondOrderScenario,
    m: &Mission<crate::system::second_order::SecondOrderLoop>,
    out: Option<&Path>,
    period: f64,
) -> Result<RunReport, RunError> {
    run_mission(&s.description, m, out, period, |trace, _, report, out| {
        if let Some(dir) = out {
            report.files.extend(figures::second_order(dir, m, trace)?);
        }
        Ok(())
    })
}

fn run_auv(s: &AuvScenario, m: &Mission<AuvLoop>, out: Option<&Path>, period: f64) -> Result<RunReport, RunError> {
    run_mission(&s.description, m, out, period, |trace, evaluation, report, out| {
        report.mission = Some(crate::report::metrics::auv(m, trace));
        if let Some(dir) = out {
            let (v, bound) = evaluation.series(trace);
            report
                .files
                .extend(figures::auv(dir, m, trace, &figures::RobustSeries { v, bound })?);
        }
        Ok(())
    })
}

/// Least-squares slope and intercept of `log10 y` against `log10 x`.
pub fn loglog_fit(x: &[f64], y: &[f64]) -> (f64, f64) {
    let lx: Vec<f64> = x.iter().map(|v| v.log10()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.log10()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    let slope = sxy / sxx;
    (slope, my - slope * mx)
}

fn run_yaw(s: &YawScenario, out: Option<&Path>, period: f64) -> Result<RunReport, RunError> {
    let mut checks_out = Vec::new();
    let (mut steps, mut seconds) = (0, 0.0);
    let mut check_loop = |label: &str, m: &Mission<crate::system::yaw::YawLoop>| -> Option<Trace> {
        let (trace, secs) = simulate_timed(m);
        seconds += secs;
        let trace = match trace {
            Ok(t) => t,
            Err(e) => {
                checks_out.push(diverged(&e));
                return None;
            }
        };
        steps += trace.steps;
        let mode = &m.planner.segments[0].mode;
        let stride = trace.len().div_ceil(checks::MAX_DERIVATIVE_SAMPLES).max(1);
        let samples: Vec<_> = (0..trace.len())
            .step_by(stride)
            .map(|k| lyapunov_derivative::derivative_at(&m.system, mode, trace.t[k], trace.state(k)))
            .collect();
        checks_out.push(lyapunov_derivative::check(label, &samples, "states along the trace"));
        let mut mono = trace_monotone::check(&trace, 0);
        mono.behavior = Some(label.to_string());
        checks_out.push(mono);
        Some(trace)
    };
    let bs = check_loop("BS", &s.backstepping);
    let cfbs: Vec<(f64, Option<Trace>)> = s.cfbs.iter().map(|(w, m)| (*w, check_loop(&format!("CFBS wn={w}"), m))).collect();
    let mut report = empty_report(Vec::new(), 0, 0.0);
    let (Some(bs), true) = (bs, cfbs.iter().all(|(_, t)| t.is_some())) else {
        report.checks = checks_out;
        return Ok(report);
    };
    let psi = 0;
    let mut curves = Vec::new();
    let mut max_diff = Vec::new();
    for (w, t) in &cfbs {
        let t = t.as_ref().expect("checked above");
        let n = t.len().min(bs.len());
        let diff: Vec<f64> = (0..n).map(|k| t.state(k)[psi] - bs.state(k)[psi]).collect();
        max_diff.push(diff.iter().fold(0.0f64, |a, d| a.max(d.abs())));
        let stride = n.div_ceil(4000).max(1);
        curves.push(figures::YawCurve {
            wn: *w,
            t: (0..n).step_by(stride).map(|k| t.t[k]).collect(),
            diff: (0..n).step_by(stride).map(|k| diff[k]).collect(),
        });
    }
    let wns: Vec<f64> = cfbs.iter().map(|(w, _)| *w).collect();
    let (slope, intercept) = loglog_fit(&wns, &max_diff);
    let [lo, hi] = s.slope_range;
    let passed = slope.is_finite() && (lo..=hi).contains(&slope);
    let mut figures_map = serde_json::Map::new();
    figures_map.insert("wn".into(), json!(wns));
    figures_map.insert("max_abs_psi_difference".into(), json!(max_diff));
    figures_map.insert("fitted_slope".into(), json!(slope));
    figures_map.insert("slope_range".into(), json!(s.slope_range));
    let mut distance = CheckResult::new(
        CheckId::BsCfbsDistance,
        None,
        passed,
        format!("max |psi_CFBS - psi_BS| against wn: fitted log-log slope {slope:.3} (accepted [{lo}, {hi}]; O(1/wn) means -1)"),
        Vec::new(),
    );
    distance.figures = figures_map;
    checks_out.push(distance);
    report.checks = checks_out;
    report.simulation = SimStats {
        steps,
        seconds,
        steps_per_second: if seconds > 0.0 { steps as f64 / seconds } else { 0.0 },
    };
    if let Some(dir) = out {
        let bytes = yaw_csv(&bs, &cfbs, period)?;
        let path = dir.join("trace.csv");
        report::write_atomic(&path, &bytes).map_err(|e| OutputError::io(&path, e))?;
        report.files.push("trace.csv".into());
        report.files.extend(figures::yaw(dir, &curves, &max_diff, slope, intercept)?);
    }
    Ok(report)
}

/// `t, psi_BS, r_BS, tau_BS` then `psi` of every CFBS run, at the CSV output rows of the BS run.
fn yaw_csv(bs: &Trace, cfbs: &[(f64, Option<Trace>)], period: f64) -> Result<Vec<u8>, OutputError> {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    let mut header = vec!["t".to_string(), "psi_bs".into(), "r_bs".into()];
    header.extend(cfbs.iter().map(|(wn, _)| format!("psi_cfbs_wn{wn}")));
    w.write_record(&header).map_err(|e| OutputError::encode("trace.csv", e))?;
    for k in csv::output_rows(bs, period) {
        let mut rec = vec![bs.t[k].to_string(), bs.state(k)[0].to_string(), bs.state(k)[1].to_string()];
        rec.extend(cfbs.iter().map(|(_, t)| t.as_ref().map_or(f64::NAN, |t| t.state(k)[0]).to_string()));
        w.write_record(&rec).map_err(|e| OutputError::encode("trace.csv", e))?;
    }
    w.into_inner().map_err(|e| OutputError::encode("trace.csv", e))
}
