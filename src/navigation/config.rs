//! A scenario's `[navigation]` table: the sensor suite, the filter's initial uncertainty
//! and the consistency checks' settings. Every sub-table is optional; its defaults are a
//! CETUS II-like suite (sec. 3.3.1). Every number is checked, and an error names it.

use super::attitude::Attitude;
use super::dvl::Dvl;
use super::imu::ImuConfig;
use super::lbl::Lbl;
use super::pressure::Pressure;
use crate::scenario::{finite, FieldError};
use serde::Deserialize;

/// `[navigation.initial]`: standard deviations of the filter's initial error (the start
/// estimate is drawn from them, and the initial covariance is made of them).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialError {
    /// Position (m).
    pub position: f64,
    /// Velocity (m/s).
    pub velocity: f64,
    /// Attitude (deg).
    #[serde(rename = "attitude_deg", alias = "attitude")]
    pub attitude: f64,
}

impl Default for InitialError {
    fn default() -> Self {
        InitialError {
            position: 0.5,
            velocity: 0.05,
            attitude: 1.0,
        }
    }
}

/// `[navigation.checks]`: what `navigation_consistency` and `bias_convergence` hold the
/// filter to.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConsistencyConfig {
    /// Significance of `navigation_consistency`: the probability that a consistent filter
    /// fails it. Its NEES test and each sensor's NIS test are made at this divided by
    /// their number (Bonferroni).
    pub significance: f64,
    /// Number of batches of the NEES batch-means bounds reported beside the test's (at
    /// least 2; a run with fewer rows is too short for the test).
    pub nees_batches: usize,
    /// The biases must have converged by this time (s); the dissertation's filter took
    /// about 500 s (sec. 4.6).
    pub converge_within: f64,
    /// A gyro bias has converged once its estimate stays this close (deg/s).
    #[serde(rename = "gyro_bias_tolerance_deg", alias = "gyro_bias_tolerance")]
    pub gyro_bias_tolerance: f64,
    /// An accelerometer bias has converged once its estimate stays this close (m/s^2).
    pub accel_bias_tolerance: f64,
}

impl Default for ConsistencyConfig {
    fn default() -> Self {
        ConsistencyConfig {
            significance: 0.01,
            nees_batches: 10,
            converge_within: 500.0,
            gyro_bias_tolerance: 0.01,
            accel_bias_tolerance: 0.01,
        }
    }
}

/// The navigation system of a scenario.
#[derive(Clone, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct NavigationConfig {
    /// Seed of every sensor's noise and dropouts.
    #[serde(default)]
    pub seed: u64,
    /// The IMU.
    #[serde(default)]
    pub imu: ImuConfig,
    /// The pressure sensor.
    #[serde(default)]
    pub pressure: Pressure,
    /// The attitude sensor.
    #[serde(default)]
    pub attitude: Attitude,
    /// The DVL.
    #[serde(default)]
    pub dvl: Dvl,
    /// The altimeters.
    #[serde(default)]
    pub altimeters: super::ranges::Altimeters,
    /// The LBL system, if the scenario has transponders.
    #[serde(default)]
    pub lbl: Option<Lbl>,
    /// Initial error.
    #[serde(default)]
    pub initial: InitialError,
    /// Depth of a flat seafloor the DVL can lock on (m), besides the scenario's surfaces.
    #[serde(default)]
    pub seafloor_depth: Option<f64>,
    /// The checks' settings.
    #[serde(default)]
    pub checks: ConsistencyConfig,
    /// A defect of the filter's model (fault `nav-ignore-gyro-bias`): it takes the gyros
    /// to have no bias (no initial uncertainty, no random walk).
    #[serde(skip)]
    pub ignores_gyro_bias: bool,
}

impl NavigationConfig {
    /// The aiding sensors it has: pressure, attitude and the DVL always, the LBL with
    /// transponders.
    pub fn sensors(&self) -> Vec<super::sensor::SensorId> {
        use super::sensor::SensorId;
        let mut s = vec![SensorId::Pressure, SensorId::Attitude, SensorId::Dvl];
        s.extend(self.lbl.as_ref().map(|_| SensorId::Lbl));
        s
    }

    /// Checks every field; errors name it under `navigation.`.
    pub fn validate(&self) -> Result<(), FieldError> {
        let within = |e: FieldError, table: &str| e.within(table).within("navigation");
        self.imu.validate().map_err(|e| within(e, "imu"))?;
        self.pressure.validate().map_err(|e| within(e, "pressure"))?;
        self.attitude.validate().map_err(|e| within(e, "attitude"))?;
        self.dvl.validate().map_err(|e| within(e, "dvl"))?;
        self.altimeters.validate().map_err(|e| within(e, "altimeters"))?;
        if let Some(l) = &self.lbl {
            l.validate().map_err(|e| within(e, "lbl"))?;
        }
        let i = &self.initial;
        for (f, x) in [("position", i.position), ("velocity", i.velocity), ("attitude_deg", i.attitude)] {
            super::sensor::positive_at_most(f, x, 1e4).map_err(|e| within(e, "initial"))?;
        }
        if let Some(d) = self.seafloor_depth {
            finite("seafloor_depth", d).map_err(|e| e.within("navigation"))?;
            if d.abs() > 1e5 {
                return Err(FieldError::new(
                    "navigation.seafloor_depth",
                    format!("{d} m is deeper than any sea"),
                ));
            }
        }
        let c = &self.checks;
        if !(c.significance > 0.0 && c.significance < 0.5) {
            return Err(within(
                FieldError::new("significance", format!("must be in (0, 0.5), got {}", c.significance)),
                "checks",
            ));
        }
        if !(2..=1000).contains(&c.nees_batches) {
            return Err(within(
                FieldError::new("nees_batches", format!("must be 2 to 1000, got {}", c.nees_batches)),
                "checks",
            ));
        }
        for (f, x) in [
            ("converge_within", c.converge_within),
            ("gyro_bias_tolerance_deg", c.gyro_bias_tolerance),
            ("accel_bias_tolerance", c.accel_bias_tolerance),
        ] {
            super::sensor::positive_at_most(f, x, 1e9).map_err(|e| within(e, "checks"))?;
        }
        Ok(())
    }
}
