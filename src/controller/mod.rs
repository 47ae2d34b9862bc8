//! Controllers: the CFBS behaviors, their command filters and their Lyapunov functions.

pub mod auv;
pub mod filter;
pub mod second_order;
pub mod yaw;

/// A gain that failed validation: which one and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct GainError {
    /// Dotted path of the gain, e.g. `b1.k1`.
    pub field: String,
    /// What is wrong with it.
    pub reason: String,
}

/// Checks that `value` is finite and > 0; `field` names it in the error.
pub fn positive_gain(field: &str, value: f64) -> Result<(), GainError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GainError {
            field: field.to_string(),
            reason: format!("must be a finite number > 0, got {value}"),
        })
    }
}
