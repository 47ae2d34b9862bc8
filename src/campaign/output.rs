//! A campaign's folder: `summary.json` (the mergeable [`Summary`]), `summary.md`,
//! `histograms/*.png`, `shard.json` (which slice, how long) and `failures/<index>/` with
//! each failure's `scenario.toml` (and `shrunk.toml`) beside the vehicle and gains they
//! read. Written in one step ([`crate::report::staging`]): all of it or nothing.

use super::case::failure_file;
use super::error::CampaignError;
use super::generator::{Campaign, Generator, Outcome};
use super::margin::Margin;
use super::records;
use super::shard::{Shard, Span};
use super::summary::{MissionResult, Summary};
use crate::report::{plot, staging::Staging, write_atomic, OutputError};
use serde::{Deserialize, Serialize};
use std::fs;
use std::path::{Path, PathBuf};

/// `shard.json`: which part of which campaign a folder holds, and what it cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// The campaign's digest.
    pub digest: String,
    /// The faults injected.
    pub faults: Vec<String>,
    /// The first mission of the campaign's span (0 unless `first` is given).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub first: u64,
    /// The shards this folder holds (one, or every shard when merged).
    pub shards: Vec<Shard>,
    /// Missions run.
    pub missions: u64,
    /// Wall-clock seconds (summed over merged shards).
    pub seconds: f64,
    /// Integration steps simulated.
    pub steps: u64,
    /// The cfbs version that ran the missions (a merge takes shards of one version only:
    /// another may judge a mission otherwise).
    pub cfbs_version: String,
    /// Whether failures were shrunk.
    pub shrink: bool,
    /// SHA-256 of `missions.jsonl`.
    pub records_sha256: String,
}

fn is_zero(x: &u64) -> bool {
    *x == 0
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        fs::create_dir_all(parent).map_err(|e| OutputError::io(parent, e))?;
    }
    write_atomic(&p, bytes).map_err(|e| OutputError::io(&p, e))
}

fn json<T: Serialize>(name: &'static str, x: &T) -> Result<Vec<u8>, OutputError> {
    let mut v = serde_json::to_vec_pretty(x).map_err(|e| OutputError::encode(name, e))?;
    v.push(b'\n');
    Ok(v)
}

/// `summary.json`, `summary.md` and the histograms of `summary` into `dir`.
fn write_summary(dir: &Path, summary: &Summary) -> Result<(), OutputError> {
    write(dir, "summary.json", &json("summary.json", summary)?)?;
    write(dir, "summary.md", summary.markdown().as_bytes())?;
    if !plot::DRAWS {
        return Ok(());
    }
    fs::create_dir_all(dir.join("histograms")).map_err(|e| OutputError::io(&dir.join("histograms"), e))?;
    for m in Margin::ALL {
        if let Some(st) = summary.margins.get(m.name()) {
            let path = dir.join("histograms").join(format!("{}.png", m.name()));
            let mut title = format!("{}: {} missions", m.description(), st.missions);
            if st.histogram.zeros > 0 {
                // an exact zero has no place on a log axis: counted in the title, not drawn
                title += &format!(", {} of them exactly 0", st.histogram.zeros);
            }
            let mut bars = st.histogram.bars();
            if st.histogram.below > 0 {
                // values below the lowest bin, drawn as one bar under it
                let lo = 10f64.powi(super::summary::LOWEST_DECADE);
                bars.insert(0, (lo / libm::pow(10.0, 0.25), lo, st.histogram.below));
            }
            let mut limit = m.limit();
            if m == Margin::Dwell {
                // the dwell each mission is held to: one line at the largest, the range named
                if let Some(d) = summary.margins.get(Margin::RequiredDwell.name()) {
                    let (lo, hi) = (d.best.as_ref().map(|e| e.value), d.worst.as_ref().map(|e| e.value));
                    limit = hi;
                    title += &match (lo, hi) {
                        (Some(lo), Some(hi)) if lo < hi => format!("; the red line: the largest dwell, {hi} s (from {lo} s)"),
                        (_, Some(hi)) => format!("; the red line: the dwell, {hi} s"),
                        _ => String::new(),
                    };
                }
            }
            plot::histogram(&path, &title, m.name(), &bars, limit)?;
        }
    }
    Ok(())
}

