//! The mission planner: which behavior runs when, with what commands, and when it may
//! switch (minimum dwell, guard hysteresis), and whether the Theorem-2 reset is applied.

pub mod leg;
pub mod signal;

use signal::Signal;

/// A state guard: the segment ends where [`Guard::value`] crosses 0 upward.
#[derive(Clone, Debug, PartialEq)]
pub enum Guard {
    /// `sign * (z[state] - threshold(t))`, sign `+1` when `rising`.
    Threshold {
        /// Index into the closed loop's state vector.
        state: usize,
        /// Name of that state, for reports.
        state_name: String,
        /// The threshold, a function of time.
        threshold: Signal,
        /// `true`: fires when the state rises above the threshold; `false`: when it falls below.
        rising: bool,
    },
    /// `radius - |z[states] - target|`: fires on arriving within `radius` of `target`.
    Arrival {
        /// Indices of the position states.
        states: Vec<usize>,
        /// The waypoint.
        target: Vec<f64>,
        /// Arrival tolerance (m).
        radius: f64,
    },
}

impl Guard {
    /// Fires where `z[state]` crosses the midpoint of `from` and `to` going from `from`
    /// towards `to` (the guard the `zero-dwell` mutants chatter on).
    pub fn midway(state: usize, state_name: &str, from: f64, to: f64) -> Self {
        Guard::Threshold {
            state,
            state_name: state_name.into(),
            threshold: Signal::Constant { value: 0.5 * (from + to) },
            rising: to > from,
        }
    }

    /// The guard's value at `(t, z)`: it fires where this crosses 0 upward.
    pub fn value(&self, t: f64, z: &[f64]) -> f64 {
        match self {
            Guard::Threshold {
                state, threshold, rising, ..
            } => {
                let d = z[*state] - threshold.eval(t);
                if *rising {
                    d
                } else {
                    -d
                }
            }
            Guard::Arrival { states, target, radius } => {
                let dist2: f64 = states.iter().zip(target).map(|(&i, &c)| (z[i] - c) * (z[i] - c)).sum();
                radius - dist2.sqrt()
            }
        }
    }
}

/// How a segment ends.
#[derive(Clone, Debug, PartialEq)]
pub enum SegmentEnd {
    /// After this many seconds (at least the minimum dwell).
    Duration(f64),
    /// When the guard fires (armed by hysteresis, not before the minimum dwell).
    Guard(Guard),
}

/// One leg of a mission: a behavior with its commands, and how it ends.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment<M> {
    /// The behavior and its commands.
    pub mode: M,
    /// When it ends; the last segment runs until the end of the mission regardless.
    pub end: SegmentEnd,
}

/// How the planner picks the active segment.
#[derive(Clone, Debug, PartialEq)]
pub enum Supervision {
    /// Segments in order, each ending as its [`SegmentEnd`] says.
    Sequence,
    /// The `zero-dwell` mutant: no memory, no dwell, no hysteresis; segment `high` is
    /// active wherever `guard >= 0` and segment `low` elsewhere.
    Memoryless {
        /// The guard.
        guard: Guard,
        /// Segment active where the guard is >= 0.
        high: usize,
        /// Segment active where it is < 0.
        low: usize,
    },
}

/// A mission plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Planner<M> {
    /// The mission's segments.
    pub segments: Vec<Segment<M>>,
    /// Minimum time between switches the planner enforces (s).
    pub min_dwell: f64,
    /// Hysteresis band on guards: a guard is armed only after its value was <= -hysteresis.
    pub hysteresis: f64,
    /// Whether the reset of Theorem 2/4 is applied when a behavior starts after a switch
    /// (false only under the `skip-filter-reset` fault).
    pub reset_on_switch: bool,
    /// How segments are picked.
    pub supervision: Supervision,
}

/// The planner's run-time state.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannerState {
    /// Active segment.
    pub segment: usize,
    /// When it started.
    pub t_start: f64,
    /// Whether its guard is armed (hysteresis).
    pub armed: bool,
}

impl<M: Clone> Planner<M> {
    /// The planner of a mission file: `segments` in order, the dwell and hysteresis, and
    /// the reset of Theorem 2/4 at every start.
    pub fn sequence(segments: Vec<Segment<M>>, min_dwell: f64, hysteresis: f64) -> Self {
        Planner {
            segments,
            min_dwell,
            hysteresis,
            reset_on_switch: true,
            supervision: Supervision::Sequence,
        }
    }

