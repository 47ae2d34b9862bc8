//! `cfbs._cfbs`: the extension module under the Python package `cfbs` (its
//! `python/cfbs/__init__.py` gives the Python types). Each function is one of the command
//! line's jobs, called on the library the command line calls: it reads its inputs, runs
//! with the GIL released, and returns the same JSON documents the command line writes
//! (the Python side turns their exact numbers into `fractions.Fraction`). A run's trace
//! comes back as one numpy array per column, each made from the run's own column without a
//! copy. A bad input raises `InputError(file, field, reason)`; a check that fails is a
//! result, not an exception.

use cfbs::campaign::{output, progress, Options, Shard};
use cfbs::fault::Fault;
use cfbs::registry::{Part, Registry};
use cfbs::run::{RunError, RunOptions};
use cfbs::scenario::Files;
use numpy::{IntoPyArray, PyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyOSError};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

create_exception!(_cfbs, InputError, PyException, "A bad input: its args are (file, field, reason).");

/// `InputError(file, field, reason)`.
fn input(file: impl Into<String>, field: impl Into<String>, reason: impl Into<String>) -> PyErr {
    InputError::new_err((file.into(), field.into(), reason.into()))
}

/// An output that could not be written (`OSError`).
fn output_error(e: impl std::fmt::Display) -> PyErr {
    PyOSError::new_err(e.to_string())
}

fn json<T: serde::Serialize + ?Sized>(v: &T) -> PyResult<String> {
    serde_json::to_string_pretty(v).map_err(output_error)
}

/// The faults named, each once, or `InputError` on the first unknown one.
fn faults(names: &[String]) -> PyResult<Vec<Fault>> {
    names
        .iter()
        .map(|n| n.parse::<Fault>().map_err(|e| input("(faults)", "faults", e.to_string())))
        .collect()
}

/// A file's text, read as the command line reads it (a regular file, at most its bound).
fn read_text(path: &str, what: &str) -> PyResult<String> {
    cfbs::input::read_text(Path::new(path)).map_err(|e| input(path, "(file)", format!("cannot read the {what}: {e}")))
}

/// A document given as a Python dict (sent here as JSON): its TOML text, as a file would hold it.
fn toml_of(json_text: &str, name: &str) -> PyResult<String> {
    let value: serde_json::Value = serde_json::from_str(json_text).map_err(|e| input(name, "(dict)", e.to_string()))?;
    toml::to_string(&value).map_err(|e| input(name, "(dict)", format!("not a TOML document: {e}")))
}

/// The trace of a run, in memory: the report (`report.json`'s document), the numeric
/// columns' names and arrays, and the active behavior at each row.
type RunOutput<'py> = (String, Vec<String>, Vec<Bound<'py, PyArray1<f64>>>, Vec<String>);

/// Runs a scenario: the file `path`, or the TOML document `text` (`name` in messages)
/// whose referenced files are read from `base` (else the embedded ones); writes the run's
/// folder into `out` when given.
#[pyfunction]
#[pyo3(signature = (path=None, text=None, name=None, base=None, faults=Vec::new(), trace_period=None, out=None))]
#[allow(clippy::too_many_arguments)]
fn run<'py>(
    py: Python<'py>,
    path: Option<String>,
    text: Option<String>,
    name: Option<String>,
    base: Option<String>,
    faults: Vec<String>,
    trace_period: Option<f64>,
    out: Option<String>,
) -> PyResult<RunOutput<'py>> {
    let registry = Registry::builtin();
    let faults = self::faults(&faults)?;
    let (file, scenario) = match (path, text) {
        (Some(p), None) => (p.clone(), registry.load_scenario(Path::new(&p))),
        (None, Some(t)) => {
            let file = name.unwrap_or_else(|| "<dict>".into());
            let t = toml_of(&t, &file)?;
            let files = match &base {
                Some(b) => Files::Folder(Path::new(b)),
                None => Files::Embedded,
            };
            (file.clone(), registry.parse_scenario(&t, &file, files))
        }
        _ => return Err(input("(scenario)", "scenario", "give a file's path or a dict")),
    };
    let scenario = scenario.map_err(|e| input(e.file, e.field, e.reason))?;
    let opts = RunOptions {
        trace_period: trace_period.unwrap_or(cfbs::report::csv::OUTPUT_PERIOD),
        table: true,
    };
    let out = out.map(PathBuf::from);
    let report = py
        .detach(|| cfbs::vehicle::scenario::run_scenario_with(&scenario, &file, &faults, out.as_deref(), &opts))
        .map_err(|e| match e {
            RunError::Input(e) => input(e.file, e.field, e.reason),
            other => output_error(other),
        })?;
    let text = json(&report)?;
    let table = report.table.unwrap_or_else(|| cfbs::report::table::TraceTable {
        behavior: Vec::new(),
        names: Vec::new(),
        columns: Vec::new(),
    });
    let arrays = table.columns.into_iter().map(|c| c.into_pyarray(py)).collect();
    Ok((text, table.names, arrays, table.behavior))
}