/// Writes a campaign's outcome into its output folder, begun before the campaign ran (so
/// that a folder that cannot be written is refused before the work).
pub fn write_campaign(staging: Staging, shard: Shard, outcome: &Outcome) -> Result<(), CampaignError> {
    let dir = staging.path();
    write_summary(dir, &outcome.summary)?;
    let path = dir.join(super::records::FILE);
    let file = fs::File::create(&path).map_err(|e| OutputError::io(&path, e))?;
    let mut records = super::records::Writer::new(std::io::BufWriter::new(file));
    for entry in outcome.missions.entries() {
        let entry = entry?;
        records.push(&entry.record).map_err(|e| OutputError::io(&path, e))?;
        if let Some(case) = &entry.case {
            write_case(dir, case)?;
        }
    }
    let (records_sha256, file) = records.finish().map_err(|e| OutputError::io(&path, e))?;
    file.into_inner()
        .map_err(|e| OutputError::io(&path, e.into_error()))?
        .sync_all()
        .map_err(|e| OutputError::io(&path, e))?;
    let info = ShardInfo {
        digest: outcome.digest.clone(),
        faults: outcome.summary.faults.clone(),
        first: outcome.first,
        shards: vec![shard],
        missions: outcome.summary.missions,
        seconds: outcome.seconds,
        steps: outcome.steps,
        cfbs_version: env!("CARGO_PKG_VERSION").into(),
        shrink: outcome.shrink,
        records_sha256,
    };
    write(dir, "shard.json", &json("shard.json", &info)?)?;
    staging.commit()?;
    Ok(())
}

/// A listed mission's files: its scenario, shrunk scenario and the files they read.
fn write_case(dir: &Path, case: &super::case::Case) -> Result<(), OutputError> {
    let folder = Path::new(&failure_file(case.index, false))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    for (name, text) in &case.files {
        write(dir, &folder.join(name).to_string_lossy(), text.as_bytes())?;
    }
    write(dir, &failure_file(case.index, false), case.scenario.as_bytes())?;
    if let Some(s) = &case.shrunk {
        write(dir, &failure_file(case.index, true), s.as_bytes())?;
    }
    Ok(())
}

/// Writes mission `index` of `spec` (with `faults` besides the campaign file's) as
/// `scenario.toml` beside its `vehicle.toml` and `gains.toml`; returns the scenario's name.
pub fn write_mission<G: Generator>(
    staging: Staging,
    spec: &G,
    index: u64,
    faults: &[crate::fault::Fault],
) -> Result<&'static str, CampaignError> {
    let span = spec.common().span();
    if !span.indices().contains(&index) {
        return Err(CampaignError::Spec {
            file: "--extract".into(),
            error: crate::scenario::FieldError::new("--extract", format!("mission {index}: the campaign has {}", span.describe())),
        });
    }
    let draw = spec.draw(index);
    let all = crate::scenario::merge_faults(&spec.common().faults, faults);
    let dir = staging.path();
    for (name, text) in spec.files(&draw)? {
        write(dir, &name, text.as_bytes())?;
    }
    let header = format!(
        "cfbs campaign \"{}\" (digest {}), seed {}, mission {index}\nreproduce: cfbs run scenario.toml",
        &spec.common().name,
        super::common::short(&spec.common().digest),
        spec.common().seed
    );
    write(dir, "scenario.toml", spec.scenario_text(&draw, &all, &header).as_bytes())?;
    staging.commit()?;
    Ok("scenario.toml")
}

fn merge_error(dir: &Path, reason: impl Into<String>) -> CampaignError {
    CampaignError::Merge {
        dir: dir.display().to_string(),
        reason: reason.into(),
    }
}

fn read_json<T: serde::de::DeserializeOwned>(dir: &Path, name: &str) -> Result<T, CampaignError> {
    let p = dir.join(name);
    let meta = fs::symlink_metadata(&p).map_err(|e| merge_error(dir, format!("{name}: {e}")))?;
    if meta.len() > 1 << 30 {
        return Err(merge_error(dir, format!("{name}: {} bytes is not a campaign summary", meta.len())));
    }
    let text = crate::input::read_text_unlinked(&p).map_err(|e| merge_error(dir, format!("{name}: {e}")))?;
    // a key twice in one object would be read last-wins: the file would say two things
    use crate::kernel::unique_keys::{walk, Walked};
    match walk(text.as_bytes()) {
        Walked::Repeat(at, key) => {
            return Err(merge_error(
                dir,
                format!("{name}: {at}: the key \"{key}\" appears twice in one object"),
            ));
        }
        Walked::Unread(why) if serde_json::from_str::<serde_json::Value>(&text).is_ok() => {
            return Err(merge_error(dir, format!("{name}: cannot be checked for repeated keys: {why}")));
        }
        _ => {}
    }
    let mut de = serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| merge_error(dir, format!("{name}: field {}: {}", e.path(), e.inner())))
}

