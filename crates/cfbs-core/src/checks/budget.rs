//! `disturbance_budget`: the disturbance each bounded departure adds at the run's states
//! (`|J_nu (F_channel - F_nom)|`, as `iss_trace` measures it) is within the budget of the
//! departure's stated worst case ([`Structured::departure_budgets`]: the current's stated
//! magnitude, the model error's stated factor), evaluated at the same states through the
//! same closed-loop code. A controller whose model is off by more than the scenario states
//! (an underestimated drag) admits more disturbance than stated and fails here, although
//! `iss_trace`, which takes whatever disturbance the run had, passes. The comparison stops
//! where an activation leaves the behavior's certified envelope: the budgets and the
//! dissipation inequality are stated on it, so past it the check is not applicable
//! (unless it already failed inside).
//!
//! From the budgets and the behavior's dissipation inequality, the stated ultimate bound:
//! `V~ <= gamma dbar^2 / (2 alpha)` and `|nu_i| <= sqrt((P~^-1)_ii gamma dbar^2 / (2 alpha))`
//! with `dbar^2 = sum over departures of (largest budget)^2`, a departure without a stated
//! bound (noise, saturation) entering with its largest measured disturbance (the report
//! names which).

use super::result::Figure;
use super::result::{num, times, CheckId, CheckResult};
use super::robust::{ErrorJet, RobustCertificate};
use super::variant_field::VariantField;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::Structured;
use serde_json::{json, Value};

/// The budget is compared at every this-many rows of an activation (and its first row).
pub const BUDGET_STRIDE: usize = 10;

/// Relative slack of the comparison: rounding of two evaluations of one expression.
pub const BUDGET_REL_TOLERANCE: f64 = 1e-6;

/// Absolute floor of that slack.
pub const BUDGET_ABS_TOLERANCE: f64 = 1e-12;

/// One departure over one behavior's activations.
#[derive(Clone, Debug, Default)]
struct Tally {
    measured: f64,
    budget: f64,
    ratio: f64,
    ratio_t: f64,
}

/// `|J_nu(z) (F_s(z) - F_nom(z))|`.
fn size<S: Structured>(m: &Mission<S>, s: &VariantField<S>, b: S::Behavior, row: &Row<S>, f_nom: &[f64], buf: &mut Buffers) -> f64 {
    s.at(row.trace, row.k, row.mode, row.t, row.z, &mut buf.f);
    buf.jet.at(&m.system, b, row.z, &buf.f, f_nom);
    buf.jet.d2().sqrt()
}

/// A row of the trace where the disturbances are measured, in the mode it ran: row `k`,
/// its time `t` and state `z`.
struct Row<'a, S: Structured> {
    trace: &'a Trace,
    k: usize,
    mode: &'a S::Mode,
    t: f64,
    z: &'a [f64],
}

/// The field and error-map buffers [`size`] reuses from call to call.
struct Buffers {
    f: Vec<f64>,
    jet: ErrorJet,
}

