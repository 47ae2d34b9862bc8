//! The Doppler velocity log: four beams in a Janus configuration, each measuring the
//! vehicle's velocity over the bottom along its beam. A beam has bottom lock only when the
//! bottom is within range along it and the beam meets the bottom at an angle of incidence
//! within the limit.

use super::eskf::{skew, Jacobian, Nominal, DTH, DV};
use super::sensor::{Aiding, Linearized, Reading, SensorId};
use super::truth::{Scene, Truth};
use crate::scenario::FieldError;
use nalgebra::{DMatrix, DVector, Vector3};
use serde::Deserialize;

/// `[navigation.dvl]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Dvl {
    /// Sample rate (Hz).
    pub rate: f64,
    /// Noise of each beam's velocity (m/s).
    pub sigma: f64,
    /// Angle of each beam from the body's down axis (deg).
    #[serde(rename = "beam_angle_deg", alias = "beam_angle")]
    pub beam_angle: f64,
    /// Largest range along a beam with bottom lock (m).
    pub max_range: f64,
    /// Largest angle between a beam and the bottom's normal with bottom lock (deg).
    #[serde(rename = "incidence_limit_deg", alias = "incidence_limit")]
    pub incidence_limit: f64,
    /// Probability a sample is lost.
    pub dropout: f64,
    /// Noise of each beam's range (m).
    pub range_sigma: f64,
    /// A defect of the filter's model (fault `nav-flip-dvl-beam`): the beam whose direction
    /// the filter takes with the wrong sign.
    #[serde(skip)]
    pub flipped_beam: Option<usize>,
}

impl Default for Dvl {
    /// A 1200 kHz bottom-tracking DVL.
    fn default() -> Self {
        Dvl {
            rate: 5.0,
            sigma: 0.005,
            beam_angle: 30.0,
            max_range: 30.0,
            incidence_limit: 60.0,
            dropout: 0.02,
            range_sigma: 0.02,
            flipped_beam: None,
        }
    }
}

impl Dvl {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), FieldError> {
        super::sensor::positive_at_most("rate", self.rate, 1e4)?;
        super::sensor::positive_at_most("sigma", self.sigma, 1e3)?;
        super::sensor::positive_at_most("max_range", self.max_range, 1e3)?;
        super::sensor::positive_at_most("range_sigma", self.range_sigma, 1e3)?;
        if !(self.beam_angle > 0.0 && self.beam_angle < 90.0) {
            return Err(FieldError::new(
                "beam_angle_deg",
                format!("must be in (0, 90) deg, got {}", self.beam_angle),
            ));
        }
        if !(self.incidence_limit > 0.0 && self.incidence_limit <= 90.0) {
            return Err(FieldError::new(
                "incidence_limit_deg",
                format!("must be in (0, 90] deg, got {}", self.incidence_limit),
            ));
        }
        super::sensor::probability("dropout", self.dropout)
    }

    /// Unit vector of beam `i` (body frame): `beam_angle` from down, at azimuths 45, 135,
    /// 225 and 315 deg (Janus: opposite beams in pairs).
    pub fn beam(&self, i: usize) -> Vector3<f64> {
        let a = self.beam_angle.to_radians();
        let az = (45.0 + 90.0 * i as f64).to_radians();
        Vector3::new(libm::sin(a) * libm::cos(az), libm::sin(a) * libm::sin(az), libm::cos(a))
    }
}

impl Aiding for Dvl {
    fn id(&self) -> SensorId {
        SensorId::Dvl
    }
    fn period(&self) -> f64 {
        1.0 / self.rate
    }
    fn dropout(&self) -> f64 {
        self.dropout
    }
    fn measure(&self, truth: &Truth, scene: &dyn Scene, noise: &mut dyn FnMut() -> f64) -> Option<Reading> {
        let r = truth.q.to_rotation_matrix().into_inner();
        let v_body = r.transpose() * truth.v;
        let cos_limit = libm::cos(self.incidence_limit.to_radians());
        let (mut values, mut parts) = (Vec::new(), Vec::new());
        for i in 0..4 {
            let b = self.beam(i);
            let dir = r * b;
            let n = noise();
            let Some(hit) = scene.ray(&truth.p, &dir, self.max_range) else {
                continue;
            };
            if hit.normal.dot(&dir).abs() < cos_limit {
                continue;
            }
            values.push(b.dot(&v_body) + self.sigma * n);
            parts.push(i);
        }
        (!values.is_empty()).then_some(Reading { values, parts })
    }
    /// `h_i = b_i^T R^T v`; `dh/dv = b_i^T R^T`, `dh/dtheta = b_i^T [R^T v]x` (the true
    /// `R = R_hat (I + [dtheta]x)`).
    fn linearize(&self, x: &Nominal, reading: &Reading) -> Linearized {
        let m = reading.parts.len();
        let rt = x.q.to_rotation_matrix().into_inner().transpose();
        let v_body = rt * x.v;
        let mut jacobian = Jacobian::zeros(m);
        let mut residual = DVector::zeros(m);
        for (row, &i) in reading.parts.iter().enumerate() {
            let sign = if self.flipped_beam == Some(i) { -1.0 } else { 1.0 };
            let b = sign * self.beam(i);
            residual[row] = reading.values[row] - b.dot(&v_body);
            let hv = b.transpose() * rt;
            let ht = b.transpose() * skew(&v_body);
            jacobian.fixed_view_mut::<1, 3>(row, DV).copy_from(&hv);
            jacobian.fixed_view_mut::<1, 3>(row, DTH).copy_from(&ht);
        }
        Linearized {
            residual,
            jacobian,
            noise: DMatrix::identity(m, m) * (self.sigma * self.sigma),
        }
    }
}
