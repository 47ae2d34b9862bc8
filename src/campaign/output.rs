//! A campaign's folder: `summary.json` (the mergeable [`Summary`]), `summary.md`,
//! `histograms/*.png`, `shard.json` (which slice, how long) and `failures/<index>/` with
//! each failure's `scenario.toml` (and `shrunk.toml`) beside the vehicle and gains they
//! read. Written in one step ([`crate::report::staging`]): all of it or nothing.

use super::margin::Margin;
use super::summary::Summary;
use super::{failure_file, CampaignError, Generator, Outcome, Shard};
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
    /// The shards this folder holds (one, or every shard when merged).
    pub shards: Vec<Shard>,
    /// Missions run.
    pub missions: u64,
    /// Wall-clock seconds (summed over merged shards).
    pub seconds: f64,
    /// Integration steps simulated.
    pub steps: u64,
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
            plot::histogram(&path, &title, m.name(), &bars, m.limit())?;
        }
    }
    Ok(())
}

/// Writes a campaign's outcome into its output folder, begun before the campaign ran (so
/// that a folder that cannot be written is refused before the work).
pub fn write_campaign(staging: Staging, shard: Shard, outcome: &Outcome) -> Result<(), CampaignError> {
    let dir = staging.path();
    write_summary(dir, &outcome.summary)?;
    for case in &outcome.cases {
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
    }
    let info = ShardInfo {
        digest: outcome.digest.clone(),
        faults: outcome.summary.faults.clone(),
        shards: vec![shard],
        missions: outcome.summary.missions,
        seconds: outcome.seconds,
        steps: outcome.steps,
    };
    write(dir, "shard.json", &json("shard.json", &info)?)?;
    staging.commit()?;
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
    if index >= spec.common().missions {
        return Err(CampaignError::Spec {
            file: "--extract".into(),
            error: crate::scenario::FieldError::new(
                "--extract",
                format!("mission {index}: the campaign has missions 0 to {}", spec.common().missions - 1),
            ),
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
        short(&spec.common().digest),
        spec.common().seed
    );
    write(dir, "scenario.toml", spec.scenario_text(&draw, &all, &header).as_bytes())?;
    staging.commit()?;
    Ok("scenario.toml")
}

/// The first 16 characters of a digest, for messages (a digest read from a file may be
/// anything).
pub(crate) fn short(digest: &str) -> String {
    digest.chars().take(16).collect()
}

fn merge_error(dir: &Path, reason: impl Into<String>) -> CampaignError {
    CampaignError::Merge {
        dir: dir.display().to_string(),
        reason: reason.into(),
    }
}

fn read_json<T: serde::de::DeserializeOwned>(dir: &Path, name: &str) -> Result<T, CampaignError> {
    let p = dir.join(name);
    let meta = fs::metadata(&p).map_err(|e| merge_error(dir, format!("{name}: {e}")))?;
    if meta.len() > 1 << 30 {
        return Err(merge_error(dir, format!("{name}: {} bytes is not a campaign summary", meta.len())));
    }
    let text = crate::input::read_text_unlinked(&p).map_err(|e| merge_error(dir, format!("{name}: {e}")))?;
    let mut de = serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| merge_error(dir, format!("{name}: field {}: {}", e.path(), e.inner())))
}

/// Merges the shard folders `dirs` of one campaign into `out`: the same summary as the
/// campaign run whole. Refuses shards of different campaigns or faults, repeated shards,
/// and a missing shard.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Summary, CampaignError> {
    let first = dirs
        .first()
        .ok_or_else(|| merge_error(Path::new("(none)"), "name at least one shard folder"))?;
    let mut parts: Vec<(PathBuf, ShardInfo, Summary)> = Vec::new();
    for d in dirs {
        let info: ShardInfo = read_json(d, "shard.json")?;
        let summary: Summary = read_json(d, "summary.json")?;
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
        if let Some((_, i0, _)) = parts.first() {
            if info.digest != i0.digest {
                return Err(merge_error(
                    d,
                    format!(
                        "a different campaign (digest {} against {} in {})",
                        short(&info.digest),
                        short(&i0.digest),
                        first.display()
                    ),
                ));
            }
            if info.faults != i0.faults {
                return Err(merge_error(d, format!("faults {:?} against {:?}", info.faults, i0.faults)));
            }
        }
        parts.push((d.clone(), info, summary));
    }
    if parts.iter().try_fold(0u64, |a, (_, i, _)| a.checked_add(i.missions)).is_none() {
        return Err(merge_error(first, "the shards' mission counts overflow"));
    }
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
    // every shard present, the campaign's count is the sum, each shard's own count
    // follows from it, and each summary names only its shards' missions of that campaign
    let total: u64 = parts.iter().map(|(_, i, _)| i.missions).sum();
    for (d, i, summary) in &parts {
        let expected: u64 = i.shards.iter().map(|s| s.count_of(total)).sum();
        if i.missions != expected {
            return Err(merge_error(
                d,
                format!(
                    "shard.json: missions: {} where a campaign of {total} missions has {expected} in its shards",
                    i.missions
                ),
            ));
        }
        summary
            .validate(&i.shards, total)
            .map_err(|e| merge_error(d, format!("summary.json: {}: {}", e.field, e.reason)))?;
    }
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
    write_summary(dir, &summary)?;
    write(dir, "shard.json", &json("shard.json", &info)?)?;
    staging.commit()?;
    Ok(summary)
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
            let meta = fs::symlink_metadata(&src).map_err(|e| merge_error(from, format!("{}: {e}", src.display())))?;
            if !meta.is_dir() {
                return Err(merge_error(
                    from,
                    format!(
                        "{} is {}, not a folder cfbs wrote (links are not followed)",
                        src.display(),
                        what(&meta)
                    ),
                ));
            }
        }
        let dst = to.join(rel);
        fs::create_dir_all(&dst).map_err(|e| OutputError::io(&dst, e))?;
        for entry in fs::read_dir(&src).map_err(|e| merge_error(from, format!("{}: {e}", src.display())))? {
            let entry = entry.map_err(|e| merge_error(from, format!("{}: {e}", src.display())))?;
            let path = entry.path();
            let meta = fs::symlink_metadata(&path).map_err(|e| merge_error(from, format!("{}: {e}", path.display())))?;
            if !meta.is_file() {
                return Err(merge_error(
                    from,
                    format!(
                        "{} is {}, not a file cfbs wrote (links are not followed)",
                        path.display(),
                        what(&meta)
                    ),
                ));
            }
            let bytes = crate::input::read_bytes_unlinked(&path).map_err(|e| merge_error(from, format!("{}: {e}", path.display())))?;
            write(&dst, &entry.file_name().to_string_lossy(), &bytes)?;
        }
    }
    Ok(())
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