/// Merges the shard folders `dirs` of one campaign into `out`: the same summary as the
/// campaign run whole. Refuses shards of different campaigns or faults, repeated shards,
/// a missing shard, and a summary that is not what its missions add up to.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Summary, CampaignError> {
    merge_audited(dirs, out, None)
}

/// An audit of a merge: the campaign file the shards claim to be of, and how many missions
/// of each shard to simulate again, drawn from `seed`.
pub struct Audit<'a> {
    /// The campaign, read from the user's own file.
    pub spec: &'a dyn Campaign,
    /// Missions per shard.
    pub per_shard: usize,
    /// Seed of the draw of the missions.
    pub seed: u64,
}

/// [`merge`], and with `audit`, first: the shards are of that campaign file (its digest and
/// mission count), and each audited mission simulated again gives its record bit for bit
/// (missions are deterministic), else the shard is refused, naming the mission and field.
pub fn merge_audited(dirs: &[PathBuf], out: &Path, audit: Option<Audit<'_>>) -> Result<Summary, CampaignError> {
    let first = dirs
        .first()
        .ok_or_else(|| merge_error(Path::new("(none)"), "name at least one shard folder"))?;
    let mut parts: Vec<(PathBuf, ShardInfo, Summary)> = Vec::new();
    for d in dirs {
        let (info, summary) = read_shard(d)?;
        if let Some((_, i0, _)) = parts.first() {
            same_campaign(d, &info, i0, first)?;
        }
        parts.push((d.clone(), info, summary));
    }
    if parts.iter().try_fold(0u64, |a, (_, i, _)| a.checked_add(i.missions)).is_none() {
        return Err(merge_error(first, "the shards' mission counts overflow"));
    }
    let shards = shard_set(&parts, first)?;
    let span = Span {
        first: parts[0].1.first,
        count: parts.iter().map(|(_, i, _)| i.missions).sum(),
    };
    counts_add_up(&parts, span)?;
    let records = shard_records(&parts, span)?;
    if let Some(a) = &audit {
        audit_shards(a, &parts, &records, span)?;
    }
    write_merged(out, parts, shards, records)
}

/// A shard folder's `shard.json` and `summary.json`, each checked on its own.
fn read_shard(d: &Path) -> Result<(ShardInfo, Summary), CampaignError> {
    let info: ShardInfo = read_json(d, "shard.json")?;
    let summary: Summary = read_json(d, "summary.json")?;
    if info.cfbs_version != env!("CARGO_PKG_VERSION") {
        return Err(merge_error(
            d,
            format!(
                "shard.json: cfbs_version: written by cfbs {}, this is {} (another version may judge a mission otherwise)",
                super::common::short(&info.cfbs_version),
                env!("CARGO_PKG_VERSION")
            ),
        ));
    }

    if summary.format != super::summary::FORMAT {
        return Err(merge_error(
            d,
            format!(
                "summary.json format {} (this cfbs reads {})",
                summary.format,
                super::summary::FORMAT
            ),
        ));
    }
    if summary.digest != info.digest || summary.faults != info.faults || summary.missions != info.missions {
        return Err(merge_error(d, "shard.json and summary.json disagree"));
    }
    if !(info.seconds >= 0.0 && info.seconds.is_finite()) {
        return Err(merge_error(d, format!("shard.json: seconds: {} is not a duration", info.seconds)));
    }
    if info.shards.is_empty() {
        return Err(merge_error(d, "shard.json: shards: names no shard"));
    }
    if let Some(s) = info.shards.iter().find(|s| s.index == 0 || s.index > s.of) {
        return Err(merge_error(
            d,
            format!("shard.json: shards: {}/{} is not K/N with 1 <= K <= N", s.index, s.of),
        ));
    }
    Ok((info, summary))
}

