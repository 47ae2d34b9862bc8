//! # cfbs-core: the hybrid closed loop, its planner, simulator and stability checks
//!
//! Nothing here knows a vehicle. A vehicle implements [`system::ClosedLoop`] (its state
//! layout, behaviors, vector field, reset map and Lyapunov functions); the [`planner`]
//! decides the switches; the [`sim`]ulator integrates the loop; the [`checks`] evaluate the
//! same closed-loop and Lyapunov code on states and on the trace. Every piece is generic over
//! the system, so a vehicle defined outside this crate gets every check.

pub mod checks;
pub mod planner;
pub mod proof;
pub mod real;
pub mod seeded;
pub mod sim;
pub mod system;
