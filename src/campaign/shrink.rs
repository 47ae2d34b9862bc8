//! Shrinking a failing mission: greedily take the first of [`Generator::simpler`]'s candidates
//! that still fails the same way, until none does (or [`MAX_RUNS`] runs). "The same way":
//! a failure still fails one of the checks (of the same behaviors) it failed; a missed
//! fault still changes the run without a check failing, on a baseline that passes.

use super::error::CampaignError;
use super::generator::Generator;
use super::mission::{self, CertificateCache};
use crate::checks::CheckResult;
use crate::fault::Fault;
use crate::report::RunVerdict;

/// The most missions one shrink simulates.
pub const MAX_RUNS: usize = 60;

/// A simpler mission than `draw` that fails as it did (its checks were `checks`; `probed`
/// the faults whose detection is measured), or `None` when no candidate does.
pub fn shrink<G: Generator>(
    spec: &G,
    probed: &[Fault],
    draw: &G::Draw,
    checks: &[CheckResult],
    cache: &CertificateCache,
) -> Result<Option<G::Draw>, CampaignError> {
    let failed: Vec<String> = checks.iter().filter(|c| c.fails()).map(mission::key).collect();
    let all = crate::scenario::merge_faults(&spec.common().faults, probed);
    let still = |d: &G::Draw| -> Result<bool, CampaignError> {
        let built = match spec.build(d, &all) {
            // a simpler mission the fault cannot be put into does not fail the same way
            Err(e) if e.field == "faults" => return Ok(false),
            b => b?,
        };
        let run = mission::check(&built, spec.common().derivative_thin, cache, &spec.common().tolerances);
        if probed.is_empty() {
            return Ok(run.checks.iter().any(|c| c.fails() && failed.contains(&mission::key(c))));
        }
        if run.verdict == RunVerdict::Failed {
            return Ok(false);
        }
        let base = mission::check(
            &spec.build(d, &spec.common().faults)?,
            spec.common().derivative_thin,
            cache,
            &spec.common().tolerances,
        );
        Ok(base.verdict == RunVerdict::Passed
            && match (&run.trace, &base.trace) {
                (Some(a), Some(b)) => mission::traces_differ(a, b),
                _ => false,
            })
    };
    let mut current = draw.clone();
    let mut runs = 0;
    'search: loop {
        for candidate in spec.simpler(&current) {
            if runs == MAX_RUNS {
                break 'search;
            }
            runs += 1;
            if still(&candidate)? {
                current = candidate;
                continue 'search;
            }
        }
        break;
    }
    Ok((current != *draw).then_some(current))
}
