//! # cfbs: checked stability for behavior-based command-filtered backstepping
//!
//! Data flows one way: [`plant`] and [`controller`] (behaviors, command filters, Lyapunov
//! functions) are composed into a hybrid closed loop ([`system`]); the [`planner`] decides
//! the switches; the [`sim`]ulator integrates the loop; the [`checks`] evaluate the same
//! closed-loop and Lyapunov code on the states and the trace; [`report`] writes the results.
//! [`scenario`] reads a mission file into all of these, and [`cli`] is the `cfbs` binary.

pub mod certify;
pub mod checks;
pub mod cli;
pub mod controller;
pub mod exact;
pub mod fault;
pub mod gains;
pub mod planner;
pub mod plant;
pub mod poly;
pub mod real;
pub mod report;
pub mod run;
pub mod scenario;
pub mod sdp;
pub mod seeded;
pub mod sim;
pub mod sos;
pub mod system;
