//! # cfbs: checked stability for behavior-based command-filtered backstepping
//!
//! Data flows one way: each of the [`vehicles`] (one folder each, listed in
//! [`vehicles::REGISTRY`]) composes its plant and controller (behaviors, command filters,
//! Lyapunov functions) into a hybrid closed loop ([`system`]); the [`planner`] decides the
//! switches; the [`sim`]ulator integrates the loop; the [`checks`] evaluate the same
//! closed-loop and Lyapunov code on the states and the trace; [`report`] writes the results.
//! [`scenario`] reads a mission file into all of these, [`campaign`] runs thousands, and
//! [`cli`] is the `cfbs` binary.
//! [`certify`] turns a gain set ([`gains`]) into claims re-verified in exact arithmetic
//! ([`kernel`], the trusted base), with floating-point search on clarabel ([`sdp`], [`sos`]).
//!
//! For a user's own tests:
//!
//! ```no_run
//! let gains = cfbs::gains::parse(&std::fs::read_to_string("scenarios/gains/paper.toml").unwrap()).unwrap();
//! cfbs::certify(&gains).assert_proved();
//! let scenario = cfbs::scenario::load(std::path::Path::new("scenarios/auv_triangle.toml")).unwrap();
//! let report = cfbs::run_scenario(&scenario, "auv_triangle.toml", &[], None).unwrap();
//! assert_eq!(report.verdict, cfbs::report::RunVerdict::Passed); // not `not-verified`
//! ```

pub mod campaign;
pub mod certify;
pub mod cli;
pub mod fault;
pub mod filter;
pub mod gains;
pub mod input;
pub mod linsolve;
pub mod navigation;
pub mod outcome;
pub mod poly;
pub mod report;
pub mod run;
pub mod scenario;
pub mod sdp;
pub mod sos;
pub mod vehicles;

pub use cfbs_core::{checks, planner, real, seeded, sim, system};
pub use cfbs_kernel as kernel;

pub use certify::certify;
pub use certify::regress::regress;
pub use run::run_scenario;
