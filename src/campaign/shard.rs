//! `--shard K/N`: a deterministic slice of a campaign's missions.

use std::fmt;
use std::str::FromStr;

/// A deterministic slice of a campaign: missions `i` with `i mod of = index - 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// 1-based.
    pub index: u64,
    /// Number of shards.
    pub of: u64,
}

impl Shard {
    /// The whole campaign.
    pub const ALL: Shard = Shard { index: 1, of: 1 };

    /// Whether mission `i` is in this shard.
    pub fn includes(self, i: u64) -> bool {
        i % self.of == self.index - 1
    }

    /// How many of the missions `0..total` are in this shard.
    pub fn count_of(self, total: u64) -> u64 {
        if total < self.index {
            0
        } else {
            (total - self.index) / self.of + 1
        }
    }
}

/// A `--shard` value that is not `K/N` with `1 <= K <= N`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// No `/`.
    #[error("\"{0}\": write K/N, e.g. 3/8")]
    Form(String),
    /// A side that is not a whole number.
    #[error("\"{given}\": \"{part}\" is not a whole number >= 1 ({reason}); write K/N with 1 <= K <= N, e.g. 3/8")]
    Number {
        /// The whole value.
        given: String,
        /// The side that did not parse.
        part: String,
        /// Why.
        reason: std::num::ParseIntError,
    },
    /// `K` or `N` out of range.
    #[error("\"{0}\": need 1 <= K <= N")]
    Range(String),
}

impl FromStr for Shard {
    type Err = ShardError;
    fn from_str(s: &str) -> Result<Self, ShardError> {
        let (k, n) = s.split_once('/').ok_or_else(|| ShardError::Form(s.to_string()))?;
        let parse = |x: &str| {
            x.trim().parse::<u64>().map_err(|reason| ShardError::Number {
                given: s.to_string(),
                part: x.to_string(),
                reason,
            })
        };
        let (index, of) = (parse(k)?, parse(n)?);
        if of == 0 || index == 0 || index > of {
            return Err(ShardError::Range(s.to_string()));
        }
        Ok(Shard { index, of })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.of)
    }
}
