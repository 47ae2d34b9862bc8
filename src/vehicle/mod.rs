//! What a vehicle is to cfbs: its scenario files ([`Vehicle`], [`VehicleScenario`]), the
//! mission file of a structured closed loop ([`MissionFile`]: simulate, every check, the
//! trace, its metrics and figures), and the schema pieces every scenario file shares
//! ([`schema`]). The vehicles themselves (`crate::vehicles`) implement these traits; the
//! engines below take them as arguments and the registry above lists them.

/// Declares a closed loop's state layout: an index constant per named slot, numbered from
/// 0 in order, and `DIM`, the length of the state vector.
macro_rules! state_layout {
    ($($slot:ident),+ $(,)?) => {
        $crate::vehicle::state_layout!(@next 0usize, $($slot,)+);
    };
    (@next $i:expr, $slot:ident, $($rest:ident,)*) => {
        const $slot: usize = $i;
        $crate::vehicle::state_layout!(@next $i + 1, $($rest,)*);
    };
    (@next $i:expr,) => {
        /// Length of the state vector.
        pub const DIM: usize = $i;
    };
}
pub(crate) use state_layout;

pub mod scenario;
pub mod schema;

use crate::campaign::Campaign;
use crate::fault::Fault;
use crate::kernel::system::Derivation;
use crate::outcome::judge::{judge, Metrics};
use crate::report::figures::RobustSeries;
use crate::report::plot;
use crate::report::{OutputError, RunReport};
use crate::run::{input, run_mission, RunError};
use crate::scenario::{FieldError, Files};
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::Structured;
use schema::Header;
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

    /// The proofs through the code ([`crate::proof`]) of its behaviors flying the gains
    /// file `gains` (its text), for the certificate's code claims: each behavior's nominal
    /// loop at a proof point of the vehicle's own choosing. Empty by default, and for gains
    /// without the vehicle's table.
    fn code_proofs(&self, _gains: &str) -> Vec<CodeClaimProof> {
        Vec::new()
    }

    /// Whether its scenarios fly a gains file (`gains = "..."`), so that `cfbs regress` can
    /// fly them with another.
    fn flies_gains_file(&self) -> bool {
        false
    }

    /// Reads one of its campaign files (`cfbs campaign`), if it has a campaign generator.
    fn campaign(&self, _text: &str, _files: Files<'_>) -> Option<Result<Box<dyn Campaign>, FieldError>> {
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
    /// (without its verdict, scenario and file fields, which [`scenario::run_scenario`] fills in).
    fn run(&self, faults: &[Fault], out: Option<&Path>, opts: &crate::run::RunOptions) -> Result<RunReport, RunError>;
}

/// A vehicle's figures of a run (each vehicle's `figures`).
pub trait Figures: Structured + Sized {
    /// The run's figures into `dir`; returns the file names.
    fn figures(dir: &Path, m: &Mission<Self>, trace: &Trace, robust: &RobustSeries) -> Result<Vec<String>, OutputError>;
}

/// A vehicle's own checks of a run, beyond the core's (navigation consistency); none by
/// default.
pub trait OwnChecks: Structured + Sized {
    /// The checks of `trace`, a run of `m`.
    fn own_checks(_m: &Mission<Self>, _trace: &Trace) -> Vec<crate::checks::CheckResult> {
        Vec::new()
    }
}

/// A behavior's proof through the code, for a certificate: which system (the gains table)
/// and behavior it is of.
#[derive(Clone, Debug, PartialEq)]
pub struct CodeClaimProof {
    /// The system.
    pub system: String,
    /// The behavior.
    pub behavior: String,
    /// The proof.
    pub proof: crate::proof::CodeProof,
}

