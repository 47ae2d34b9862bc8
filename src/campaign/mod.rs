//! `cfbs campaign`: randomized missions at scale, for any vehicle with a campaign
//! [`Generator`] (each vehicle's, in its folder). A
//! campaign file gives the distributions; mission `i` is drawn from `(seed, i)` alone,
//! simulated and checked by the same code as `cfbs run` ([`mission`]), in parallel on every
//! core (rayon),
//! and folded into a [`summary::Summary`] as it finishes: memory does not grow with the
//! number of missions, only with the number of failures. Each failure comes back as a
//! scenario file `cfbs run` reproduces, and shrunk ([`shrink`]).
//!
//! `--shard K/N` runs missions `i` with `i mod N = K - 1`; [`merge`] adds shards' summaries
//! into exactly the summary of the whole campaign (docs/CAMPAIGNS.md).

pub mod common;
pub mod journal;
pub mod margin;
pub mod memory;
pub mod mission;
pub mod output;
pub mod progress;
pub mod records;
pub mod shrink;
pub mod steal;
pub mod summary;

use crate::fault::Fault;
use crate::report::RunVerdict;
use crate::scenario::{FieldError, ScenarioError};
use crate::sim::Mission;
use mission::CertificateCache;
use rayon::prelude::*;
use std::fmt;
use std::str::FromStr;
use summary::{Failure, Summary};

/// A vehicle's campaign file, as the campaign engine uses it: the common settings, and how
/// mission `i` is drawn, built, made simpler and written as a scenario file.
pub trait Generator: Sync {
    /// One drawn mission, reproducible from `(seed, index)` alone.
    type Draw: Clone + PartialEq + std::fmt::Debug + Send + Sync;
    /// The closed loop the missions fly.
    type Loop: crate::vehicles::Metrics + Sync;

    /// The settings every campaign file has.
    fn common(&self) -> &common::Common;

    /// Mission `index`.
    fn draw(&self, index: u64) -> Self::Draw;
    /// Its index.
    fn index(draw: &Self::Draw) -> u64;
    /// The mission of `draw` with `faults`, built (an error on `faults` for a fault it
    /// cannot take).
    fn build(&self, draw: &Self::Draw, faults: &[Fault]) -> Result<Mission<Self::Loop>, ScenarioError>;
    /// Simpler missions than `draw`, simplest change first (for shrinking).
    fn simpler(&self, draw: &Self::Draw) -> Vec<Self::Draw>;
    /// `draw` as a scenario file with `faults`, each line of `header` a comment on top.
    fn scenario_text(&self, draw: &Self::Draw, faults: &[Fault], header: &str) -> String;
    /// The files the scenario reads (`vehicle.toml`, `gains.toml`), by name.
    fn files(&self, draw: &Self::Draw) -> Result<Vec<(String, String)>, ScenarioError>;
}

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

/// A campaign file of some vehicle, ready to run (every [`Generator`] is one).
pub trait Campaign: Sync {
    /// Display name.
    fn title(&self) -> &str;

    /// Runs its missions in `opts.shard`.
    fn run(&self, opts: &Options) -> Result<Outcome, CampaignError>;

    /// Writes mission `index` (with `faults`) as a scenario folder (`--extract`).
    fn extract(&self, staging: crate::report::staging::Staging, index: u64, faults: &[Fault]) -> Result<&'static str, CampaignError>;

    /// The settings of its file.
    fn settings(&self) -> &common::Common;

    /// Mission `index` run again as a campaign runs it, with the probed `faults` and
    /// shrinking or not: its record, bit for bit what the campaign wrote (an audit).
    fn mission(&self, index: u64, faults: &[Fault], shrink: bool) -> Result<summary::MissionResult, CampaignError>;
}

impl<G: Generator> Campaign for G {
    fn title(&self) -> &str {
        &self.common().name
    }

    fn run(&self, opts: &Options) -> Result<Outcome, CampaignError> {
        run(self, opts)
    }

    fn extract(&self, staging: crate::report::staging::Staging, index: u64, faults: &[Fault]) -> Result<&'static str, CampaignError> {
        output::write_mission(staging, self, index, faults)
    }

    fn settings(&self) -> &common::Common {
        self.common()
    }

    fn mission(&self, index: u64, faults: &[Fault], shrink: bool) -> Result<summary::MissionResult, CampaignError> {
        one(self, faults, index, &CertificateCache::default(), shrink).map(|(r, _, _)| r)
    }
}

