//! `cfbs campaign`: randomized missions at scale, for any vehicle with a campaign
//! [`Generator`] (each vehicle's, in its folder). A
//! campaign file gives the distributions; mission `i` is drawn from `(seed, i)` alone,
//! simulated and checked by the same code as `cfbs run` ([`mission`]), in parallel on every
//! core (rayon),
//! and folded into a [`summary::Summary`] as it finishes; each mission's record and each
//! failure's files are held until the folder is written (about 1.7 KB and 4 KB). Each
//! failure comes back as a scenario file `cfbs run` reproduces, and shrunk ([`shrink`]).
//!
//! `--shard K/N` runs missions `i` with `i mod N = K - 1`; `cfbs campaign merge`
//! ([`output`]) adds shards' summaries into exactly the summary of the whole campaign
//! (docs/CAMPAIGNS.md).

pub mod common;
pub mod engine;
pub mod error;
pub mod figure_json;
pub mod generator;
pub mod journal;
pub mod margin;
pub mod memory;
pub mod mission;
pub mod output;
pub mod progress;
pub mod records;
pub mod shard;
pub mod shrink;
pub mod steal;
pub mod summary;

pub use engine::run;
pub use error::CampaignError;
pub use generator::{failure_file, Campaign, Case, Generator, Options, Outcome};
pub use shard::{Shard, ShardError};