impl CodeClaimProof {
    /// The evidence a certificate carries for it ([`crate::kernel::code`]), or `None` for a
    /// proof whose path the proof does not cover (an approximation, a function it does not
    /// model: nothing to certify there).
    pub fn evidence(&self) -> Option<crate::kernel::code::CodeEvidence> {
        use crate::proof::Outcome;
        let p = &self.proof;
        let covered = |o: &Outcome| !matches!(o, Outcome::NotProved(_));
        if p.points.is_empty() || !covered(&p.identity) || !p.structure.as_ref().is_some_and(covered) {
            return None;
        }
        Some(crate::kernel::code::CodeEvidence {
            prime: p.prime,
            degree: u64::from(p.identity_degree.max(p.structure_degree)),
            points: p.points.clone(),
            decisions: p
                .sites
                .iter()
                .map(|(s, r)| format!("{s} ({} reads, {} to {})", r.count, r.least, r.greatest))
                .collect(),
        })
    }
}

/// The proofs through the code of each behavior of mission `m` (of system `system`) that
/// one of its segments runs, for a certificate: the nominal loop at the mission's initial
/// state with the segment's reset applied, moved by a tenth of the loop's perturbation
/// scale (the first of a few seeded moves whose path the proof covers), from a seed of the
/// system's and the behavior's names, so that `cfbs check` derives the same again.
pub fn code_proofs<L: crate::system::Structured>(m: &Mission<L>, system: &str) -> Vec<CodeClaimProof> {
    use crate::system::Behavior;
    let nominal = m.system.nominal();
    let scale: Vec<f64> = nominal.perturbation_scale().iter().map(|s| 0.1 * s).collect();
    let name_seed = |s: &str| {
        s.bytes()
            .fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3))
    };
    let mut out: Vec<CodeClaimProof> = Vec::new();
    for (k, seg) in m.planner.segments.iter().enumerate() {
        let b = nominal.behavior_of(&seg.mode);
        if out.iter().any(|c| c.behavior == b.name()) {
            continue;
        }
        let t = 0.0;
        let mut z = m.initial.clone();
        nominal.reset(&seg.mode, t, &mut z);
        let seed = crate::proof::seed_of(&[name_seed(system), name_seed(b.name())]);
        let candidates: Vec<Vec<f64>> = (0..4).map(|j| crate::checks::perturbed_state(&z, &scale, 7 * k + j)).collect();
        let proof = candidates
            .iter()
            .map(|at| crate::proof::prove(&nominal, &seg.mode, t, at, seed))
            .find(|p| p.approximation.is_none());
        if let Some(proof) = proof {
            out.push(CodeClaimProof {
                system: system.to_string(),
                behavior: b.name().to_string(),
                proof,
            });
        }
    }
    out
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

    fn run(&self, faults: &[Fault], out: Option<&Path>, opts: &crate::run::RunOptions) -> Result<RunReport, RunError> {
        let m = self.with_faults(faults).map_err(input)?;
        let mut report = run_mission(&self.header.description, &m, out, opts, |trace, robust, report, out| {
            report.mission = L::metrics(&m, trace);
            if let Some(metrics) = &mut report.mission {
                let tol = &self.header.tolerances;
                let (check, rows) = judge(&m, trace, &robust.evaluation, &robust.certs, tol, metrics);
                report.checks.push(check);
                metrics.guarantees = rows;
                // (2^17 corners per behavior: a figure for the written report only)
                if out.is_some() {
                    metrics.rates = crate::certify::vertex_rates(&m.system, &robust.certs, trace);
                }
            }
            report.checks.extend(L::own_checks(&m, trace));
            if let Some(dir) = out {
                if plot::DRAWS {
                    let (v, bound) = robust.evaluation.limit_series(trace);
                    report.files.extend(L::figures(dir, &m, trace, &RobustSeries { v, bound })?);
                    report
                        .files
                        .extend(crate::report::envelope::draw_envelope(dir, &m, trace, &robust.certs)?);
                } else {
                    report.notes.push(plot::NOT_DRAWN.into());
                }
            }
            Ok(())
        })?;
        report.notes.splice(0..0, self.header.notes.iter().cloned());
        Ok(report)
    }
}
