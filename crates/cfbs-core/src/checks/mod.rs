//! The stability checks. Each evaluates the closed loop's own code (its vector field and
//! Lyapunov functions) or the simulator's trace of it; none has a copy of the equations.
//!
//! - [`lyapunov_derivative`]: at a state, `V_i'` by forward-mode automatic
//!   differentiation along the implemented vector field, against `-W_i`;
//! - [`trace_monotone`]: along a trace, `V_i` never rises during an activation;
//! - [`switching`]: `V_i` at successive starts of behavior `i` is non-increasing
//!   (Branicky's multiple-Lyapunov condition, Theorems 2 and 4);
//! - [`robust`]: under current, model error, noise and saturation, `V~` within the ISS
//!   bound of each behavior's certified dissipation inequality, the errors within their
//!   ultimate bounds, and the starts within the reset gain of the bound before;
//! - [`budget`]: the disturbance of each departure the scenario bounds within the budget of
//!   its stated worst case;
//! - [`zeno`]: finitely many switches: the dwell between switches and the number in any
//!   window.

pub mod budget;
pub mod perturbation;
pub use perturbation::perturbed_state;
pub mod code_proof;
mod known_input;
pub mod lyapunov_derivative;
pub mod result;
pub mod robust;
pub mod switching;
pub mod trace_monotone;
mod variant_field;
pub mod zeno;

use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::{ClosedLoop, Structured};
pub use result::{
    trace_tolerance, CheckId, CheckResult, Figure, Status, UnknownCheck, DERIVATIVE_TOLERANCE, TRACE_ABS_TOLERANCE, TRACE_REL_TOLERANCE,
};

/// Most states at which [`check_mission`] evaluates the exact derivative along a trace.
pub const MAX_DERIVATIVE_SAMPLES: usize = 20_000;

/// Every check of a simulated mission: per behavior the exact derivative at states along
/// the trace and at a random perturbation of each ([`ClosedLoop::perturbation_scale`],
/// seeded by the row, so that the identity is tested where the compensated errors are not
/// zero), `V` along the trace and `V` at the starts; then Zeno.
///
/// The derivative identity is a claim at each state: states where the theorem's
/// assumptions fail there (a saturated thruster) are left out and counted. `V` along an
/// activation that ran through such states, and the switching condition of a run that did
/// anywhere, are reported as outside the assumptions (with the largest rise and where)
/// instead of judged; so is everything under noise, current or model error.
pub fn check_mission<S: ClosedLoop>(m: &Mission<S>, trace: &Trace) -> Vec<CheckResult> {
    check_mission_sparse(m, trace, 1)
}

/// [`check_mission`] with the exact derivative at every `thin`-th of the rows
/// [`check_mission`] samples (and their perturbations; `thin` 0 is taken as 1): the rows are
/// a subset of [`check_mission`]'s with the same seeded perturbations, so whatever this
/// finds, [`check_mission`] finds too. Everything else is as in [`check_mission`]. For
/// campaigns of many missions, where the derivative checks dominate the cost.
pub fn check_mission_sparse<S: ClosedLoop>(m: &Mission<S>, trace: &Trace, thin: usize) -> Vec<CheckResult> {
    let departures = m.system.departures().join(", ");
    let prover = |mode: &S::Mode, t: f64, z: &[f64], seed: u64| crate::proof::prove_identity(&m.system, mode, t, z, seed);
    let proofs = Proofs {
        prover: &prover,
        on: &m.system,
        outside: (!departures.is_empty()).then_some(departures),
    };
    check_mission_on(m, trace, thin, None, &proofs)
}

/// A proof through the code at `(mode, t, z)` from a seed.
type Prover<'a, S> = dyn Fn(&<S as ClosedLoop>::Mode, f64, &[f64], u64) -> crate::proof::CodeProof + 'a;

/// How a run's proofs through the code are made: the prover, the loop whose proof points
/// are taken, and why a refuted identity is not judged (a loop run with departures that has
/// no nominal form), if it is not.
struct Proofs<'a, S: ClosedLoop> {
    prover: &'a Prover<'a, S>,
    on: &'a S,
    outside: Option<String>,
}

