//! Why a campaign could not be carried out (as opposed to a mission failing).

use crate::scenario::{FieldError, ScenarioError};

/// Why a campaign could not be carried out.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// The campaign file (or an option) is not usable.
    #[error("{file}: {}: {}", .error.field, .error.reason)]
    Spec {
        /// The file or option.
        file: String,
        /// The field and reason.
        error: FieldError,
    },
    /// A drawn mission is not a valid scenario.
    #[error("{0}")]
    Mission(#[from] ScenarioError),
    /// An output could not be written.
    #[error("cannot write output: {0}")]
    Output(#[from] crate::report::OutputError),
    /// Shards that cannot be merged.
    #[error("cannot merge {dir}: {reason}")]
    Merge {
        /// The shard's folder.
        dir: String,
        /// Why.
        reason: String,
    },
}