/// Refuses shard `d` (its `info`) unless it is of the campaign of `i0` (read from folder
/// `first`): the same digest, faults and shrinking.
fn same_campaign(d: &Path, info: &ShardInfo, i0: &ShardInfo, first: &Path) -> Result<(), CampaignError> {
    if info.digest != i0.digest {
        return Err(merge_error(
            d,
            format!(
                "a different campaign (digest {} against {} in {})",
                super::common::short(&info.digest),
                super::common::short(&i0.digest),
                first.display()
            ),
        ));
    }
    if info.faults != i0.faults {
        return Err(merge_error(d, format!("faults {:?} against {:?}", info.faults, i0.faults)));
    }
    if info.shrink != i0.shrink {
        return Err(merge_error(
            d,
            "shard.json: shrink: failures shrunk in one shard and not in another",
        ));
    }
    if info.first != i0.first {
        return Err(merge_error(
            d,
            format!("shard.json: first: {} against {} in {}", info.first, i0.first, first.display()),
        ));
    }
    Ok(())
}

/// The shards the folders hold, each once and all of them: `1/N` to `N/N`.
fn shard_set(parts: &[(PathBuf, ShardInfo, Summary)], first: &Path) -> Result<Vec<Shard>, CampaignError> {
    // each shard with the folder that holds it, so an error names the folder at fault
    let mut shards: Vec<(Shard, &Path)> = parts
        .iter()
        .flat_map(|(d, i, _)| i.shards.iter().map(move |s| (*s, d.as_path())))
        .collect();
    let of = shards.first().map_or(1, |(s, _)| s.of);
    if let Some((s, d)) = shards.iter().find(|(s, _)| s.of != of) {
        return Err(merge_error(
            d,
            format!("shard {s} is not one of {of} (as {} says)", first.display()),
        ));
    }
    shards.sort_by_key(|(s, _)| s.index);
    if let Some(w) = shards.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(merge_error(
            w[1].1,
            format!("shard {} is given twice: here and in {}", w[1].0, w[0].1.display()),
        ));
    }
    let shards: Vec<Shard> = shards.into_iter().map(|(s, _)| s).collect();
    if let Some(k) = (1..=of).find(|k| !shards.iter().any(|s| s.index == *k)) {
        return Err(merge_error(first, format!("shard {k}/{of} is missing")));
    }
    Ok(shards)
}

/// Refuses a shard whose mission count does not follow from the campaign's `span`, or
/// whose summary names missions outside its shards.
fn counts_add_up(parts: &[(PathBuf, ShardInfo, Summary)], span: Span) -> Result<(), CampaignError> {
    // follows from it, and each summary names only its shards' missions of that campaign
    for (d, i, summary) in parts {
        let expected: u64 = i.shards.iter().map(|s| s.count_of(span.count)).sum();
        if i.missions != expected {
            return Err(merge_error(
                d,
                format!(
                    "shard.json: missions: {} where a campaign of {} missions has {expected} in its shards",
                    i.missions, span.count
                ),
            ));
        }
        summary
            .validate(&i.shards, span)
            .map_err(|e| merge_error(d, format!("summary.json: {}: {}", e.field, e.reason)))?;
    }
    Ok(())
}

/// Each shard's records, held to its summary, every one a mission of the shard.
fn shard_records(parts: &[(PathBuf, ShardInfo, Summary)], span: Span) -> Result<Vec<(PathBuf, Vec<MissionResult>)>, CampaignError> {
    let mut records: Vec<(PathBuf, Vec<MissionResult>)> = Vec::new();
    for (d, i, summary) in parts {
        records.push((d.clone(), read_records(d, i, summary)?));
    }
    for ((d, rs), (_, i, _)) in records.iter().zip(parts) {
        if let Some(r) = rs.iter().find(|r| !i.shards.iter().any(|s| span.in_shard(*s, r.index))) {
            return Err(merge_error(
                d,
                format!(
                    "{}: mission {} is not one of this folder's shards of {}",
                    records::FILE,
                    r.index,
                    span.describe()
                ),
            ));
        }
    }
    Ok(records)
}