/// Reads the campaign file at `path` (its files relative to its folder): its `example`
/// (default `"auv"`) names the vehicle in [`crate::vehicles::REGISTRY`] whose campaign
/// generator reads the rest.
pub fn load(path: &std::path::Path) -> Result<Box<dyn Campaign>, FieldError> {
    load_first(path, None)
}

/// [`load`], keeping only the first `missions` of the file's missions when given (`--missions`):
/// the campaign the file would be with `missions = N`, a campaign of its own (its digest
/// is of that text, so its shards merge with each other, never with the whole file's).
pub fn load_first(path: &std::path::Path, missions: Option<u64>) -> Result<Box<dyn Campaign>, FieldError> {
    let mut text = crate::input::read_text(path)
        .map_err(|e| FieldError::new("(file)", format!("cannot read the campaign {}: {e}", path.display())))?;
    if let Some(n) = missions {
        let mut table: toml::Table = crate::scenario::from_toml(&text)?;
        let has = table.get("missions").and_then(|v| v.as_integer()).unwrap_or(0);
        if n == 0 || n > has.max(0) as u64 {
            return Err(FieldError::new("--missions", format!("{n}: give 1 to the file's {has} missions")));
        }
        table.insert("missions".into(), toml::Value::Integer(n as i64));
        text = toml::to_string(&table).map_err(|e| FieldError::new("--missions", e.to_string()))?;
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    parse(&text, crate::scenario::Files::Folder(dir))
}

/// Reads campaign `text` ([`load`]), its files from `files`.
pub fn parse(text: &str, files: crate::scenario::Files<'_>) -> Result<Box<dyn Campaign>, FieldError> {
    let table: toml::Table = crate::scenario::from_toml(text)?;
    let example = match table.get("example") {
        None => "auv",
        Some(v) => v
            .as_str()
            .ok_or_else(|| FieldError::new("example", "must be a vehicle's name (a string)"))?,
    };
    let vehicle = crate::vehicles::find(example).ok_or_else(|| {
        FieldError::new(
            "example",
            format!(
                "unknown vehicle \"{example}\" (expected one of {})",
                crate::vehicles::examples().join(", ")
            ),
        )
    })?;
    vehicle.campaign(text, files).unwrap_or_else(|| {
        Err(FieldError::new(
            "example",
            format!("the {example} vehicle has no campaign generator"),
        ))
    })
}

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

/// How a campaign runs.
#[derive(Clone, Debug)]
pub struct Options {
    /// Which missions.
    pub shard: Shard,
    /// Faults whose detection the campaign measures (`--fault`): each mission runs with
    /// them and without, and a mission they change must fail a check. (The campaign
    /// file's `faults` are part of the controller under test instead.)
    pub faults: Vec<Fault>,
    /// Worker threads (`None`: one per core).
    pub jobs: Option<usize>,
    /// Whether to shrink each failure ([`shrink`]).
    pub shrink: bool,
    /// Progress display.
    pub progress: progress::Mode,
    /// Where to journal each completed mission ([`journal`]), if anywhere.
    pub journal: Option<std::path::PathBuf>,
    /// Continue the run the journal holds, running only the missions it lacks.
    pub resume: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            shard: Shard::ALL,
            faults: Vec::new(),
            jobs: None,
            shrink: true,
            progress: progress::Mode::Off,
            journal: None,
            resume: false,
        }
    }
}

/// A mission a campaign returns, as the files that reproduce it: its scenario file and,
/// when shrinking found one, a simpler one that fails the same way.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// The mission's index.
    pub index: u64,
    /// The scenario file.
    pub scenario: String,
    /// The shrunk scenario file.
    pub shrunk: Option<String>,
    /// The files both read (`vehicle.toml`, `gains.toml`).
    pub files: Vec<(String, String)>,
    /// Why it is returned.
    pub reason: String,
}

