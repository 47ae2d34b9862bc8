//! What a simulation records: every accepted step, every activation and every switch.

use serde::Serialize;

/// One behavior activation: from its start (after the reset) to the next switch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Activation {
    /// Behavior number.
    pub behavior: usize,
    /// Planner segment.
    pub segment: usize,
    /// Start time (s).
    pub t_start: f64,
    /// First row of the activation in [`Trace`].
    pub row_start: usize,
    /// One past its last row.
    pub row_end: usize,
}

/// A transition between behaviors (the first activation at t = 0 is not one).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Switch {
    /// Switch time (s).
    pub t: f64,
    /// Behavior name before.
    pub from: String,
    /// Behavior name after.
    pub to: String,
    /// `V` of the new behavior right after the reset.
    pub v_at_start: f64,
}

/// A simulated run.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// Names of the state entries.
    pub state_names: Vec<String>,
    /// Names of the behaviors.
    pub behavior_names: Vec<String>,
    /// Row times.
    pub t: Vec<f64>,
    /// Active planner segment of each row.
    pub segment: Vec<usize>,
    /// States, row after row (`state_names.len()` values each).
    pub z: Vec<f64>,
    /// The vector field the integrator started each row's step with (its first RK4 stage,
    /// `F(t_k, z_k)` in the row's mode), row after row like `z`: NaN at an activation's last
    /// row before a switch, where no step started, and absent for the run's last row. The
    /// checks read it instead of evaluating the field there again ([`Trace::field_at`]).
    pub fields: Vec<f64>,
    /// Names of the loop's readout ([`crate::system::ClosedLoop::readout_names`]).
    pub readout_names: Vec<String>,
    /// The loop's readout from the same evaluation as [`Trace::fields`], row after row
    /// (`readout_names.len()` values each), NaN and absent where `fields` is
    /// ([`Trace::readout_at`]).
    pub readouts: Vec<f64>,
    /// `V_i` of every behavior, row after row (`behavior_names.len()` values each).
    pub v: Vec<f64>,
    /// Activations in order; rows of one activation are contiguous.
    pub activations: Vec<Activation>,
    /// Switches in order.
    pub switches: Vec<Switch>,
    /// Accepted integration steps.
    pub steps: usize,
    /// Why the run stopped before its end time, if it did.
    pub stopped_early: Option<String>,
}

impl Trace {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// State of row `k`.
    pub fn state(&self, k: usize) -> &[f64] {
        let n = self.state_names.len();
        &self.z[k * n..(k + 1) * n]
    }

    /// The field the step from row `k` started with, if a step started there.
    pub fn field_at(&self, k: usize) -> Option<&[f64]> {
        let n = self.state_names.len();
        self.fields
            .get(k * n..(k + 1) * n)
            .filter(|f| f.first().is_some_and(|x| !x.is_nan()))
    }

    /// The loop's readout at row `k` from the evaluation the step from it started with, if
    /// a step started there and the loop has a readout: marked as [`Trace::field_at`]
    /// marks a field, by a first entry that is not NaN (a readout that begins with NaN is
    /// not read; the checks evaluate the loop there instead). It reads the readout's row
    /// alone, not the field's (a check that reads only readouts streams through their
    /// rows, not through the fields').
    pub fn readout_at(&self, k: usize) -> Option<&[f64]> {
        let m = self.readout_names.len();
        if m == 0 {
            return None;
        }
        self.readouts
            .get(k * m..(k + 1) * m)
            .filter(|r| r.first().is_some_and(|x| !x.is_nan()))
    }

    /// `V` of behavior `b` at row `k`.
    pub fn v(&self, k: usize, b: usize) -> f64 {
        self.v[k * self.behavior_names.len() + b]
    }

    /// Index of the state named `name`.
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.state_names.iter().position(|s| s == name)
    }
}