/// The merged folder at `out`: every shard's failures, their summaries merged, their
/// records in mission order, one `shard.json` for the whole; written in one step.
fn write_merged(
    out: &Path,
    parts: Vec<(PathBuf, ShardInfo, Summary)>,
    shards: Vec<Shard>,
    records: Vec<(PathBuf, Vec<MissionResult>)>,
) -> Result<Summary, CampaignError> {
    let staging = Staging::begin(out)?;
    let dir = staging.path();
    let mut parts = parts.into_iter();
    let (d0, mut info, mut summary) = parts.next().expect("at least one shard");
    copy_failures(&d0, dir, &summary)?;
    for (d, i, s) in parts {
        copy_failures(&d, dir, &s)?;
        info.missions += i.missions;
        info.seconds += i.seconds;
        info.steps = info
            .steps
            .checked_add(i.steps)
            .ok_or_else(|| merge_error(&d, "shard.json: steps: the shards' step counts overflow"))?;
        summary.merge(s);
    }
    info.shards = shards;
    let mut all: Vec<MissionResult> = records.into_iter().flat_map(|(_, r)| r).collect();
    all.sort_by_key(|r| r.index);
    let bytes = records::encode(&all).map_err(|e| OutputError::encode("missions.jsonl", e))?;
    write(dir, records::FILE, &bytes)?;
    info.records_sha256 = records::sha256(&bytes);
    write_summary(dir, &summary)?;
    write(dir, "shard.json", &json("shard.json", &info)?)?;
    staging.commit()?;
    Ok(summary)
}