    /// The state at the mission start.
    pub fn start(&self, t: f64, z: &[f64]) -> PlannerState {
        let segment = match &self.supervision {
            Supervision::Sequence => 0,
            Supervision::Memoryless { guard, high, low } => {
                if guard.value(t, z) >= 0.0 {
                    *high
                } else {
                    *low
                }
            }
        };
        self.enter(segment, t, z)
    }

    /// Enters `segment` at `(t, z)`.
    pub fn enter(&self, segment: usize, t: f64, z: &[f64]) -> PlannerState {
        let armed = match self.guard(segment) {
            Some(g) => g.value(t, z) <= -self.hysteresis,
            None => false,
        };
        PlannerState {
            segment,
            t_start: t,
            armed,
        }
    }

    /// The guard that can end `segment`, if any.
    pub fn guard(&self, segment: usize) -> Option<&Guard> {
        match &self.supervision {
            Supervision::Memoryless { guard, .. } => Some(guard),
            Supervision::Sequence => match &self.segments[segment].end {
                SegmentEnd::Guard(g) if segment + 1 < self.segments.len() => Some(g),
                _ => None,
            },
        }
    }

    /// The next time at which the planner must be consulted regardless of the state: the
    /// end of a timed segment, or the end of the dwell of a guarded one.
    pub fn next_time_event(&self, s: &PlannerState) -> Option<f64> {
        match &self.supervision {
            Supervision::Memoryless { .. } => None,
            Supervision::Sequence => {
                if s.segment + 1 >= self.segments.len() {
                    return None;
                }
                match &self.segments[s.segment].end {
                    SegmentEnd::Duration(d) => Some(s.t_start + d.max(self.min_dwell)),
                    SegmentEnd::Guard(_) => Some(s.t_start + self.min_dwell),
                }
            }
        }
    }

    /// Which segment should be active at `(t, z)`, given that the guard was last seen at
    /// `s`: `Some(next)` means switch now. `at_time_event` says `t` is the time event.
    pub fn decide(&self, s: &PlannerState, t: f64, z: &[f64], at_time_event: bool) -> Option<usize> {
        match &self.supervision {
            Supervision::Memoryless { guard, high, low } => {
                let want = if guard.value(t, z) >= 0.0 { *high } else { *low };
                (want != s.segment).then_some(want)
            }
            Supervision::Sequence => {
                let next = s.segment + 1;
                if next >= self.segments.len() {
                    return None;
                }
                match &self.segments[s.segment].end {
                    SegmentEnd::Duration(_) => at_time_event.then_some(next),
                    SegmentEnd::Guard(g) => {
                        let dwelt = at_time_event || t >= s.t_start + self.min_dwell;
                        (dwelt && s.armed && g.value(t, z) >= 0.0).then_some(next)
                    }
                }
            }
        }
    }

    /// Updates the hysteresis arming from the guard's value at the end of an accepted step.
    pub fn observe(&self, s: &mut PlannerState, t: f64, z: &[f64]) {
        if let Some(g) = self.guard(s.segment) {
            if g.value(t, z) <= -self.hysteresis {
                s.armed = true;
            }
        }
    }

    /// The zero-dwell mutant between the first consecutive segments `k - 1`, `k` for which
    /// `guard(mode k - 1, mode k)` gives a guard: segment `k - 1` where it is >= 0, `k`
    /// elsewhere. `None` when no pair gives one.
    pub fn zero_dwell_between(&self, guard: impl Fn(&M, &M) -> Option<Guard>) -> Option<Self> {
        (1..self.segments.len())
            .find_map(|k| guard(&self.segments[k - 1].mode, &self.segments[k].mode).map(|g| self.zero_dwell_mutant(g, k - 1, k)))
    }

    /// The `zero-dwell` mutant of this plan: no dwell, no hysteresis, and a memoryless
    /// guard between segments `high` and `low`.
    pub fn zero_dwell_mutant(&self, guard: Guard, high: usize, low: usize) -> Self {
        Self {
            min_dwell: 0.0,
            hysteresis: 0.0,
            supervision: Supervision::Memoryless { guard, high, low },
            ..self.clone()
        }
    }
}
