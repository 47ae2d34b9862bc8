//! The IMU (sec. 3.3.1): accelerometers and fiber-optic gyros sampled at every integration
//! step, each axis with white noise and a bias that is a random walk. Each output is the
//! mean over its sample period (the increments a strapdown IMU delivers), by the trapezoid
//! rule on the true motion at the period's ends: its start as the step begins, after the
//! sample and any reset that changed the thrust there ([`crate::system::Sampler::starts_step`]).

use super::eskf::ImuModel;
use super::truth::Truth;
use crate::scenario::{nonnegative, FieldError};
use crate::seeded::gaussian;
use nalgebra::Vector3;
use serde::Deserialize;

/// `[navigation.imu]`: the IMU's error model (the truth's and, unless a fault changes it,
/// the filter's).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImuConfig {
    /// Accelerometer noise density (m/s^2/sqrt(Hz)).
    pub accel_noise: f64,
    /// Gyro noise density (deg/s/sqrt(Hz)).
    #[serde(rename = "gyro_noise_deg", alias = "gyro_noise")]
    pub gyro_noise: f64,
    /// Accelerometer bias random walk (m/s^2/sqrt(s)).
    pub accel_walk: f64,
    /// Gyro bias random walk (deg/s/sqrt(s)).
    #[serde(rename = "gyro_walk_deg", alias = "gyro_walk")]
    pub gyro_walk: f64,
    /// Standard deviation of each accelerometer bias at the start (m/s^2).
    pub accel_bias: f64,
    /// Standard deviation of each gyro bias at the start (deg/s).
    #[serde(rename = "gyro_bias_deg", alias = "gyro_bias")]
    pub gyro_bias: f64,
}

impl Default for ImuConfig {
    /// A MEMS IMU of the class of Xsens's MTi (not a tactical-grade one): gyro noise 0.006
    /// deg/s/sqrt(Hz) (0.35 deg/sqrt(h); the MTi-1 datasheet states 0.007), bias 0.05 deg/s
    /// at the start; accelerometer noise 0.01 m/s^2/sqrt(Hz) (1 mg/sqrt(Hz), on the safe side
    /// of the MTi-1's 120 ug/sqrt(Hz) and the first MTi's 0.004 m/s^2/sqrt(Hz)), bias 5 mg.
    fn default() -> Self {
        ImuConfig {
            accel_noise: 0.01,
            gyro_noise: 0.006,
            accel_walk: 1e-4,
            gyro_walk: 1e-4,
            accel_bias: 0.05,
            gyro_bias: 0.05,
        }
    }
}

impl ImuConfig {
    /// Checks every field (finite, at least 0).
    pub fn validate(&self) -> Result<(), FieldError> {
        for (field, x) in [
            ("accel_noise", self.accel_noise),
            ("gyro_noise_deg", self.gyro_noise),
            ("accel_walk", self.accel_walk),
            ("gyro_walk_deg", self.gyro_walk),
            ("accel_bias", self.accel_bias),
            ("gyro_bias_deg", self.gyro_bias),
        ] {
            nonnegative(field, x)?;
            if x > 1e3 {
                return Err(FieldError::new(field, format!("{x} is more than the 1000 allowed")));
            }
        }
        Ok(())
    }

    /// The filter's model of it, in SI units.
    pub fn model(&self) -> ImuModel {
        ImuModel {
            accel_noise: self.accel_noise,
            gyro_noise: self.gyro_noise.to_radians(),
            accel_walk: self.accel_walk,
            gyro_walk: self.gyro_walk.to_radians(),
        }
    }
}

/// One IMU sample: specific force (m/s^2) and angular rate (rad/s), body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuSample {
    /// Specific force `R^T (a - g)` plus bias and noise.
    pub force: Vector3<f64>,
    /// Rate plus bias and noise.
    pub rate: Vector3<f64>,
}

/// The IMU's true biases, random walks driven by seeded noise.
#[derive(Clone, Debug, PartialEq)]
pub struct ImuTruth {
    /// Accelerometer bias (m/s^2).
    pub ba: Vector3<f64>,
    /// Gyro bias (rad/s).
    pub bg: Vector3<f64>,
    model: ImuModel,
    seed: u64,
}

/// Noise channels of the IMU in [`gaussian`].
const CHANNEL: u64 = 1000;

impl ImuTruth {
    /// Biases drawn from the configured spread at the start.
    pub fn new(cfg: &ImuConfig, seed: u64) -> Self {
        let g = |j: u64| gaussian(seed, -1, CHANNEL + j);
        ImuTruth {
            ba: Vector3::new(g(0), g(1), g(2)) * cfg.accel_bias,
            bg: Vector3::new(g(3), g(4), g(5)) * cfg.gyro_bias.to_radians(),
            model: cfg.model(),
            seed,
        }
    }

    /// Walks the biases over `h` s (epoch `k`).
    pub fn walk(&mut self, k: i64, h: f64) {
        let g = |j: u64| gaussian(self.seed, k, CHANNEL + 10 + j);
        let (sa, sg) = (self.model.accel_walk * h.sqrt(), self.model.gyro_walk * h.sqrt());
        self.ba += Vector3::new(g(0), g(1), g(2)) * sa;
        self.bg += Vector3::new(g(3), g(4), g(5)) * sg;
    }

    /// The noise-free output at `truth`: specific force `R^T (a - g)` and rate, each plus
    /// its bias.
    pub fn ideal(&self, truth: &Truth) -> ImuSample {
        let r = truth.q.to_rotation_matrix().into_inner();
        let specific = r.transpose() * (truth.accel - Vector3::new(0.0, 0.0, super::eskf::GRAVITY));
        ImuSample {
            force: specific + self.ba,
            rate: truth.omega + self.bg,
        }
    }

    /// The output of epoch `k` over an interval from `start` to `end` (noise-free outputs
    /// at its ends): their mean, as the increments a strapdown IMU integrates over its
    /// sample period `h`, plus white noise of the densities over that bandwidth.
    pub fn output(&self, start: &ImuSample, end: &ImuSample, k: i64, h: f64) -> ImuSample {
        let g = |j: u64| gaussian(self.seed, k, CHANNEL + 20 + j);
        let (sa, sg) = (self.model.accel_noise / h.sqrt(), self.model.gyro_noise / h.sqrt());
        ImuSample {
            force: 0.5 * (start.force + end.force) + Vector3::new(g(0), g(1), g(2)) * sa,
            rate: 0.5 * (start.rate + end.rate) + Vector3::new(g(3), g(4), g(5)) * sg,
        }
    }
}