/// Checks the shards against the audit's campaign file and simulates its missions again.
fn audit_shards(
    a: &Audit<'_>,
    parts: &[(PathBuf, ShardInfo, Summary)],
    records: &[(PathBuf, Vec<MissionResult>)],
    span: Span,
) -> Result<(), CampaignError> {
    use rand::seq::IndexedRandom;
    use rand::SeedableRng;
    let common = a.spec.settings();
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(a.seed);
    for ((d, info, summary), (_, rs)) in parts.iter().zip(records) {
        if info.digest != common.digest {
            return Err(merge_error(
                d,
                format!(
                    "shard.json: digest: {} where the campaign file's is {} (not a shard of that campaign)",
                    super::common::short(&info.digest),
                    super::common::short(&common.digest)
                ),
            ));
        }
        if span != common.span() {
            return Err(merge_error(
                d,
                format!(
                    "the shards hold {} where the campaign file has {}",
                    span.describe(),
                    common.span().describe()
                ),
            ));
        }
        let faults = summary
            .faults
            .iter()
            .map(|f| {
                f.parse::<crate::fault::Fault>()
                    .map_err(|e| merge_error(d, format!("summary.json: faults: {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        for r in rs.sample(&mut rng, a.per_shard) {
            let again = a.spec.mission(r.index, &faults, info.shrink)?;
            let (ours, theirs) = (serde_json::to_value(&again), serde_json::to_value(r));
            if ours.as_ref().ok() != theirs.as_ref().ok() || ours.is_err() {
                let field = match (ours, theirs) {
                    (Ok(serde_json::Value::Object(x)), Ok(serde_json::Value::Object(y))) => {
                        x.keys().find(|k| x.get(*k) != y.get(*k)).cloned().unwrap_or_default()
                    }
                    _ => String::new(),
                };
                return Err(merge_error(
                    d,
                    format!(
                        "audit: mission {} simulated again differs from its record in {}: {field} (the shard's figures were edited)",
                        r.index,
                        records::FILE
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The records of shard folder `dir` (`missions.jsonl`): the file `shard.json`'s hash names,
/// one record per mission in increasing order, as many as the shard ran, adding up to
/// exactly its `summary.json` (a summary edited apart from its missions is refused, naming
/// the first field that differs).
fn read_records(dir: &Path, info: &ShardInfo, summary: &Summary) -> Result<Vec<MissionResult>, CampaignError> {
    let name = records::FILE;
    let bytes = crate::input::read_bytes_unlinked(&dir.join(name)).map_err(|e| merge_error(dir, format!("{name}: {e}")))?;
    let hash = records::sha256(&bytes);
    if hash != info.records_sha256 {
        return Err(merge_error(
            dir,
            format!(
                "{name}: its SHA-256 is {}, shard.json says {} (the file was altered, cut or replaced)",
                super::common::short(&hash),
                super::common::short(&info.records_sha256)
            ),
        ));
    }
    let rs = records::decode(&bytes).map_err(|(line, why)| merge_error(dir, format!("{name}: line {line}: {why}")))?;
    if let Some(w) = rs.windows(2).find(|w| w[1].index <= w[0].index) {
        return Err(merge_error(
            dir,
            format!("{name}: mission {} after mission {} (each once, in order)", w[1].index, w[0].index),
        ));
    }
    if rs.len() as u64 != info.missions {
        return Err(merge_error(
            dir,
            format!("{name}: {} missions where shard.json says {}", rs.len(), info.missions),
        ));
    }
    let mut rebuilt = Summary::new(&summary.name, &summary.digest, summary.seed, summary.faults.clone());
    for r in &rs {
        rebuilt.add(r.clone());
    }
    // compared as written (a figure that is not a number is written as null)
    let (a, b) = (serde_json::to_value(&rebuilt), serde_json::to_value(summary));
    if a.as_ref().ok() != b.as_ref().ok() || a.is_err() {
        let field = match (a, b) {
            (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) => a
                .keys()
                .chain(b.keys())
                .find(|k| a.get(*k) != b.get(*k))
                .cloned()
                .unwrap_or_default(),
            _ => String::new(),
        };
        return Err(merge_error(
            dir,
            format!("summary.json: {field}: not what its missions add up to ({name}): edited apart from them"),
        ));
    }
    Ok(rs)
}

/// Copies the failure folders `summary` lists from shard folder `from` into `to`. A shard
/// folder is one cfbs wrote: each listed file must be where a campaign puts it
/// ([`super::failure_file`]), no folder on the way and no file in it may be a symbolic link
/// or anything but a regular file, and nothing is followed.
fn copy_failures(from: &Path, to: &Path, summary: &Summary) -> Result<(), CampaignError> {
    for f in &summary.failures {
        if f.file != failure_file(f.mission, false) {
            return Err(merge_error(
                from,
                format!(
                    "summary.json: failures: mission {}'s file {:?} is not where a campaign writes it",
                    f.mission, f.file
                ),
            ));
        }
        if let Some(s) = f.shrunk.as_ref().filter(|s| **s != failure_file(f.mission, true)) {
            return Err(merge_error(
                from,
                format!(
                    "summary.json: failures: mission {}'s shrunk file {s:?} is not where a campaign writes it",
                    f.mission
                ),
            ));
        }
        let rel = Path::new(&f.file).parent().expect("a failure file is in its folder");
        let mut src = from.to_path_buf();
        for c in rel.components() {
            src.push(c);
            written(from, &src, Kind::Folder)?;
        }
        let dst = to.join(rel);
        fs::create_dir_all(&dst).map_err(|e| OutputError::io(&dst, e))?;
        for entry in fs::read_dir(&src).map_err(|e| merge_error(from, format!("{}: {e}", src.display())))? {
            let entry = entry.map_err(|e| merge_error(from, format!("{}: {e}", src.display())))?;
            let path = entry.path();
            written(from, &path, Kind::File)?;
            let bytes = crate::input::read_bytes_unlinked(&path).map_err(|e| merge_error(from, format!("{}: {e}", path.display())))?;
            write(&dst, &entry.file_name().to_string_lossy(), &bytes)?;
        }
    }
    Ok(())
}

/// What a campaign writes at a path in its folder.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Folder,
    File,
}

/// `Ok` when `path`, in shard folder `from`, is the `kind` a campaign writes there, read
/// without following a link; else the error naming the shard and what the path is.
fn written(from: &Path, path: &Path, kind: Kind) -> Result<(), CampaignError> {
    let meta = fs::symlink_metadata(path).map_err(|e| merge_error(from, format!("{}: {e}", path.display())))?;
    let (ok, noun) = match kind {
        Kind::Folder => (meta.is_dir(), "folder"),
        Kind::File => (meta.is_file(), "file"),
    };
    if ok {
        return Ok(());
    }
    Err(merge_error(
        from,
        format!(
            "{} is {}, not a {noun} cfbs wrote (links are not followed)",
            path.display(),
            what(&meta)
        ),
    ))
}

/// What a path that is not the expected kind is, for a message.
fn what(meta: &fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_symlink() {
        "a symbolic link"
    } else if t.is_dir() {
        "a folder"
    } else if t.is_file() {
        "a file"
    } else {
        "not a regular file or folder"
    }
}
