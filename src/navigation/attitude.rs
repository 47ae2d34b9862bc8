//! The attitude sensor and compass: roll, pitch and heading with white noise.

use super::eskf::{Jacobian, Nominal, DTH};
use super::sensor::{Aiding, Linearized, Reading, SensorId};
use super::truth::{Scene, Truth};
use crate::scenario::FieldError;
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

/// `[navigation.attitude]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Attitude {
    /// Sample rate (Hz).
    pub rate: f64,
    /// Roll and pitch noise (deg).
    #[serde(rename = "roll_pitch_deg", alias = "roll_pitch")]
    pub roll_pitch: f64,
    /// Heading noise (deg).
    #[serde(rename = "heading_deg", alias = "heading")]
    pub heading: f64,
    /// Probability a sample is lost.
    pub dropout: f64,
}

impl Default for Attitude {
    fn default() -> Self {
        Attitude {
            rate: 10.0,
            roll_pitch: 0.1,
            heading: 0.5,
            dropout: 0.0,
        }
    }
}

impl Attitude {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), FieldError> {
        super::sensor::positive_at_most("rate", self.rate, 1e4)?;
        super::sensor::positive_at_most("roll_pitch_deg", self.roll_pitch, 180.0)?;
        super::sensor::positive_at_most("heading_deg", self.heading, 180.0)?;
        super::sensor::probability("dropout", self.dropout)
    }

    fn sigmas(&self) -> [f64; 3] {
        [self.roll_pitch, self.roll_pitch, self.heading].map(f64::to_radians)
    }
}

/// `a` wrapped into `(-pi, pi]`.
pub fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

/// `T(Theta)`, the map from body rates to Euler-angle rates (3.2); to first order also
/// from a body-frame rotation error to the Euler angles' error.
pub fn euler_rate_matrix(att: [f64; 3]) -> nalgebra::Matrix3<f64> {
    let (sf, cf) = libm::sincos(att[0]);
    let (tt, ct) = (libm::tan(att[1]), libm::cos(att[1]));
    nalgebra::Matrix3::new(1.0, sf * tt, cf * tt, 0.0, cf, -sf, 0.0, sf / ct, cf / ct)
}

impl Aiding for Attitude {
    fn id(&self) -> SensorId {
        SensorId::Attitude
    }
    fn period(&self) -> f64 {
        1.0 / self.rate
    }
    fn dropout(&self) -> f64 {
        self.dropout
    }
    fn measure(&self, truth: &Truth, _scene: &dyn Scene, noise: &mut dyn FnMut() -> f64) -> Option<Reading> {
        let att = Truth::euler(&truth.q);
        let s = self.sigmas();
        Some(Reading {
            values: (0..3).map(|i| wrap(att[i] + s[i] * noise())).collect(),
            parts: vec![0, 1, 2],
        })
    }
    fn linearize(&self, x: &Nominal, reading: &Reading) -> Linearized {
        let att = Truth::euler(&x.q);
        let t = euler_rate_matrix(att);
        let mut jacobian = Jacobian::zeros(3);
        jacobian.fixed_view_mut::<3, 3>(0, DTH).copy_from(&t);
        let s = self.sigmas();
        Linearized {
            residual: DVector::from_iterator(3, (0..3).map(|i| wrap(reading.values[i] - att[i]))),
            jacobian,
            noise: DMatrix::from_diagonal(&DVector::from_iterator(3, s.iter().map(|x| x * x))),
        }
    }
}
