//! # cfbs: checked stability for behavior-based command-filtered backstepping
//!
//! Imports run one way, lowest layer first (docs/ARCHITECTURE.md; `tests/architecture.rs`
//! holds it): the trusted [`kernel`] and the built-in systems' [`derivations`] (together
//! the trusted base), the [`cfbs_core`] crate (the closed-loop traits
//! [`system`], the [`planner`], the [`sim`]ulator and the [`checks`], which evaluate the
//! same closed-loop and Lyapunov code on the states and the trace); the schema pieces
//! ([`scenario`], [`gains`], [`filter`]); the mission [`outcome`] and the [`report`]; the
//! certificate search ([`mod@certify`], on clarabel through [`sdp`] and [`sos`]); the [`run`]
//! engine and the [`campaign`] engine, which take the system they work on; the [`vehicle`]
//! traits and the [`vehicles`] cfbs ships (one folder each); then the application: the
//! [`registry`] that finds a vehicle by name, [`mod@regress`], and [`cli`], the `cfbs` binary,
//! which takes a registry so that a downstream crate ships its own with its vehicles added.
//!
//! For a user's own tests:
//!
//! ```no_run
//! let gains = cfbs::gains::parse(&std::fs::read_to_string("scenarios/gains/paper.toml").unwrap()).unwrap();
//! cfbs::certify(&gains).assert_proved();
//! let scenario = cfbs::load_scenario(std::path::Path::new("scenarios/auv_triangle.toml")).unwrap();
//! let report = cfbs::run_scenario(&scenario, "auv_triangle.toml", &[], None).unwrap();
//! assert_eq!(report.verdict, cfbs::report::RunVerdict::Passed); // not `not-verified`
//! ```

pub mod campaign;
pub mod certify;
#[cfg(feature = "cli")]
pub mod cli;
pub mod fault;
pub mod filter;
pub mod gains;
pub mod input;
pub mod navigation;
pub mod outcome;
pub mod poly;
pub mod registry;
pub mod regress;
pub mod report;
pub mod run;
pub mod scenario;
#[cfg(feature = "sos")]
pub mod sdp;
#[cfg(feature = "sos")]
pub mod sos;
pub mod vehicle;
pub mod vehicles;

pub use cfbs_core::{checks, planner, proof, real, seeded, sim, system};
pub use cfbs_derivations as derivations;
pub use cfbs_kernel as kernel;

pub use certify::certify;
pub use registry::Registry;
pub use regress::regress;
pub use vehicle::scenario::{run_scenario, Scenario};

/// Reads the scenario at `path` with the vehicles cfbs ships ([`Registry::builtin`]).
pub fn load_scenario(path: &std::path::Path) -> Result<Scenario, scenario::ScenarioError> {
    Registry::builtin().load_scenario(path)
}

/// Parses scenario `text` (`file` names it in errors), its referenced files in the current
/// folder, with the vehicles cfbs ships.
pub fn parse_scenario(text: &str, file: &str) -> Result<Scenario, scenario::ScenarioError> {
    parse_scenario_with(text, file, scenario::Files::Folder(std::path::Path::new(".")))
}

/// Parses scenario `text`, its referenced files from `files`, with the vehicles cfbs ships.
pub fn parse_scenario_with(text: &str, file: &str, files: scenario::Files<'_>) -> Result<Scenario, scenario::ScenarioError> {
    Registry::builtin().parse_scenario(text, file, files)
}
