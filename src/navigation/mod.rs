//! Navigation in the loop (sec. 3.3): the vehicle's sensors, an error-state Kalman filter
//! that fuses them, and the checks that the filter is consistent. With a scenario's
//! `[navigation]` table the controller reads the filter's estimate while the plant
//! integrates the truth.
//!
//! Data flows one way: [`truth`] (what the plant does) -> [`imu`] and the aiding sensors
//! ([`pressure`], [`attitude`], [`dvl`], [`lbl`], each a [`sensor::Aiding`]) -> [`eskf`]
//! (the filter) -> [`navigator`] (the loop's discrete-time part, writing [`columns`]) ->
//! [`consistency`] (the checks on the trace). The range sensors ([`ranges`]) are sampled
//! beside them for B3.

pub mod attitude;
pub mod columns;
pub mod config;
pub mod consistency;
pub mod dvl;
pub mod eskf;
pub mod figures;
pub mod imu;
pub mod lbl;
pub mod navigator;
pub mod pressure;
pub mod ranges;
pub mod sensor;
pub mod truth;

pub use config::NavigationConfig;
pub use navigator::{Navigated, Navigator};
