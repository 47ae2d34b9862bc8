//! The pressure sensor: depth with white noise.

use super::eskf::{Jacobian, Nominal, DP};
use super::sensor::{Aiding, Linearized, Reading, SensorId};
use super::truth::{Scene, Truth};
use crate::scenario::FieldError;
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

/// `[navigation.pressure]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Pressure {
    /// Sample rate (Hz).
    pub rate: f64,
    /// Depth noise (m).
    pub sigma: f64,
    /// Probability a sample is lost.
    pub dropout: f64,
}

impl Default for Pressure {
    fn default() -> Self {
        Pressure {
            rate: 10.0,
            sigma: 0.02,
            dropout: 0.0,
        }
    }
}

impl Pressure {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), FieldError> {
        super::sensor::positive_at_most("rate", self.rate, 1e4)?;
        super::sensor::positive_at_most("sigma", self.sigma, 1e3)?;
        super::sensor::probability("dropout", self.dropout)
    }
}

impl Aiding for Pressure {
    fn id(&self) -> SensorId {
        SensorId::Pressure
    }
    fn period(&self) -> f64 {
        1.0 / self.rate
    }
    fn dropout(&self) -> f64 {
        self.dropout
    }
    fn measure(&self, truth: &Truth, _scene: &dyn Scene, noise: &mut dyn FnMut() -> f64) -> Option<Reading> {
        Some(Reading {
            values: vec![truth.p.z + self.sigma * noise()],
            parts: vec![0],
        })
    }
    fn linearize(&self, x: &Nominal, reading: &Reading) -> Linearized {
        let mut jacobian = Jacobian::zeros(1);
        jacobian[(0, DP + 2)] = 1.0;
        Linearized {
            residual: DVector::from_element(1, reading.values[0] - x.p.z),
            jacobian,
            noise: DMatrix::from_element(1, 1, self.sigma * self.sigma),
        }
    }
}
