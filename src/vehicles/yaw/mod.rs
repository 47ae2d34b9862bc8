//! The land vehicle's yaw study of section 1.2.1: conventional backstepping against CFBS
//! as the command filters' natural frequency grows.

pub mod closed_loop;
pub mod controller;
pub mod figures;
pub mod plant;
pub mod scenario;

use crate::checks::{self, lyapunov_derivative, trace_monotone, CheckId, CheckResult, Figure};
use crate::fault::Fault;
use crate::report::{self, csv, OutputError, RunReport, SimStats};
use crate::run::{diverged, empty_report, input, loglog_fit, simulate_timed, RunError};
use crate::scenario::{from_toml, FieldError, Files};
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::vehicle::{Vehicle, VehicleScenario};
use scenario::YawScenario;
use serde_json::json;
use std::path::Path;

/// The yaw study, as the registry lists it (`example = "yaw"`).
pub struct Yaw;

impl Vehicle for Yaw {
    fn example(&self) -> &'static str {
        "yaw"
    }

    fn scenario(&self, text: &str, _files: Files<'_>) -> Result<Box<dyn VehicleScenario>, FieldError> {
        Ok(Box::new(scenario::build(from_toml(text)?)?))
    }
}

impl VehicleScenario for YawScenario {
    fn name(&self) -> &str {
        &self.header.name
    }

    fn faults(&self) -> &[Fault] {
        &self.header.faults
    }

    fn run(&self, faults: &[Fault], out: Option<&Path>, opts: &crate::run::RunOptions) -> Result<RunReport, RunError> {
        // a study of several runs: its rows are in its trace files, no table is kept
        run_study(&self.with_faults(faults).map_err(input)?, out, opts.trace_period)
    }
}

/// Runs the study: the BS loop and every CFBS loop, each checked, and the distance check.
fn run_study(s: &YawScenario, out: Option<&Path>, period: f64) -> Result<RunReport, RunError> {
    let mut checks_out = Vec::new();
    let (mut steps, mut seconds) = (0, 0.0);
    let mut check_loop = |label: &str, m: &Mission<closed_loop::YawLoop>| -> Option<Trace> {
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
        // V' + W = 0 proved through the code at the run's middle (the one activation)
        let seed = label.bytes().fold(0u64, |h, b| h.wrapping_mul(31).wrapping_add(u64::from(b)));
        let proofs: Vec<_> = checks::code_proof::proof_points(m, &trace, &m.system, 1)[0]
            .iter()
            .filter_map(|candidates| {
                checks::code_proof::prove_activation(candidates, |(segment, t, z)| {
                    crate::proof::prove_identity(&m.system, &m.planner.segments[*segment].mode, *t, z, seed)
                })
            })
            .collect();
        checks_out.extend(checks::code_proof::identity_check(label, &proofs, None));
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
    let figures = vec![
        (Figure::own("wn"), json!(wns)),
        (Figure::own("max_abs_psi_difference"), json!(max_diff)),
        (Figure::own("fitted_slope"), json!(slope)),
        (Figure::own("slope_range"), json!(s.slope_range)),
    ];
    let distance = CheckResult::new(
        CheckId::BsCfbsDistance,
        None,
        passed,
        format!("max |psi_CFBS - psi_BS| against wn: fitted log-log slope {slope:.3} (accepted [{lo}, {hi}]; O(1/wn) means -1)"),
        figures,
    );
    checks_out.push(match start_outside_claim(s) {
        Some(why) => distance.outside(&why),
        None => distance,
    });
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
        if report::plot::DRAWS {
            report.files.extend(figures::figures(dir, &curves, &max_diff, slope, intercept)?);
        } else {
            report.notes.push(report::plot::NOT_DRAWN.into());
        }
    }
    Ok(report)
}

/// Why the study starts outside the O(1/wn) claim, if it does. The reset starts each CFBS
/// heading filter at the plant's `(psi, r)`; where that is not the raw command's
/// `(psi_c^o(0), psi_c^o'(0))`, the filtered command closes the gap within `1/wn`, by a
/// torque that grows with `wn` and that BS never applies, and the runs differ by O(1) as
/// `wn` grows (measured: `max |psi_CFBS - psi_BS|` tends to 0.11 from `wn = 80` to 320 at
/// `r(0)` 0.5 away from the command's rate), not O(1/wn). The claim is for runs that start
/// where both controllers agree.
fn start_outside_claim(s: &YawScenario) -> Option<String> {
    let m = &s.backstepping;
    let (psi, r) = closed_loop::YawLoop::heading_and_rate(&m.initial);
    let (psi_c, rate_c) = (m.system.command.eval(0.0), m.system.command.derivative(0.0, 1));
    let agree = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
    (!(agree(psi, psi_c) && agree(r, rate_c))).then(|| {
        format!(
            "the CFBS filters start at the plant's (psi, r) = ({psi}, {r}) and the raw command at t = 0 is (psi_c, psi_c') = ({psi_c}, {rate_c}): the O(1/wn) distance is claimed for a start where both controllers agree"
        )
    })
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
