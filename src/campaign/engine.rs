//! The campaign engine: every mission of a shard drawn, simulated and checked in parallel
//! (rayon), folded into the summary as it finishes, journaled, and each failure shrunk.

use super::case::{failure_file, Case};
use super::error::CampaignError;
use super::finished::{Finished, Kept};
use super::generator::{Campaign, Generator, Options, Outcome};
use super::mission::CertificateCache;
use super::summary::{self, Failure, Summary};
use super::{common, journal, mission, output, progress, shrink, steal};
use crate::fault::Fault;
use crate::report::RunVerdict;
use crate::scenario::FieldError;
use crate::sim::Mission;
use rayon::prelude::*;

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

struct Acc {
    summary: Summary,
    kept: Vec<Kept>,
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
        first: spec.common().first,
        missions: spec.common().missions,
        shard: opts.shard,
        shrink: opts.shrink,
        cfbs_version: env!("CARGO_PKG_VERSION").into(),
    };
    let empty = || Acc {
        summary: Summary::new(&spec.common().name, &spec.common().digest, spec.common().seed, names.clone()),
        kept: Vec::new(),
        steps: 0,
    };
    // the missions a resumed journal holds: summed now, read back when written
    let mut done = empty();
    let journal = match &opts.journal {
        Some(path) => {
            let j = journal::Journal::open(path, &header, opts.resume, &mut |e, line| {
                done.kept.push(Kept::Journaled(e.record.index, line));
                done.steps += e.steps;
                done.summary.add(e.record);
            })?;
            Some(std::sync::Arc::new(j))
        }
        None => None,
    };
    let finished: std::collections::HashSet<u64> = done.kept.iter().map(Kept::index).collect();
    let span = spec.common().span();
    let count = span
        .indices()
        .filter(|&i| span.in_shard(opts.shard, i) && !finished.contains(&i))
        .count() as u64;
    let bar = progress::Progress::new(opts.progress.clone(), count);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.unwrap_or(0))
        .build()
        .map_err(|e| CampaignError::Spec {
            file: "--jobs".into(),
            error: FieldError::new("--jobs", e.to_string()),
        })?;
    let acc = pool.install(|| {
        span.indices()
            .into_par_iter()
            .filter(|&i| span.in_shard(opts.shard, i) && !finished.contains(&i))
            .map(|i| {
                let (record, case, steps) = one(spec, &probed, i, &cache, opts.shrink)?;
                let entry = journal::Entry { record, case, steps };
                let (record, kept) = match &journal {
                    Some(j) => {
                        let line = j.append(&entry)?;
                        (entry.record, Kept::Journaled(i, line))
                    }
                    None => (entry.record.clone(), Kept::Held(Box::new(entry))),
                };
                bar.tick();
                Ok((record, steps, kept))
            })
            .try_fold(empty, |mut acc, r: Result<_, CampaignError>| {
                let (record, steps, kept) = r?;
                acc.summary.add(record);
                acc.kept.push(kept);
                acc.steps += steps;
                Ok::<Acc, CampaignError>(acc)
            })
            .try_reduce(empty, |mut a, b| {
                a.summary.merge(b.summary);
                a.kept.extend(b.kept);
                a.steps += b.steps;
                Ok(a)
            })
    })?;
    bar.finish();
    let mut acc = acc;
    acc.summary.merge(done.summary);
    acc.kept.extend(done.kept);
    acc.steps += done.steps;
    Ok(Outcome {
        summary: acc.summary,
        missions: Finished::new(acc.kept, journal),
        shrink: opts.shrink,
        faults,
        seconds: start.elapsed().as_secs_f64(),
        steal: steal::CpuTicks::now().zip(ticks).and_then(|(now, then)| now.steal_since(&then)),
        steps: acc.steps,
        digest: spec.common().digest.clone(),
        first: spec.common().first,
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
    let Some((m, probed)) = admitted(spec, &draw, probed)? else {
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
    };
    let probed = probed.as_slice();
    let checked = mission::check(&m, spec.common().derivative_thin, cache, &spec.common().tolerances);
    let mut steps = checked.trace.as_ref().map_or(0, |t| t.steps as u64);
    let mut result = mission::result(index, &checked);
    let reason = if probed.is_empty() {
        mission::reason(&checked.checks, checked.verdict)
    } else {
        let (probe, base_steps) = detection(spec, &draw, &checked, cache)?;
        steps += base_steps;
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
            Some(case_of(spec, (index, &draw), probed, shrunk, reason)?)
        }
    };
    Ok((result, case, steps))
}

/// A mission built with the faults it admits, and the probed faults among them.
type Admitted<G> = (Mission<<G as Generator>::Loop>, Vec<Fault>);

/// Mission `draw` built with the campaign file's faults and as many of `probed` as its
/// shape admits (one that cannot be put into it does not keep the others out), and those
/// admitted; `None` when the probe is of faults none of which fits.
fn admitted<G: Generator>(spec: &G, draw: &G::Draw, probed: &[Fault]) -> Result<Option<Admitted<G>>, CampaignError> {
    let common = &spec.common().faults;
    let with = |faults: &[Fault]| spec.build(draw, &crate::scenario::merge_faults(common, faults));
    match with(probed) {
        Err(e) if !probed.is_empty() && e.field == "faults" => {
            let admitted: Vec<Fault> = probed.iter().copied().filter(|f| with(&[*f]).is_ok()).collect();
            match with(&admitted) {
                Ok(m) if !admitted.is_empty() => Ok(Some((m, admitted))),
                Err(e) if e.field != "faults" => Err(e.into()),
                _ => Ok(None),
            }
        }
        m => Ok(Some((m?, probed.to_vec()))),
    }
}

/// What a probe of faults did to mission `draw` (its run with them `checked`), against the
/// mission without them; and the steps that baseline ran.
fn detection<G: Generator>(
    spec: &G,
    draw: &G::Draw,
    checked: &mission::Checked,
    cache: &CertificateCache,
) -> Result<(summary::Probe, u64), CampaignError> {
    let base = mission::check(
        &spec.build(draw, &spec.common().faults)?,
        spec.common().derivative_thin,
        cache,
        &spec.common().tolerances,
    );
    let steps = base.trace.as_ref().map_or(0, |t| t.steps as u64);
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
    Ok((probe, steps))
}

/// The files that reproduce mission `index` (its `draw`, and its `shrunk` form), each headed
/// by the campaign, the mission and `reason`.
fn case_of<G: Generator>(
    spec: &G,
    (index, draw): (u64, &G::Draw),
    probed: &[Fault],
    shrunk: Option<G::Draw>,
    reason: String,
) -> Result<Case, CampaignError> {
    let all = crate::scenario::merge_faults(&spec.common().faults, probed);
    let header = |what: &str, file: &str| {
        format!(
            "cfbs campaign \"{}\" (digest {}), seed {}, mission {index}{what}\n{reason}\nreproduce: cfbs run {file}",
            &spec.common().name,
            common::short(&spec.common().digest),
            spec.common().seed
        )
    };
    Ok(Case {
        index,
        scenario: spec.scenario_text(draw, &all, &header("", "scenario.toml")),
        shrunk: shrunk.map(|d| spec.scenario_text(&d, &all, &header(", shrunk", "shrunk.toml"))),
        files: spec.files(draw)?,
        reason,
    })
}