/// The gains file `path`, or the TOML document `text`, read with every vehicle's derivations.
fn gains(registry: &Registry, path: Option<String>, text: Option<String>) -> PyResult<Option<cfbs::certify::Gains>> {
    match (path, text) {
        (Some(p), None) => registry.read_gains(Path::new(&p)).map(Some).map_err(|e| certify_error(&p, e)),
        (None, Some(t)) => {
            let t = toml_of(&t, "<gains dict>")?;
            registry
                .parse_gains(&t)
                .map(Some)
                .map_err(|e| input("<gains dict>", e.field, e.reason))
        }
        (None, None) => Ok(None),
        _ => Err(input("(gains)", "gains", "give a file's path or a dict, not both")),
    }
}

fn certify_error(file: &str, e: cfbs::certify::CertifyError) -> PyErr {
    match e {
        cfbs::certify::CertifyError::Field { file, error } => input(file, error.field, error.reason),
        other => input(file, "(file)", other.to_string()),
    }
}

/// The gains `g` with the vehicle file `vehicle` written into their saturation margins
/// (`cfbs certify --vehicle`), when given.
fn with_vehicle(registry: &Registry, g: cfbs::certify::Gains, vehicle: Option<String>) -> PyResult<cfbs::certify::Gains> {
    match vehicle {
        Some(v) => registry.with_vehicle(&g, Path::new(&v)).map_err(|e| certify_error(&v, e)),
        None => Ok(g),
    }
}

/// Certifies a gains file (`path`) or document (`text`), with the vehicle file `vehicle`
/// its saturation margins are about when given: the certificate's JSON, as `cfbs certify`
/// writes it.
#[pyfunction]
#[pyo3(signature = (path=None, text=None, vehicle=None))]
fn certify(py: Python<'_>, path: Option<String>, text: Option<String>, vehicle: Option<String>) -> PyResult<String> {
    let registry = Registry::builtin();
    let g = gains(&registry, path, text)?.ok_or_else(|| input("(gains)", "gains", "give a file's path or a dict"))?;
    let g = with_vehicle(&registry, g, vehicle)?;
    let cert = py.detach(|| registry.certify(&g));
    json(&cert)
}

/// Re-checks the certificate `certificate` (its JSON text; `name` in messages), against
/// the gains file or document when given (with the vehicle file `vehicle` written into its
/// saturation margins): `cfbs check --json`'s document.
#[pyfunction]
#[pyo3(signature = (certificate, name, gains_path=None, gains_text=None, vehicle=None))]
fn check(
    py: Python<'_>,
    certificate: String,
    name: String,
    gains_path: Option<String>,
    gains_text: Option<String>,
    vehicle: Option<String>,
) -> PyResult<String> {
    let registry = Registry::builtin();
    let cert = cfbs::certify::read(certificate.as_bytes()).map_err(|e| input(&name, e.field, e.reason))?;
    let g = gains(&registry, gains_path, gains_text)?
        .map(|g| with_vehicle(&registry, g, vehicle))
        .transpose()?;
    let report = py.detach(|| registry.check(&cert, g.as_ref()));
    json(&cfbs::certify::check_json(&name, &cert.gains_sha256, &report))
}

/// Compares the gains files `baseline` and `candidate` claim by claim and over the
/// scenarios of the folder `scenarios` (with the vehicle file `vehicle` written into both
/// gain sets' saturation margins when given): `cfbs regress --json`'s document.
#[pyfunction]
#[pyo3(signature = (baseline, candidate, scenarios, threshold=None, vehicle=None))]
fn regress(
    py: Python<'_>,
    baseline: String,
    candidate: String,
    scenarios: String,
    threshold: Option<f64>,
    vehicle: Option<String>,
) -> PyResult<String> {
    let registry = Registry::builtin();
    let relative = threshold.unwrap_or(cfbs::regress::Thresholds::default().relative);
    if !(relative.is_finite() && relative >= 0.0) {
        return Err(input(
            "(threshold)",
            "threshold",
            format!("must be a finite number >= 0, got {relative}"),
        ));
    }
    let t = cfbs::regress::Thresholds {
        relative,
        ..Default::default()
    };
    let r = py.detach(|| {
        cfbs::regress::regress_with(
            &registry,
            (Path::new(&baseline), Path::new(&candidate)),
            vehicle.as_deref().map(Path::new),
            Path::new(&scenarios),
            t,
            &mut |_, _, _| {},
        )
    });
    match r {
        Ok(r) => json(&r),
        Err(cfbs::regress::RegressError::Gains(e)) => Err(certify_error(&baseline, e)),
        Err(cfbs::regress::RegressError::Scenario(e)) => Err(input(e.file, e.field, e.reason)),
        Err(e) => Err(input(&scenarios, "(scenarios)", e.to_string())),
    }
}