/// [`check_mission_sparse`] for a loop with a nominal form ([`Structured::nominal`]): under
/// current, noise or model error the derivative identity `V' = -W` is still the
/// controller's claim about the nominal loop (its own model, no current, no noise, no
/// thrust limit), so it is judged on that loop's field at the states the run visited (and
/// their perturbations) instead of being reported as not applicable. A defect of the
/// control law is in the nominal loop too, so it fails here whatever the run's conditions.
///
/// Saturation alone counts as such a departure: the applied thrust is not the commanded
/// one, so a saturated state says nothing about the control law on the run's own loop,
/// while the nominal loop (no thrust limit) evaluates the law itself there. A control-law
/// defect cannot hide behind a thrust limit.
///
/// The identity's proofs through the code ([`code_proof`]) are of the nominal loop (its
/// structure's, of the same loop, are among the robust checks, [`robust::check`]).
pub fn check_structured_mission<S: Structured>(m: &Mission<S>, trace: &Trace, thin: usize) -> Vec<CheckResult> {
    let nominal = m.system.nominal();
    let prover = |mode: &S::Mode, t: f64, z: &[f64], seed: u64| crate::proof::prove_identity(&nominal, mode, t, z, seed);
    let proofs = Proofs {
        prover: &prover,
        on: &nominal,
        outside: None,
    };
    let own = m.system.departures().is_empty() && !saturated_anywhere(m, trace);
    check_mission_on(m, trace, thin, (!own).then_some(&nominal), &proofs)
}

/// Whether the theorem's assumptions fail at some row of `trace` (a thruster at its
/// limit): by the readout the step from the row recorded, else by a fresh judgement.
pub fn saturated_anywhere<S: ClosedLoop>(m: &Mission<S>, trace: &Trace) -> bool {
    trace.activations.iter().any(|a| {
        let mode = &m.planner.segments[a.segment].mode;
        (a.row_start..a.row_end).any(|k| match trace.readout_at(k) {
            Some(r) => m.system.outside_assumptions_in(r).is_some(),
            None => m.system.outside_assumptions_at(mode, trace.t[k], trace.state(k)).is_some(),
        })
    })
}