/// What a campaign gives: the summary and the missions to look at.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The summary.
    pub summary: Summary,
    /// Every mission's result, by index (`missions.jsonl`, [`records`]).
    pub records: Vec<summary::MissionResult>,
    /// Whether failures were shrunk (a record lists the shrunk file).
    pub shrink: bool,
    /// The failures (or missed faults), by index.
    pub cases: Vec<Case>,
    /// Every fault in the missions: the campaign file's, then the probed ones.
    pub faults: Vec<Fault>,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// The share of the machine's CPU time the hypervisor held back meanwhile
    /// ([`steal`]); `None` where the machine does not say.
    pub steal: Option<f64>,
    /// Integration steps simulated (fault-free baselines included).
    pub steps: u64,
    /// The campaign's digest.
    pub digest: String,
}

/// The file a failure's scenario is written to, relative to the campaign folder.
pub fn failure_file(index: u64, shrunk: bool) -> String {
    format!("failures/{index:08}/{}", if shrunk { "shrunk.toml" } else { "scenario.toml" })
}

struct Acc {
    summary: Summary,
    records: Vec<summary::MissionResult>,
    cases: Vec<Case>,
    steps: u64,
}

/// Runs the missions of `spec` in `opts.shard`.
pub fn run<G: Generator>(spec: &G, opts: &Options) -> Result<Outcome, CampaignError> {
    let probed: Vec<Fault> = opts.faults.iter().filter(|f| !spec.common().faults.contains(f)).copied().collect();
    let faults = crate::scenario::merge_faults(&spec.common().faults, &probed);
    let names: Vec<String> = probed.iter().map(|f| f.name().to_string()).collect();
    let cache = CertificateCache::default();
    let start = std::time::Instant::now();
    let ticks = steal::CpuTicks::now();
    let header = journal::Header {
        digest: spec.common().digest.clone(),
        faults: names.clone(),
        shard: opts.shard,
        shrink: opts.shrink,
        cfbs_version: env!("CARGO_PKG_VERSION").into(),
    };
    let (journal, done) = match &opts.journal {
        Some(path) => {
            let (j, done) = journal::Journal::open(path, &header, opts.resume)?;
            (Some(j), done)
        }
        None => (None, Vec::new()),
    };
    let finished: std::collections::HashSet<u64> = done.iter().map(|e| e.record.index).collect();
    let count = (0..spec.common().missions)
        .filter(|&i| opts.shard.includes(i) && !finished.contains(&i))
        .count() as u64;
    let bar = progress::Progress::new(opts.progress, count);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.unwrap_or(0))
        .build()
        .map_err(|e| CampaignError::Spec {
            file: "--jobs".into(),
            error: FieldError::new("--jobs", e.to_string()),
        })?;
    let empty = || Acc {
        summary: Summary::new(&spec.common().name, &spec.common().digest, spec.common().seed, names.clone()),
        records: Vec::new(),
        cases: Vec::new(),
        steps: 0,
    };
    let acc = pool.install(|| {
        (0..spec.common().missions)
            .into_par_iter()
            .filter(|&i| opts.shard.includes(i) && !finished.contains(&i))
            .map(|i| {
                let r = one(spec, &probed, i, &cache, opts.shrink);
                if let (Some(j), Ok((record, case, steps))) = (&journal, &r) {
                    j.append(&journal::Entry {
                        record: record.clone(),
                        case: case.clone(),
                        steps: *steps,
                    })?;
                }
                bar.tick();
                r
            })
            .try_fold(empty, |mut acc, r| {
                let (result, case, steps) = r?;
                acc.records.push(result.clone());
                acc.summary.add(result);
                acc.cases.extend(case);
                acc.steps += steps;
                Ok::<Acc, CampaignError>(acc)
            })
            .try_reduce(empty, |mut a, b| {
                a.summary.merge(b.summary);
                a.records.extend(b.records);
                a.cases.extend(b.cases);
                a.steps += b.steps;
                Ok(a)
            })
    })?;
    bar.finish();
    let mut acc = acc;
    for e in done {
        acc.records.push(e.record.clone());
        acc.summary.add(e.record);
        acc.cases.extend(e.case);
        acc.steps += e.steps;
    }
    let mut cases = acc.cases;
    cases.sort_by_key(|c| c.index);
    let mut records = acc.records;
    records.sort_by_key(|r| r.index);
    Ok(Outcome {
        summary: acc.summary,
        records,
        shrink: opts.shrink,
        cases,
        faults,
        seconds: start.elapsed().as_secs_f64(),
        steal: steal::CpuTicks::now().zip(ticks).and_then(|(now, then)| now.steal_since(&then)),
        steps: acc.steps,
        digest: spec.common().digest.clone(),
    })
}

