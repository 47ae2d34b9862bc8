//! Long-baseline acoustic navigation: the round-trip travel time of sound between the
//! vehicle and each of four transponders at known positions, when the path between them is
//! clear of the scene's surfaces (a hull blocks it).

use super::eskf::{Jacobian, Nominal, DP};
use super::sensor::{Aiding, Linearized, Reading, SensorId};
use super::truth::{Scene, Truth};
use crate::scenario::{finite, FieldError};
use nalgebra::{DMatrix, DVector, Vector3};
use serde::Deserialize;

/// `[navigation.lbl]`.
#[derive(Clone, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Lbl {
    /// Transponder positions (NED, m).
    #[serde(deserialize_with = "crate::scenario::exact::rows")]
    pub transponders: Vec<[f64; 3]>,
    /// Interrogation rate (Hz).
    #[serde(default = "default_rate")]
    pub rate: f64,
    /// Noise of a round-trip time (s).
    #[serde(default = "default_sigma")]
    pub sigma: f64,
    /// Speed of sound (m/s).
    #[serde(default = "default_sound_speed")]
    pub sound_speed: f64,
    /// Probability a sample is lost.
    #[serde(default)]
    pub dropout: f64,
}

fn default_rate() -> f64 {
    1.0
}
fn default_sigma() -> f64 {
    2e-4
}
fn default_sound_speed() -> f64 {
    1500.0
}

/// At most this many transponders.
pub const MAX_TRANSPONDERS: usize = 16;

impl Lbl {
    /// Transponders at `transponders` (NED, m), with the default rate (1 Hz), noise
    /// (2e-4 s), speed of sound (1500 m/s) and no dropouts.
    pub fn new(transponders: Vec<[f64; 3]>) -> Self {
        Lbl {
            transponders,
            rate: default_rate(),
            sigma: default_sigma(),
            sound_speed: default_sound_speed(),
            dropout: 0.0,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), FieldError> {
        if self.transponders.is_empty() || self.transponders.len() > MAX_TRANSPONDERS {
            return Err(FieldError::new(
                "transponders",
                format!("needs 1 to {MAX_TRANSPONDERS} positions, got {}", self.transponders.len()),
            ));
        }
        for (k, t) in self.transponders.iter().enumerate() {
            for (i, x) in t.iter().enumerate() {
                finite(&format!("transponders[{k}][{i}]"), *x)?;
                if x.abs() > 1e5 {
                    return Err(FieldError::new(
                        format!("transponders[{k}][{i}]"),
                        format!("{x} m is beyond acoustic range (1e5 m)"),
                    ));
                }
            }
        }
        super::sensor::positive_at_most("rate", self.rate, 1e4)?;
        super::sensor::positive_at_most("sigma", self.sigma, 1e3)?;
        super::sensor::positive_at_most("sound_speed", self.sound_speed, 1e4)?;
        super::sensor::probability("dropout", self.dropout)
    }

    fn at(&self, k: usize) -> Vector3<f64> {
        Vector3::from(self.transponders[k])
    }
}

impl Aiding for Lbl {
    fn id(&self) -> SensorId {
        SensorId::Lbl
    }
    fn period(&self) -> f64 {
        1.0 / self.rate
    }
    fn dropout(&self) -> f64 {
        self.dropout
    }
    /// `2 |p - T_k| / c` plus noise, for each transponder in sight (the vehicle's motion
    /// during the sound's travel is neglected: at 1 m/s and 100 m about 0.1 m).
    fn measure(&self, truth: &Truth, scene: &dyn Scene, noise: &mut dyn FnMut() -> f64) -> Option<Reading> {
        let (mut values, mut parts) = (Vec::new(), Vec::new());
        for k in 0..self.transponders.len() {
            let n = noise();
            let t = self.at(k);
            if !scene.clear(&truth.p, &t) {
                continue;
            }
            values.push(2.0 * (truth.p - t).norm() / self.sound_speed + self.sigma * n);
            parts.push(k);
        }
        (!values.is_empty()).then_some(Reading { values, parts })
    }
    fn linearize(&self, x: &Nominal, reading: &Reading) -> Linearized {
        let m = reading.parts.len();
        let mut jacobian = Jacobian::zeros(m);
        let mut residual = DVector::zeros(m);
        for (row, &k) in reading.parts.iter().enumerate() {
            let d = x.p - self.at(k);
            let range = d.norm().max(1e-9);
            residual[row] = reading.values[row] - 2.0 * range / self.sound_speed;
            let g = d.transpose() * (2.0 / (self.sound_speed * range));
            jacobian.fixed_view_mut::<1, 3>(row, DP).copy_from(&g);
        }
        Linearized {
            residual,
            jacobian,
            noise: DMatrix::identity(m, m) * (self.sigma * self.sigma),
        }
    }
}
