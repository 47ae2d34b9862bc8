//! The proofs through the code ([`crate::proof`]) as checks of a run: at proof points the
//! run visited (a state of each activation inside the theorem's assumptions), the
//! derivative identity `V' + W = 0` and, for a loop that declares one, its structure, each
//! proved for every state on the path the code takes there. A refuted proof fails the run
//! whatever its conditions: it is a defect of the control law (or of the declaration),
//! found without a tolerance.

use super::result::{CheckId, CheckResult, Figure};
use crate::proof::{CodeProof, Outcome};
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::ClosedLoop;

/// Most activations of a behavior whose proof point is proved (each takes a path, and the
/// first few of a run cover the paths it takes).
pub const MAX_PROOF_POINTS: usize = 4;

/// A proof point: the segment whose mode runs, the time and the state.
pub type ProofPoint = (usize, f64, Vec<f64>);

/// Candidate proof points of each behavior, by activation (its first `per_behavior`): rows
/// from the activation's middle and three quarters at which `on` (the loop the identity is
/// judged on) is inside the theorem's assumptions, each also moved by a tenth of the loop's
/// perturbation scale (a state off the trace, where a branch the trace sits on, such as a
/// series at a zero error, is left). A run proves the first candidate whose path the proof
/// covers.
pub fn proof_points<S: ClosedLoop>(m: &Mission<S>, trace: &Trace, on: &S, per_behavior: usize) -> Vec<Vec<Vec<ProofPoint>>> {
    let scale: Vec<f64> = on.perturbation_scale().iter().map(|s| 0.1 * s).collect();
    let mut out = vec![Vec::new(); trace.behavior_names.len()];
    for a in &trace.activations {
        if out[a.behavior].len() >= per_behavior {
            continue;
        }
        let mode = &m.planner.segments[a.segment].mode;
        let len = a.row_end - a.row_start;
        let mut candidates = Vec::new();
        for from in [a.row_start + len / 2, a.row_start + 3 * len / 4] {
            if let Some(k) = (from..a.row_end).find(|&k| on.outside_assumptions_at(mode, trace.t[k], trace.state(k)).is_none()) {
                let moved = super::perturbation::perturbed_state(trace.state(k), &scale, k);
                candidates.push((a.segment, trace.t[k], trace.state(k).to_vec()));
                if on.outside_assumptions_at(mode, trace.t[k], &moved).is_none() {
                    candidates.push((a.segment, trace.t[k], moved));
                }
            }
        }
        if !candidates.is_empty() {
            out[a.behavior].push(candidates);
        }
    }
    out
}

/// The proof of one activation: its first candidate whose path the proof covers (no
/// approximation on it), else the last candidate's.
pub fn prove_activation(candidates: &[ProofPoint], prove: impl Fn(&ProofPoint) -> CodeProof) -> Option<CodeProof> {
    let mut last = None;
    for c in candidates {
        let p = prove(c);
        if p.approximation.is_none() {
            return Some(p);
        }
        last = Some(p);
    }
    last
}

/// One behavior's identity proofs as its `identity_proof` check, or nothing for a
/// behavior without a proof point. `outside`: why a refuted identity is not the control
/// law's (a loop judged with its departures, which has no nominal form), else `None`.
pub fn identity_check(behavior: &str, proofs: &[CodeProof], outside: Option<&str>) -> Option<CheckResult> {
    let c = one(CheckId::IdentityProof, behavior, proofs, |p| Some(&p.identity))?;
    Some(match outside {
        Some(why) => c.outside(why),
        None => c,
    })
}

/// One behavior's structure proofs as its `structure_proof` check, or nothing for a
/// behavior without a proof point or a declared structure. The proofs are of the nominal
/// loop, whose identity `V' + W = 0` they also prove: a refuted identity fails this check
/// too (so that it judges the identity of a run whose own loop has departures).
pub fn structure_check(behavior: &str, proofs: &[CodeProof]) -> Option<CheckResult> {
    if proofs.iter().any(|p| p.structure.is_none()) {
        return None;
    }
    one(CheckId::StructureProof, behavior, proofs, |p| match (&p.structure, &p.identity) {
        (Some(Outcome::Refuted(_)), _) | (_, Outcome::Proved | Outcome::NotProved(_)) => p.structure.as_ref(),
        (_, Outcome::Refuted(_)) => Some(&p.identity),
    })
}

fn one(id: CheckId, behavior: &str, proofs: &[CodeProof], outcome: impl Fn(&CodeProof) -> Option<&Outcome>) -> Option<CheckResult> {
    if proofs.is_empty() {
        return None;
    }
    let what = match id {
        CheckId::IdentityProof => "V' + W = 0",
        _ => "the declared structure (nu' = (-K + S(sigma)) nu, V = 1/2 nu^T P nu, V' + W = 0)",
    };
    let refuted = proofs.iter().find_map(|p| match outcome(p) {
        Some(Outcome::Refuted(why)) => Some(why.clone()),
        _ => None,
    });
    let unproved = proofs.iter().find_map(|p| match outcome(p) {
        Some(Outcome::NotProved(why)) => Some(why.clone()),
        _ => None,
    });
    let probability = proofs.iter().map(|p| p.failure_probability).fold(0.0, f64::max);
    let degree = proofs.iter().map(|p| p.identity_degree.max(p.structure_degree)).max().unwrap_or(0);
    let sites = proofs.iter().map(|p| p.sites.len()).max().unwrap_or(0);
    let (passed, summary) = match (&refuted, &unproved) {
        (Some(why), _) => (false, format!("{what} is refuted through the code: {why}")),
        (None, Some(why)) => (false, format!("{what} is not proved through the code: {why}")),
        (None, None) => (
            true,
            format!(
                "{what} proved through the code for every state on the path it takes at {} proof point{} ({sites} decision sites), failure probability at most {probability:.1e}",
                proofs.len(),
                if proofs.len() == 1 { "" } else { "s" }
            ),
        ),
    };
    let result = CheckResult::new(
        id,
        Some(behavior.to_string()),
        passed,
        summary,
        vec![
            (Figure::PROOF_POINTS, proofs.len().into()),
            (Figure::FAILURE_PROBABILITY, super::result::num(probability)),
            (Figure::DEGREE_BOUND, degree.into()),
            (Figure::DECISION_SITES, sites.into()),
        ],
    );
    // a proof that neither held nor was refuted (an approximating path at every candidate, a
    // function the proof does not model) is reported, not judged: it is no defect found
    Some(match (&refuted, &unproved) {
        (None, Some(why)) => result.outside(why),
        _ => result,
    })
}