/// Mission `index` with the campaign file's faults and `probed`: its summary entry, the case
/// to return if it is one, and the steps run.
fn one<G: Generator>(
    spec: &G,
    probed: &[Fault],
    index: u64,
    cache: &CertificateCache,
    shrink_it: bool,
) -> Result<(summary::MissionResult, Option<Case>, u64), CampaignError> {
    let draw = spec.draw(index);
    let common = &spec.common().faults;
    let with = |faults: &[Fault]| spec.build(&draw, &crate::scenario::merge_faults(common, faults));
    // the probed faults this mission's shape admits: one that cannot be put into it does
    // not keep the others out
    let (m, probed) = match with(probed) {
        Err(e) if !probed.is_empty() && e.field == "faults" => {
            let admitted: Vec<Fault> = probed.iter().copied().filter(|f| with(&[*f]).is_ok()).collect();
            match with(&admitted) {
                Ok(m) if !admitted.is_empty() => (m, admitted),
                Err(e) if e.field != "faults" => return Err(e.into()),
                _ => {
                    // no probed fault fits: nothing to detect, and nothing was run
                    let result = summary::MissionResult {
                        index,
                        verdict: RunVerdict::NotVerified,
                        checks: Vec::new(),
                        margins: Vec::new(),
                        failure: None,
                        detection: Some(summary::Probe::Inapplicable),
                    };
                    return Ok((result, None, 0));
                }
            }
        }
        m => (m?, probed.to_vec()),
    };
    let probed = probed.as_slice();
    let all = crate::scenario::merge_faults(common, probed);
    let checked = mission::check(&m, spec.common().derivative_thin, cache, &spec.common().tolerances);
    let mut steps = checked.trace.as_ref().map_or(0, |t| t.steps as u64);
    let mut result = mission::result(index, &checked);
    let reason = if probed.is_empty() {
        mission::reason(&checked.checks, checked.verdict)
    } else {
        let base = mission::check(
            &spec.build(&draw, &spec.common().faults)?,
            spec.common().derivative_thin,
            cache,
            &spec.common().tolerances,
        );
        steps += base.trace.as_ref().map_or(0, |t| t.steps as u64);
        let affected = match (&checked.trace, &base.trace) {
            (Some(a), Some(b)) => mission::traces_differ(a, b),
            _ => true,
        };
        let probe = if base.verdict != RunVerdict::Passed {
            summary::Probe::NoBaseline
        } else if !affected {
            summary::Probe::Unaffected
        } else if checked.verdict == RunVerdict::Failed {
            summary::Probe::Caught
        } else if checked.verdict == RunVerdict::NotVerified {
            summary::Probe::NotVerified
        } else {
            summary::Probe::Missed
        };
        result.detection = Some(probe);
        let names: Vec<&str> = probed.iter().map(|f| f.name()).collect();
        match probe {
            summary::Probe::Missed => Some(format!("{} changed the run, and it passed", names.join(", "))),
            summary::Probe::NotVerified => Some(format!("{} changed the run, and no check failed (not verified)", names.join(", "))),
            _ => None,
        }
    };
    let case = match reason {
        None => None,
        Some(reason) => {
            // a not-verified mission is listed, not shrunk: no check failed for the shrinker to keep
            let shrunk = if shrink_it && (checked.verdict == RunVerdict::Failed || !probed.is_empty()) {
                shrink::shrink(spec, probed, &draw, &checked.checks, cache)?
            } else {
                None
            };
            result.failure = Some(Failure {
                mission: index,
                reason: reason.clone(),
                file: failure_file(index, false),
                shrunk: shrunk.as_ref().map(|_| failure_file(index, true)),
            });
            let header = |what: &str, file: &str| {
                format!(
                    "cfbs campaign \"{}\" (digest {}), seed {}, mission {index}{what}\n{reason}\nreproduce: cfbs run {file}",
                    &spec.common().name,
                    output::short(&spec.common().digest),
                    spec.common().seed
                )
            };
            Some(Case {
                index,
                scenario: spec.scenario_text(&draw, &all, &header("", "scenario.toml")),
                shrunk: shrunk.map(|d| spec.scenario_text(&d, &all, &header(", shrunk", "shrunk.toml"))),
                files: spec.files(&draw)?,
                reason,
            })
        }
    };
    Ok((result, case, steps))
}