/// The checks, with the derivative identity evaluated on `identity_on` (the nominal loop)
/// when given, else on the run's own loop.
fn check_mission_on<S: ClosedLoop>(
    m: &Mission<S>,
    trace: &Trace,
    thin: usize,
    identity_on: Option<&S>,
    proofs: &Proofs<S>,
) -> Vec<CheckResult> {
    let nb = trace.behavior_names.len();
    let stride = trace.len().div_ceil(MAX_DERIVATIVE_SAMPLES / 2).max(1);
    let derivative_every = stride * thin.max(1);
    let ident = identity_on.unwrap_or(&m.system);
    let scale = m.system.perturbation_scale();
    let mut samples: Vec<Vec<lyapunov_derivative::DerivativeSample>> = vec![Vec::new(); nb];
    let mut excluded: Vec<usize> = vec![0; nb];
    let mut saturated: Vec<Option<(String, f64)>> = vec![None; nb];
    let mut active = vec![false; nb];
    let (mut f, mut readout) = (vec![0.0; trace.state_names.len()], vec![0.0; ident.readout_names().len()]);
    for a in &trace.activations {
        active[a.behavior] = true;
        let mode = &m.planner.segments[a.segment].mode;
        for k in (a.row_start..a.row_end).step_by(stride) {
            let (t, z) = (trace.t[k], trace.state(k));
            // the readout the step from this row recorded, else a fresh evaluation
            let here = match trace.readout_at(k) {
                Some(readout) => m.system.outside_assumptions_in(readout),
                None => m.system.outside_assumptions_at(mode, t, z),
            };
            let z_excluded = here.is_some();
            if let Some(why) = here {
                saturated[a.behavior].get_or_insert((why, t));
            }
            if !(k - a.row_start).is_multiple_of(derivative_every) {
                continue;
            }
            let perturbed = perturbed_state(z, &scale, k);
            for (i, state) in [z, &perturbed[..]].into_iter().enumerate() {
                // the row's own state on the run's loop: its field and readout were recorded
                let recorded = if i == 0 && identity_on.is_none() { trace.field_at(k) } else { None };
                let outside = match recorded {
                    Some(field) => {
                        f.copy_from_slice(field);
                        z_excluded
                    }
                    None => field_and_judgement(ident, mode, t, state, &mut f, &mut readout).is_some(),
                };
                if outside {
                    excluded[a.behavior] += 1;
                } else {
                    samples[a.behavior].push(lyapunov_derivative::derivative_along(ident, mode, t, state, &f));
                }
            }
        }
    }
    let departures = m.system.departures().join(", ");
    let anywhere = saturated.iter().flatten().next().cloned();
    // one proof point per behavior where the derivative checks are thinned (a campaign)
    let per_behavior = if thin > 1 { 1 } else { code_proof::MAX_PROOF_POINTS };
    let points = code_proof::proof_points(m, trace, proofs.on, per_behavior);
    let mut out = Vec::new();
    for b in 0..nb {
        if !active[b] {
            continue;
        }
        let context = "states along the trace and perturbed around it";
        let mut derivative = lyapunov_derivative::check(&trace.behavior_names[b], &samples[b], context);
        if excluded[b] > 0 {
            derivative.summary += &format!(" ({} saturated states left out)", excluded[b]);
            derivative.set(Figure::SATURATED_STATES_LEFT_OUT, excluded[b].into());
        }
        let mut trace_check = trace_monotone::check(trace, b);
        let mut switch_check = switching::check(m, trace, b);
        // a skipped reset is a planner defect, judged whatever the run's conditions
        let reset_applied = switch_check.figure(Figure::RESET_APPLIED) == Some(&serde_json::Value::Bool(true));
        if identity_on.is_some() {
            derivative.summary +=
                " (on the nominal loop: the controller's own model, no current, noise or thrust limit, at the states this run visited)";
            derivative.set(Figure::EVALUATED_ON, "nominal loop".into());
        }
        if !departures.is_empty() {
            if identity_on.is_none() {
                derivative = derivative.outside(&departures);
            }
            trace_check = trace_check.outside(&departures);
            if reset_applied {
                switch_check = switch_check.outside(&departures);
            }
        } else {
            if samples[b].is_empty() && identity_on.is_none() {
                derivative = derivative.outside("every sampled state saturated");
            }
            if let Some((why, t)) = &saturated[b] {
                trace_check = trace_check.outside(&format!("{why} during this behavior, first at t = {t:.3} s"));
            }
            if let (Some((why, t)), true) = (&anywhere, reset_applied) {
                switch_check = switch_check.outside(&format!("{why} during the run, first at t = {t:.3} s"));
            }
        }
        out.extend([derivative, trace_check, switch_check]);
        let proved: Vec<crate::proof::CodeProof> = points[b]
            .iter()
            .enumerate()
            .filter_map(|(j, candidates)| {
                code_proof::prove_activation(candidates, |(segment, t, z)| {
                    (proofs.prover)(
                        &m.planner.segments[*segment].mode,
                        *t,
                        z,
                        crate::proof::seed_of(&[b as u64, j as u64]),
                    )
                })
            })
            .collect();
        out.extend(code_proof::identity_check(
            &trace.behavior_names[b],
            &proved,
            proofs.outside.as_deref(),
        ));
    }
    out.push(zeno::check(trace, m.required_dwell, m.zeno_window));
    out
}

/// The field at `(t, z)` into `f` and why the theorem's assumptions fail there
/// ([`ClosedLoop::outside_assumptions_at`]): for a loop with a readout, both from one
/// evaluation (`readout` of its length); for one without, the loop's own judgement, and the
/// field only where the state is inside them.
fn field_and_judgement<S: ClosedLoop>(sys: &S, mode: &S::Mode, t: f64, z: &[f64], f: &mut [f64], readout: &mut [f64]) -> Option<String> {
    if readout.is_empty() {
        let why = sys.outside_assumptions_at(mode, t, z);
        if why.is_none() {
            sys.field(mode, t, z, f);
        }
        return why;
    }
    sys.field_and_readout(mode, t, z, f, readout);
    sys.outside_assumptions_in(readout)
}