/// How a campaign shows its progress: `None` nothing, `True` a bar on a terminal (lines
/// otherwise), a callable told `(done, total)` after each mission.
fn progress_mode(progress: Option<Bound<'_, PyAny>>) -> PyResult<progress::Mode> {
    let Some(p) = progress else {
        return Ok(progress::Mode::Off);
    };
    if let Ok(on) = p.extract::<bool>() {
        return Ok(if on { progress::Mode::Auto } else { progress::Mode::Off });
    }
    if !p.is_callable() {
        return Err(input("(progress)", "progress", "must be None, a bool or a callable(done, total)"));
    }
    let f: Py<PyAny> = p.unbind();
    Ok(progress::Mode::Report(Arc::new(move |done, total| {
        Python::attach(|py| {
            if let Err(e) = f.call1(py, (done, total)) {
                // a broken progress function does not stop the campaign
                e.print(py);
            }
        })
    })))
}

/// Runs the campaign file `spec` (its `missions`, from its `first`, when given) on `jobs`
/// threads: the summary's JSON (`summary.json`), and the campaign's folder in `out` when
/// given, as `cfbs campaign` writes it.
#[pyfunction]
#[pyo3(signature = (spec, missions=None, first=None, jobs=None, faults=Vec::new(), shrink=true, out=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn campaign(
    py: Python<'_>,
    spec: String,
    missions: Option<u64>,
    first: Option<u64>,
    jobs: Option<usize>,
    faults: Vec<String>,
    shrink: bool,
    out: Option<String>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<String> {
    let registry = Registry::builtin();
    let faults = self::faults(&faults)?;
    if let Some(j) = jobs {
        let most = 4 * std::thread::available_parallelism().map_or(1, |n| n.get());
        if j == 0 || j > most {
            return Err(input("(jobs)", "jobs", format!("{j}: give 1 to {most} (four per core)")));
        }
    }
    let c = registry
        .load_campaign(Path::new(&spec), Part { first, missions })
        .map_err(|e| input(&spec, e.field, e.reason))?;
    let staging = out
        .as_ref()
        .map(|o| cfbs::report::staging::Staging::begin(Path::new(o)))
        .transpose()
        .map_err(output_error)?;
    let opts = Options {
        shard: Shard::ALL,
        faults,
        jobs,
        shrink,
        progress: progress_mode(progress)?,
        journal: staging.as_ref().map(|s| s.journal_path()),
        resume: false,
    };
    let outcome = py.detach(|| c.run(&opts)).map_err(|e| campaign_error(&spec, e))?;
    if let Some(s) = staging {
        py.detach(|| output::write_campaign(s, opts.shard, &outcome))
            .map_err(|e| campaign_error(&spec, e))?;
    }
    json(&outcome.summary)
}

fn campaign_error(spec: &str, e: cfbs::campaign::CampaignError) -> PyErr {
    match e {
        cfbs::campaign::CampaignError::Spec { file, error } => input(file, error.field, error.reason),
        cfbs::campaign::CampaignError::Mission(e) => input(e.file, e.field, e.reason),
        cfbs::campaign::CampaignError::Output(e) => output_error(e),
        other => input(spec, "(campaign)", other.to_string()),
    }
}

/// Searches an SOS Lyapunov function for the problem file `path` or TOML document `text`:
/// `cfbs sos --json`'s document.
#[pyfunction]
#[pyo3(signature = (path=None, text=None))]
fn sos(py: Python<'_>, path: Option<String>, text: Option<String>) -> PyResult<String> {
    let (name, text) = match (path, text) {
        (Some(p), None) => {
            let t = read_text(&p, "SOS problem")?;
            (p, t)
        }
        (None, Some(t)) => ("<dict>".to_string(), toml_of(&t, "<dict>")?),
        _ => return Err(input("(problem)", "problem", "give a file's path or a dict")),
    };
    let (problem, field) = cfbs::sos::parse(&text).map_err(|e| input(&name, e.field, e.reason))?;
    let r = py.detach(|| cfbs::sos::solve(&problem, &field));
    json(&r.to_json(&name))
}

/// The vehicles and faults this build knows, and its version.
#[pyfunction]
fn about() -> (String, Vec<String>, Vec<String>) {
    let registry = Registry::builtin();
    (
        env!("CARGO_PKG_VERSION").to_string(),
        registry.examples().into_iter().map(str::to_string).collect(),
        Fault::ALL.iter().map(|f| f.to_string()).collect(),
    )
}

#[pymodule]
fn _cfbs(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(certify, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(regress, m)?)?;
    m.add_function(wrap_pyfunction!(campaign, m)?)?;
    m.add_function(wrap_pyfunction!(sos, m)?)?;
    m.add_function(wrap_pyfunction!(about, m)?)?;
    Ok(())
}
