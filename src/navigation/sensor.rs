//! What every aiding sensor shares: its name, rate and dropouts, and the linearized
//! measurement the filter corrects with.

use super::eskf::{Jacobian, Nominal};
use super::truth::{Scene, Truth};
use nalgebra::{DMatrix, DVector};

/// The aiding sensors (their discriminants index [`SensorId::ALL`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SensorId {
    /// Pressure depth.
    Pressure,
    /// Attitude and compass.
    Attitude,
    /// Doppler velocity log (four beams).
    Dvl,
    /// Long-baseline acoustic ranging (four transponders).
    Lbl,
}

impl SensorId {
    /// Every aiding sensor, in the order of the trace's columns.
    pub const ALL: [SensorId; 4] = [SensorId::Pressure, SensorId::Attitude, SensorId::Dvl, SensorId::Lbl];

    /// Its name in reports and trace columns.
    pub fn name(self) -> &'static str {
        match self {
            SensorId::Pressure => "pressure",
            SensorId::Attitude => "attitude",
            SensorId::Dvl => "dvl",
            SensorId::Lbl => "lbl",
        }
    }
}

/// One reading: the values of the components that returned (a beam with bottom lock, a
/// transponder in sight) and which components they are.
#[derive(Clone, Debug, PartialEq)]
pub struct Reading {
    /// Measured values.
    pub values: Vec<f64>,
    /// Component index of each value.
    pub parts: Vec<usize>,
}

/// A reading linearized at the estimate: residual `z - h(x_hat)`, Jacobian in the error
/// state, and noise covariance.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearized {
    /// Residual.
    pub residual: DVector<f64>,
    /// Jacobian.
    pub jacobian: Jacobian,
    /// Noise covariance.
    pub noise: DMatrix<f64>,
}

/// An aiding sensor: its truth model and the filter's model of it.
pub trait Aiding: std::fmt::Debug + Send + Sync {
    /// Which one.
    fn id(&self) -> SensorId;
    /// Sample period (s).
    fn period(&self) -> f64;
    /// Probability that a sample is lost.
    fn dropout(&self) -> f64;
    /// The reading at `truth`, with standard normal noise from `noise`; `None` when no
    /// component returns.
    fn measure(&self, truth: &Truth, scene: &dyn Scene, noise: &mut dyn FnMut() -> f64) -> Option<Reading>;
    /// The filter's model of `reading` at the estimate `x`.
    fn linearize(&self, x: &Nominal, reading: &Reading) -> Linearized;
}

/// Checks that `p` is a probability in `[0, 1)` (a sensor that always drops out is not a
/// sensor).
pub fn probability(field: &str, p: f64) -> Result<(), crate::scenario::FieldError> {
    if (0.0..1.0).contains(&p) {
        Ok(())
    } else {
        Err(crate::scenario::FieldError::new(
            field,
            format!("must be a probability in [0, 1), got {p}"),
        ))
    }
}

/// Checks that `x` is a number in `(0, max]` (a rate, a noise level, a range: a huge one
/// would overflow the filter's covariance or march a ray without end).
pub fn positive_at_most(field: &str, x: f64, max: f64) -> Result<(), crate::scenario::FieldError> {
    crate::scenario::positive(field, x)?;
    if x > max {
        return Err(crate::scenario::FieldError::new(
            field,
            format!("{x} is more than the {max} allowed"),
        ));
    }
    Ok(())
}
