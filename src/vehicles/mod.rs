//! The vehicles cfbs knows, each one folder: its plant, its controller (behaviors, command
//! filters, Lyapunov functions), its closed loop (the core traits), its scenario schema, its
//! figures and metrics, and how its gains' claims are derived. [`REGISTRY`] lists them;
//! `cfbs run`, `report`, `certify`, `check` and `regress` find a vehicle there and nowhere
//! else, so adding one is its folder and one line of [`REGISTRY`].

/// Declares a closed loop's state layout: an index constant per named slot, numbered from
/// 0 in order, and `DIM`, the length of the state vector.
macro_rules! state_layout {
    ($($slot:ident),+ $(,)?) => {
        $crate::vehicles::state_layout!(@next 0usize, $($slot,)+);
    };
    (@next $i:expr, $slot:ident, $($rest:ident,)*) => {
        const $slot: usize = $i;
        $crate::vehicles::state_layout!(@next $i + 1, $($rest,)*);
    };
    (@next $i:expr,) => {
        /// Length of the state vector.
        pub const DIM: usize = $i;
    };
}
pub(crate) use state_layout;

pub mod auv;
pub mod bluerov2;
pub mod second_order;
pub mod yaw;

use crate::fault::Fault;
use crate::kernel::system::Derivation;
use crate::outcome::Signal;
use crate::report::figures::RobustSeries;
use crate::report::metrics::MissionMetrics;
use crate::report::{OutputError, RunReport};
use crate::run::{input, run_mission, RunError};
use crate::scenario::{FieldError, Files};
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::Structured;
use std::any::Any;
use std::fmt::Debug;
use std::path::Path;

/// A vehicle: what its scenario files and gains tables are, and how it runs.
pub trait Vehicle: Sync {
    /// The scenario files' `example` value that selects this vehicle.
    fn example(&self) -> &'static str;

    /// Reads one of its scenario files (`text`, the referenced files from `files`), every
    /// field checked.
    fn scenario(&self, text: &str, files: Files<'_>) -> Result<Box<dyn VehicleScenario>, FieldError>;

    /// How the claims of its gains tables follow from them (empty: it has no gains file).
    fn derivations(&self) -> Vec<&'static dyn Derivation> {
        Vec::new()
    }

    /// Whether its scenarios fly a gains file (`gains = "..."`), so that `cfbs regress` can
    /// fly them with another.
    fn flies_gains_file(&self) -> bool {
        false
    }

    /// Reads one of its campaign files (`cfbs campaign`), if it has a campaign generator.
    fn campaign(&self, _text: &str, _files: Files<'_>) -> Option<Result<Box<dyn crate::campaign::Campaign>, FieldError>> {
        None
    }
}

/// A parsed scenario of some vehicle.
pub trait VehicleScenario: Any + Debug + Send + Sync {
    /// Its display name.
    fn name(&self) -> &str;

    /// The faults its file asks for.
    fn faults(&self) -> &[Fault];

    /// Simulates it with `faults` (the file's and the caller's, each once), runs every
    /// check, writes the trace and figures into `out` when given, and returns the report
    /// (without its verdict, scenario and file fields, which [`crate::run`] fills in).
    fn run(&self, faults: &[Fault], out: Option<&Path>, period: f64) -> Result<RunReport, RunError>;
}

/// What every scenario file gives besides its mission.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Display name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The faults the file asks for.
    pub faults: Vec<Fault>,
    /// Notes the report starts with (where the dwell came from, say).
    pub notes: Vec<String>,
    /// What the mission needs (`[tolerances]`), for a vehicle with mission metrics.
    pub tolerances: crate::outcome::Tolerances,
}

/// A vehicle's figures of a run (each vehicle's `figures`).
pub trait Figures: Structured + Sized {
    /// The run's figures into `dir`; returns the file names.
    fn figures(dir: &Path, m: &Mission<Self>, trace: &Trace, robust: &RobustSeries) -> Result<Vec<String>, OutputError>;
}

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
/// bounds the vehicle maps to its signals ([`Metrics::bounded_signals`]).
pub fn outcome<S: Metrics>(
    m: &Mission<S>,
    trace: &Trace,
    evaluation: &crate::checks::robust::Evaluation,
    certs: &[Option<crate::checks::robust::RobustCertificate>],
    tol: &crate::outcome::Tolerances,
    metrics: &MissionMetrics,
) -> (crate::checks::CheckResult, Vec<crate::outcome::GuaranteeRow>) {
    use crate::outcome::Guarantee;
    let departed = !m.system.departures().is_empty() || crate::checks::saturated_anywhere(m, trace);
    let (mut measured, mut guarantees) = (crate::outcome::Measured::new(), Vec::new());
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
    measured
        .values_mut()
        .flat_map(|m| m.values_mut())
        .for_each(crate::report::metrics::ErrorStat::finish);
    let guarantees = departed.then_some(guarantees);
    (
        crate::outcome::check(tol, &measured, &metrics.excursions, &guarantees),
        crate::outcome::table(tol, &measured, &guarantees),
    )
}