/// The `disturbance_budget` check of every behavior that ran, when the loop states any
/// budget (none otherwise: nothing is stated to hold the run to). `certs[b]`, when proved,
/// gives the stated ultimate bound.
pub fn check<S: Structured>(m: &Mission<S>, trace: &Trace, certs: &[Option<RobustCertificate>]) -> Vec<CheckResult> {
    let budgets = m.system.departure_budgets();
    if budgets.is_empty() {
        return Vec::new();
    }
    let nominal = m.system.nominal();
    let channels = m.system.departure_channels();
    let nominal_field = VariantField::new(&m.system, &nominal);
    let channel_fields: Vec<VariantField<S>> = channels.iter().map(|(_, s)| VariantField::new(&m.system, s)).collect();
    let group_fields: Vec<Vec<Vec<VariantField<S>>>> = budgets
        .iter()
        .map(|bd| {
            bd.groups
                .iter()
                .map(|g| g.iter().map(|s| VariantField::new(&m.system, s)).collect())
                .collect()
        })
        .collect();
    let n = trace.state_names.len();
    let mut buf = Buffers {
        f: vec![0.0; n],
        jet: ErrorJet::default(),
    };
    let mut out = Vec::new();
    for (b, name) in trace.behavior_names.iter().enumerate() {
        let acts: Vec<_> = trace.activations.iter().filter(|a| a.behavior == b).collect();
        if acts.is_empty() {
            continue;
        }
        let mut tally = vec![Tally::default(); budgets.len()];
        let mut unbounded = vec![0.0f64; channels.len()];
        let mut f_nom = vec![0.0; n];
        let mut non_finite: Option<String> = None;
        let envelope = certs.get(b).and_then(Option::as_ref).map(|c| (c, c.envelope()));
        let mut left: Option<(f64, String)> = None;
        for a in &acts {
            let mode = &m.planner.segments[a.segment].mode;
            let behavior = crate::system::behavior::<S>(b);
            for k in (a.row_start..a.row_end).step_by(BUDGET_STRIDE) {
                let (t, z) = (trace.t[k], trace.state(k));
                // the budgets are stated for the certified envelope: outside it, not compared
                if let Some((c, env)) = &envelope {
                    if let Some((j, s)) = env.outside(&m.system.sigma(behavior, z)) {
                        let sigma = c.sigma_names.get(j).map_or("a coefficient", String::as_str);
                        left.get_or_insert((t, format!("{sigma} = {s:.4}")));
                        break;
                    }
                }
                let row = Row { trace, k, mode, t, z };
                nominal_field.at(trace, k, mode, t, z, &mut f_nom);
                let measured: Vec<f64> = channel_fields
                    .iter()
                    .map(|s| size(m, s, behavior, &row, &f_nom, &mut buf))
                    .collect();
                for (j, (ch, _)) in channels.iter().enumerate() {
                    if !budgets.iter().any(|bd| &bd.channel == ch) {
                        unbounded[j] = unbounded[j].max(measured[j]);
                    }
                }
                for ((bd, groups), tl) in budgets.iter().zip(&group_fields).zip(tally.iter_mut()) {
                    let Some(j) = channels.iter().position(|(c, _)| *c == bd.channel) else {
                        continue;
                    };
                    let budget = groups
                        .iter()
                        .map(|g| {
                            g.iter()
                                .map(|s| size(m, s, behavior, &row, &f_nom, &mut buf))
                                .fold(0.0f64, f64::max)
                                .powi(2)
                        })
                        .sum::<f64>()
                        .sqrt();
                    if !(measured[j].is_finite() && budget.is_finite()) && non_finite.is_none() {
                        non_finite = Some(format!(
                            "the {} disturbance of {name} is {} against its budget {budget} at t = {t:.6} s",
                            bd.channel, measured[j]
                        ));
                    }
                    tl.measured = tl.measured.max(measured[j]);
                    tl.budget = tl.budget.max(budget);
                    let ratio = measured[j] / (budget * (1.0 + BUDGET_REL_TOLERANCE) + BUDGET_ABS_TOLERANCE);
                    if ratio > tl.ratio {
                        (tl.ratio, tl.ratio_t) = (ratio, t);
                    }
                }
            }
        }
        let worst = tally.iter().zip(&budgets).fold((0.0f64, f64::NAN, ""), |w, (tl, bd)| {
            if tl.ratio > w.0 {
                (tl.ratio, tl.ratio_t, bd.channel.name())
            } else {
                w
            }
        });
        let passed = worst.0 <= 1.0;
        let parts: Vec<String> = tally
            .iter()
            .zip(&budgets)
            .map(|(tl, bd)| format!("{} at most {:.1}% of its budget ({})", bd.channel, 100.0 * tl.ratio, bd.how))
            .collect();
        let summary = if passed {
            format!(
                "the disturbance of each stated departure within its budget during {name}: {}",
                parts.join("; ")
            )
        } else {
            format!(
                "{} adds {} x its stated budget at t = {:.3} s during {name}: the departure is larger than the scenario states (for example the controller's model is off by more than the stated model error); {}",
                worst.2,
                times(worst.0, 3),
                worst.1,
                parts.join("; ")
            )
        };
        let mut figures = vec![
            (Figure::MAX_MEASURED_OVER_BUDGET, num(worst.0)),
            (Figure::MAX_MEASURED_OVER_BUDGET_T, num(worst.1)),
            (
                Figure::BUDGETS,
                Value::Array(
                    tally
                        .iter()
                        .zip(&budgets)
                        .map(|(tl, bd)| json!({"departure": bd.channel, "how": bd.how, "max_measured": num(tl.measured), "max_budget": num(tl.budget), "max_ratio": num(tl.ratio)}))
                        .collect(),
                ),
            ),
        ];
        if let Some(Some(c)) = certs.get(b) {
            let measured_only: Vec<&str> = channels
                .iter()
                .zip(&unbounded)
                .filter(|((ch, _), _)| !budgets.iter().any(|bd| &bd.channel == ch))
                .map(|((ch, _), _)| ch.name())
                .collect();
            let d2 = tally.iter().map(|t| t.budget * t.budget).sum::<f64>() + unbounded.iter().map(|x| x * x).sum::<f64>();
            // (the budgets bound |d|, not its parts: the larger gain weighs all of it)
            let v = c.gamma.max(c.gamma_integral) * d2 / (2.0 * c.alpha);
            let pinv = c.matrix().try_inverse();
            let bounds: Vec<Value> = (0..c.p.len())
                .map(|i| json!({"error": c.names[i], "bound": num(pinv.as_ref().map_or(f64::NAN, |p| (p[(i, i)] * v).sqrt()))}))
                .collect();
            figures.push((Figure::STATED_V_BOUND, num(v)));
            figures.push((Figure::STATED_ERROR_BOUNDS, Value::Array(bounds)));
            figures.push((Figure::MEASURED_NOT_BUDGETED, json!(measured_only)));
        }
        figures.push((Figure::LEFT_ENVELOPE_T, num(left.as_ref().map_or(f64::NAN, |l| l.0))));
        let result = CheckResult::new(CheckId::DisturbanceBudget, Some(name.clone()), passed, summary, figures);
        out.push(match (&non_finite, &left) {
            (Some(what), _) => result.not_finite(what),
            // a budget exceeded inside the envelope fails; past it nothing is stated
            (None, Some((t, what))) if passed => result.outside(&format!(
                "{what} at t = {t:.3} s is outside the certified envelope of {name}; the budgets are compared only inside it"
            )),
            _ => result,
        });
    }
    out
}
