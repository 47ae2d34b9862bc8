//! The simulator: integrates plant and controller as one continuous-time system, asks the
//! planner at every step, and locates each switch exactly.
//!
//! Integration is classical RK4 at a fixed step `dt`, shortened to land exactly on every
//! time event (a timed segment's end, a dwell's end, the mission's end). A state guard that
//! fires inside a step is located by bisection on the step length, re-integrating from the
//! step's start, to [`EVENT_TOLERANCE`] s: the switch happens at the first time the guard
//! holds for the numerical solution, not at the next grid point. A loop's discrete-time
//! part ([`crate::system::Sampler`]) acts at the start, before the first reset, and after
//! every accepted step, and sees the state each step starts from.

pub mod rk4;
pub mod trace;

use crate::planner::{Planner, PlannerState};
use crate::system::{Behavior, ClosedLoop};
use rk4::Rk4;
use trace::{Activation, Switch, Trace};

/// Width of the bracket to which a guard crossing is located (s).
pub const EVENT_TOLERANCE: f64 = 1e-12;

/// Step size, end time and safeguards of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Largest integration step (s).
    pub dt: f64,
    /// End time (s).
    pub t_end: f64,
    /// The run stops (and says so) after this many switches: a Zeno run would not end.
    pub max_switches: usize,
}

/// Why a simulation could not go on.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A state became NaN or infinite.
    #[error("state '{state}' became {value} at t = {t} s (the closed loop diverged; try a smaller dt or check the gains)")]
    NonFinite {
        /// Time of the step that produced it.
        t: f64,
        /// Name of the state.
        state: String,
        /// Its value.
        value: f64,
    },
    /// The configuration is unusable.
    #[error("{field}: {reason}")]
    Config {
        /// Field name.
        field: &'static str,
        /// Why.
        reason: String,
    },
}

/// A mission ready to simulate: closed loop, plan, set-up and the specification the
/// checks hold it to.
#[derive(Clone, Debug)]
pub struct Mission<S: ClosedLoop> {
    /// The closed loop.
    pub system: S,
    /// The plan (possibly a fault's mutant).
    pub planner: Planner<S::Mode>,
    /// Initial state (the first activation's reset is applied to it).
    pub initial: Vec<f64>,
    /// Step, end time, switch limit.
    pub config: SimConfig,
    /// The minimum dwell the mission requires (what the Zeno check holds the run to).
    pub required_dwell: f64,
    /// Window length of the Zeno check (s).
    pub zeno_window: f64,
}

impl<S: ClosedLoop> Mission<S> {
    /// Simulates the mission.
    pub fn simulate(&self) -> Result<Trace, SimError> {
        simulate(&self.system, &self.planner, &self.initial, &self.config)
    }
}

