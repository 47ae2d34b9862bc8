//! A parsed scenario file and its run: simulate it (with any faults), run every check, and
//! write the outputs. The CLI and the library's users call [`run_scenario`].

use super::VehicleScenario;
use crate::fault::Fault;
use crate::report::{self, OutputError, RunReport};
use crate::run::{RunError, RunOptions};
use crate::scenario::{self, ScenarioError};
use std::path::Path;

/// A parsed scenario file of some vehicle (the registry reads one by its `example`).
#[derive(Debug)]
pub struct Scenario(Box<dyn VehicleScenario>);

impl Scenario {
    /// The scenario `s` of its vehicle.
    pub fn new(s: Box<dyn VehicleScenario>) -> Self {
        Self(s)
    }

    /// Its display name.
    pub fn name(&self) -> &str {
        self.0.name()
    }

    /// The vehicle's scenario.
    pub fn vehicle(&self) -> &dyn VehicleScenario {
        &*self.0
    }

    /// The vehicle's own scenario type, if it is `T`.
    pub fn get<T: VehicleScenario>(&self) -> Option<&T> {
        let any: &dyn std::any::Any = &*self.0;
        any.downcast_ref()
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
    let staging = out.map(report::staging::Staging::begin).transpose()?;
    let out = staging.as_ref().map(|s| s.path());
    let faults = scenario::merge_faults(scn.vehicle().faults(), faults);
    let mut report = scn.vehicle().run(&faults, out, opts).map_err(|e| match e {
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
        report.files.push("report.html".into());
        let json = serde_json::to_vec_pretty(&report).map_err(|e| OutputError::encode("report.json", e))?;
        let write =
            |name: &str, bytes: &[u8]| report::write_atomic(&dir.join(name), bytes).map_err(|e| OutputError::io(&dir.join(name), e));
        write("report.json", &json)?;
        let markdown = report.markdown();
        write("report.md", markdown.as_bytes())?;
        let figures: Vec<String> = report.files.iter().filter(|f| f.ends_with(".png")).cloned().collect();
        let page = report::html::page(&format!("cfbs report: {}", report.scenario), &markdown, &figures, |name| {
            std::fs::read(dir.join(name)).ok()
        });
        write("report.html", page.as_bytes())?;
    }
    if let Some(s) = staging {
        s.commit()?;
    }
    Ok(report)
}