/// A vehicle's own checks of a run, beyond the core's (navigation consistency); none by
/// default.
pub trait OwnChecks: Structured + Sized {
    /// The checks of `trace`, a run of `m`.
    fn own_checks(_m: &Mission<Self>, _trace: &Trace) -> Vec<crate::checks::CheckResult> {
        Vec::new()
    }
}

/// The built-in faults a vehicle's loop can take ([`Fault`]).
pub trait Faults: crate::system::ClosedLoop + Sized {
    /// Puts fault `f` into mission `m`, or says (as an error on `faults`) why this vehicle
    /// cannot take it.
    fn inject(m: &mut Mission<Self>, f: Fault) -> Result<(), FieldError>;
}

/// A scenario file that is one mission of a structured closed loop: [`VehicleScenario`]
/// follows from it (simulate, every check, the trace, the vehicle's metrics and figures).
#[derive(Clone, Debug)]
pub struct MissionFile<L: crate::system::ClosedLoop> {
    /// Name, text, faults and notes.
    pub header: Header,
    /// The mission without faults.
    pub mission: Mission<L>,
}

impl<L: Faults + Clone> MissionFile<L> {
    /// The file of `header` and `mission`, once each fault it names is shown to apply.
    pub fn checked(header: Header, mission: Mission<L>) -> Result<Self, FieldError> {
        let file = MissionFile { header, mission };
        file.with_faults(&file.header.faults)?;
        Ok(file)
    }

    /// The mission with `faults` injected.
    pub fn with_faults(&self, faults: &[Fault]) -> Result<Mission<L>, FieldError> {
        let mut m = self.mission.clone();
        for f in faults {
            L::inject(&mut m, *f)?;
        }
        Ok(m)
    }
}

impl<L> VehicleScenario for MissionFile<L>
where
    L: Figures + Metrics + OwnChecks + Faults + Clone + Debug + Send + Sync + 'static,
    L::Mode: Send + Sync,
{
    fn name(&self) -> &str {
        &self.header.name
    }

    fn faults(&self) -> &[Fault] {
        &self.header.faults
    }

    fn run(&self, faults: &[Fault], out: Option<&Path>, period: f64) -> Result<RunReport, RunError> {
        let m = self.with_faults(faults).map_err(input)?;
        let mut report = run_mission(&self.header.description, &m, out, period, |trace, robust, report, out| {
            report.mission = L::metrics(&m, trace);
            if let Some(metrics) = &mut report.mission {
                let tol = &self.header.tolerances;
                let (check, rows) = outcome(&m, trace, &robust.evaluation, &robust.certs, tol, metrics);
                report.checks.push(check);
                metrics.guarantees = rows;
                // (2^17 corners per behavior: a figure for the written report only)
                if out.is_some() {
                    metrics.rates = crate::certify::vertex_rates(&m.system, &robust.certs, trace);
                }
            }
            report.checks.extend(L::own_checks(&m, trace));
            if let Some(dir) = out {
                let (v, bound) = robust.evaluation.limit_series(trace);
                report.files.extend(L::figures(dir, &m, trace, &RobustSeries { v, bound })?);
            }
            Ok(())
        })?;
        report.notes.splice(0..0, self.header.notes.iter().cloned());
        Ok(report)
    }
}

/// Every vehicle cfbs knows. Adding a vehicle: its folder, and its line here.
pub static REGISTRY: [&dyn Vehicle; 4] = [&second_order::SecondOrder, &yaw::Yaw, &auv::Auv, &bluerov2::BlueRov2];

/// The vehicle whose scenarios say `example = example`.
pub fn find(example: &str) -> Option<&'static dyn Vehicle> {
    REGISTRY.iter().copied().find(|v| v.example() == example)
}

/// The `example` values of [`REGISTRY`], for messages.
pub fn examples() -> Vec<&'static str> {
    REGISTRY.iter().map(|v| v.example()).collect()
}

/// Every registered vehicle's gains derivations: what `cfbs certify` and `cfbs check` read
/// gains files and certificates with.
pub fn derivations() -> Vec<&'static dyn Derivation> {
    REGISTRY.iter().flat_map(|v| v.derivations()).collect()
}