/// Simulates `sys` under `plan` from `z0` (the initial activation's reset is applied to
/// it first, as the planner does at every behavior start).
pub fn simulate<S: ClosedLoop>(sys: &S, plan: &Planner<S::Mode>, z0: &[f64], cfg: &SimConfig) -> Result<Trace, SimError> {
    validate(plan, z0, sys, cfg)?;
    let names = sys.state_names();
    let behaviors = sys.behavior_names();
    let n = names.len();
    let readout_names = sys.readout_names();
    let nr = readout_names.len();
    let mut trace = Trace {
        state_names: names,
        behavior_names: behaviors,
        readout_names,
        ..Trace::default()
    };
    // every step is a row, and each segment of a sequence adds at most three: its time
    // event's (a step cut short at its end or at its dwell's), a guard crossing's and the
    // reset's. Room for them all up front, since a vector that outgrows its room is copied
    // whole (the state and field rows, 6 MB each for a 150 s AUV mission); a planner that
    // switches more often (the memoryless zero-dwell fault) still runs, its rows copied.
    let rows = (cfg.t_end / cfg.dt).ceil() as usize + 3 * plan.segments.len() + 16;
    trace.t.reserve(rows);
    trace.segment.reserve(rows);
    trace.z.reserve(rows * n);
    trace.fields.reserve(rows * n);
    trace.readouts.reserve(rows * nr);
    trace.v.reserve(rows * trace.behavior_names.len());
    let mut rk = Rk4::new(n, nr);
    let mut z = z0.to_vec();
    let mut z1 = vec![0.0; n];
    let mut t = 0.0;
    let mut ps = plan.start(t, &z);
    let mut sampler = sys.sampler();
    if let Some(s) = &mut sampler {
        s.sample(sys, &plan.segments[ps.segment].mode, t, &mut z);
        check_finite(&trace.state_names, t, &z)?;
    }
    sys.reset(&plan.segments[ps.segment].mode, t, &mut z);
    begin_activation(sys, plan, &ps, t, &z, &mut trace);

    while t < cfg.t_end {
        let mode = &plan.segments[ps.segment].mode;
        let event = plan.next_time_event(&ps).filter(|&te| te > t);
        let (mut h, mut t1, mut at_event) = (cfg.dt, t + cfg.dt, false);
        if cfg.t_end <= t1 {
            (h, t1) = (cfg.t_end - t, cfg.t_end);
        }
        if let Some(te) = event.filter(|&te| te <= t1) {
            (h, t1, at_event) = (te - t, te, true);
        }
        if let Some(s) = &mut sampler {
            s.starts_step(sys, mode, t, &z);
        }
        rk.step(sys, mode, t, &z, h, &mut z1);
        check_finite(&trace.state_names, t1, &z1)?;
        let mut decision = plan.decide(&ps, t1, &z1, at_event);
        if decision.is_some() && !at_event {
            // A state guard: find the first time in (t, t1] at which it holds.
            if let Some(now) = plan.decide(&ps, t, &z, false) {
                decision = Some(now);
                (t1, h) = (t, 0.0);
                z1.copy_from_slice(&z);
            } else {
                let (mut lo, mut hi) = (0.0, h);
                while hi - lo > EVENT_TOLERANCE {
                    let mid = 0.5 * (lo + hi);
                    rk.step(sys, mode, t, &z, mid, &mut z1);
                    if plan.decide(&ps, t + mid, &z1, false).is_some() {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                h = hi;
                t1 = t + hi;
                rk.step(sys, mode, t, &z, h, &mut z1);
                decision = plan.decide(&ps, t1, &z1, false).or(decision);
            }
        }
        if h > 0.0 {
            // the field the step started with, for the row it started from
            trace.fields.extend_from_slice(rk.first_stage());
            trace.readouts.extend_from_slice(rk.first_readout());
            std::mem::swap(&mut z, &mut z1);
            t = t1;
            if let Some(s) = &mut sampler {
                s.sample(sys, mode, t, &mut z);
                check_finite(&trace.state_names, t, &z)?;
            }
            trace.steps += 1;
            plan.observe(&mut ps, t, &z);
            push_row(sys, &ps, t, &z, &mut trace);
        }
        if let Some(next) = decision {
            if trace.switches.len() >= cfg.max_switches {
                trace.stopped_early = Some(format!(
                    "stopped at t = {t} s after {} switches (max_switches): the planner switches without end",
                    trace.switches.len()
                ));
                break;
            }
            // no step starts from the last row in its mode
            trace.fields.extend(std::iter::repeat_n(f64::NAN, n));
            trace.readouts.extend(std::iter::repeat_n(f64::NAN, nr));
            let from = sys.behavior_of(&plan.segments[ps.segment].mode).index();
            ps = plan.enter(next, t, &z);
            let new_mode = &plan.segments[ps.segment].mode;
            if plan.reset_on_switch {
                sys.reset(new_mode, t, &mut z);
            }
            close_activation(&mut trace);
            begin_activation(sys, plan, &ps, t, &z, &mut trace);
            let to = sys.behavior_of(new_mode).index();
            let v_at_start = trace.v(trace.len() - 1, to);
            trace.switches.push(Switch {
                t,
                from: trace.behavior_names[from].clone(),
                to: trace.behavior_names[to].clone(),
                v_at_start,
            });
        }
    }
    close_activation(&mut trace);
    Ok(trace)
}

fn validate<S: ClosedLoop>(plan: &Planner<S::Mode>, z0: &[f64], sys: &S, cfg: &SimConfig) -> Result<(), SimError> {
    let bad = |field, reason: String| Err(SimError::Config { field, reason });
    if !(cfg.dt.is_finite() && cfg.dt > 0.0) {
        return bad("dt", format!("must be a finite number > 0, got {}", cfg.dt));
    }
    if !(cfg.t_end.is_finite() && cfg.t_end > 0.0) {
        return bad("t_end", format!("must be a finite number > 0, got {}", cfg.t_end));
    }
    if plan.segments.is_empty() {
        return bad("segments", "a mission needs at least one segment".into());
    }
    if z0.len() != sys.state_names().len() {
        return bad("initial", format!("expected {} states, got {}", sys.state_names().len(), z0.len()));
    }
    if let Some(k) = z0.iter().position(|v| !v.is_finite()) {
        return bad("initial", format!("state '{}' must be finite, got {}", sys.state_names()[k], z0[k]));
    }
    Ok(())
}

fn check_finite(names: &[String], t: f64, z: &[f64]) -> Result<(), SimError> {
    if all_finite(z) {
        return Ok(());
    }
    match z.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(SimError::NonFinite {
            t,
            state: names[k].clone(),
            value: z[k],
        }),
        None => Ok(()),
    }
}

/// Whether every entry of `z` is a finite number: one pass in four lanes without early
/// exit (the test of every step; [`check_finite`] looks for the first one only when not).
fn all_finite(z: &[f64]) -> bool {
    let mut bad = [false; 4];
    let mut chunks = z.chunks_exact(4);
    for c in &mut chunks {
        for (b, v) in bad.iter_mut().zip(c) {
            *b |= !v.is_finite();
        }
    }
    !(bad.contains(&true) || chunks.remainder().iter().any(|v| !v.is_finite()))
}

fn push_row<S: ClosedLoop>(sys: &S, ps: &PlannerState, t: f64, z: &[f64], trace: &mut Trace) {
    trace.t.push(t);
    trace.segment.push(ps.segment);
    trace.z.extend_from_slice(z);
    let start = trace.v.len();
    trace.v.resize(start + trace.behavior_names.len(), 0.0);
    sys.lyapunov_all(z, &mut trace.v[start..]);
}

fn begin_activation<S: ClosedLoop>(sys: &S, plan: &Planner<S::Mode>, ps: &PlannerState, t: f64, z: &[f64], trace: &mut Trace) {
    push_row(sys, ps, t, z, trace);
    trace.activations.push(Activation {
        behavior: sys.behavior_of(&plan.segments[ps.segment].mode).index(),
        segment: ps.segment,
        t_start: t,
        row_start: trace.len() - 1,
        row_end: trace.len(),
    });
}

fn close_activation(trace: &mut Trace) {
    let end = trace.len();
    if let Some(a) = trace.activations.last_mut() {
        a.row_end = end;
    }
}

#[cfg(test)]
mod tests {
    use super::all_finite;

    /// Every length up to three full lanes and a remainder, every position, one or two
    /// non-finite entries (two in one lane too), and finite extremes.
    #[test]
    fn all_finite_finds_every_non_finite_entry() {
        let finite = [f64::MAX, -f64::MAX, f64::MIN_POSITIVE, 5e-324, -0.0, 0.0, 1.5];
        for n in 0..14 {
            let z: Vec<f64> = (0..n).map(|i| finite[i % finite.len()]).collect();
            assert!(all_finite(&z), "{z:?}");
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for i in 0..n {
                    let mut one = z.clone();
                    one[i] = bad;
                    assert!(!all_finite(&one), "{one:?}");
                    for j in (i + 1)..n {
                        let mut two = one.clone();
                        two[j] = bad;
                        assert!(!all_finite(&two), "{two:?}");
                    }
                }
            }
        }
    }
}
