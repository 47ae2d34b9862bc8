//! The hybrid closed loop: plant and behaviors composed into one continuous-time system per
//! active behavior, with the reset map applied when a behavior starts (Theorems 2 and 4).
//!
//! The simulator integrates [`ClosedLoop::field`]; the checks differentiate
//! [`ClosedLoop::lyapunov`] along that same field with dual numbers. Neither has a copy of
//! the equations of its own.

use crate::real::Real;

/// A vehicle's behaviors, one enum per vehicle (`B1`, `B2`, ...). Traces and reports refer
/// to a behavior by its position in [`Behavior::ALL`].
pub trait Behavior: Copy + Eq + std::fmt::Debug + 'static {
    /// Every behavior, in order.
    const ALL: &'static [Self];

    /// Its name in reports (`"B1"`).
    fn name(self) -> &'static str;

    /// Its position in [`Behavior::ALL`] (the behavior number in traces).
    fn index(self) -> usize;
}

/// Behavior number `index` of loop `S` (a trace's `behavior`, always below
/// `S::Behavior::ALL.len()`).
pub fn behavior<S: ClosedLoop>(index: usize) -> S::Behavior {
    S::Behavior::ALL[index]
}

/// A closed loop of a plant and a set of behaviors.
///
/// The continuous state `z` holds the plant states and every controller state (command
/// filters, the `xi` signals and the shared integral errors) in one flat vector whose
/// layout is [`ClosedLoop::state_names`].
pub trait ClosedLoop {
    /// An active behavior together with the commands the planner gave it.
    type Mode: Clone + std::fmt::Debug;

    /// The loop's behaviors.
    type Behavior: Behavior;

    /// Names of the entries of `z`, in order.
    fn state_names(&self) -> Vec<String>;

    /// Names of the behaviors (`"B1"`, `"B2"`, ...), indexed by behavior number.
    fn behavior_names(&self) -> Vec<String> {
        Self::Behavior::ALL.iter().map(|b| b.name().to_string()).collect()
    }

    /// Which behavior a mode runs.
    fn behavior_of(&self, mode: &Self::Mode) -> Self::Behavior;

    /// `z'` in `mode` at time `t`: plant, filters, `xi` and integrators.
    fn field<T: Real>(&self, mode: &Self::Mode, t: f64, z: &[T], dz: &mut [T]);

    /// Names of the numbers the loop's field evaluation reads out at a state besides `z'`
    /// (for example the applied thrusts and whether one saturated). The simulation records
    /// them at every row a step starts from ([`crate::sim::trace::Trace::readout_at`]), so
    /// that the checks and the metrics read them instead of evaluating the controller at the
    /// row again. None by default.
    fn readout_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// [`ClosedLoop::field`] at `z`, and the readout of [`ClosedLoop::readout_names`] from
    /// the same evaluation, written into `readout` (of that length). By default the field
    /// alone, for a loop without a readout.
    fn field_and_readout(&self, mode: &Self::Mode, t: f64, z: &[f64], dz: &mut [f64], readout: &mut [f64]) {
        let _ = readout;
        self.field(mode, t, z, dz);
    }

    /// The readout of [`ClosedLoop::readout_names`] at `(t, z)`, for a state no step
    /// started from: by default [`ClosedLoop::field_and_readout`]'s. A loop may evaluate it
    /// more cheaply, but it must give the same numbers.
    fn readout(&self, mode: &Self::Mode, t: f64, z: &[f64]) -> Vec<f64> {
        let n = self.readout_names().len();
        if n == 0 {
            // a loop without a readout: nothing to evaluate
            return Vec::new();
        }
        let mut dz = vec![0.0; z.len()];
        let mut readout = vec![0.0; n];
        self.field_and_readout(mode, t, z, &mut dz, &mut readout);
        readout
    }

    /// Why the theorem's assumptions fail at a state whose readout
    /// ([`ClosedLoop::readout_names`]) is `readout`, if they do (for example a saturated
    /// actuator); the checks then report the state instead of judging it. None by default.
    fn outside_assumptions_in(&self, _readout: &[f64]) -> Option<String> {
        None
    }

    /// Why the theorem's assumptions fail at `(t, z)`, if they do: by default
    /// [`ClosedLoop::outside_assumptions_in`] of its readout ([`ClosedLoop::readout`]), the
    /// one judgement whether the readout was recorded at a row or is evaluated afresh. A loop
    /// without a readout may judge here directly instead; a loop with one must not, since
    /// the checks then judge the rows a step started from by their recorded readout.
    fn outside_assumptions_at(&self, mode: &Self::Mode, t: f64, z: &[f64]) -> Option<String> {
        self.outside_assumptions_in(&self.readout(mode, t, z))
    }

    /// The reset applied when `mode` starts (Theorem 2): every filtered command of the
    /// behavior set to the current state, every `xi` to 0, integral errors kept.
    fn reset(&self, mode: &Self::Mode, t: f64, z: &mut [f64]);

    /// The loop's discrete-time part, if it has one (a navigation filter fed by sampled
    /// sensors): the simulator makes a fresh one for every run and calls it at the start
    /// and after every accepted step. It may write only the states the loop holds for it
    /// (their derivative is 0 in [`ClosedLoop::field`]); the continuous part reads them.
    fn sampler(&self) -> Option<Box<dyn Sampler<Self>>>
    where
        Self: Sized,
    {
        None
    }

    /// `V_i(z)` of behavior `behavior`, in the coordinates its theorem uses (shifted
    /// integral errors `e - e*` under a constant model error, Remark 2).
    fn lyapunov<T: Real>(&self, behavior: Self::Behavior, z: &[T]) -> T;

    /// `V_i(z)` of every behavior, in [`Behavior::ALL`]'s order, into `out` (the trace
    /// records them at every row): bit for bit [`ClosedLoop::lyapunov`] of each, which is
    /// the default; a loop whose behaviors share the work (the errors of one state) does it
    /// once.
    fn lyapunov_all(&self, z: &[f64], out: &mut [f64]) {
        for (v, b) in out.iter_mut().zip(Self::Behavior::ALL) {
            *v = self.lyapunov(*b, z);
        }
    }

    /// States that `V_i` of `behavior` does not read (a filter's rate, a clock), a hint that
    /// makes the exact derivative check cheaper: it takes their part of `grad V . F` in one
    /// dual evaluation instead of one each ([`crate::checks::lyapunov_derivative`]). A wrong
    /// hint leaves `V'` exact; it can only shrink the check's scale, which makes the check
    /// stricter, never laxer. Default: none.
    fn lyapunov_ignores(&self, _behavior: Self::Behavior) -> Vec<usize> {
        Vec::new()
    }

    /// `W_i(z) >= 0`, the decrease the theorem promises: `V_i' = -W_i` under a perfect model.
    fn decrease<T: Real>(&self, behavior: Self::Behavior, z: &[T]) -> T;

    /// Signals other than `z` worth logging (commands, control) at `(t, z)`, in the order
    /// of [`ClosedLoop::output_names`].
    fn outputs(&self, mode: &Self::Mode, t: f64, z: &[f64]) -> Vec<f64>;

    /// Names of [`ClosedLoop::outputs`], in order.
    fn output_names(&self) -> Vec<String>;

    /// A sentence on the coordinates `V` is evaluated in, when they are not the plain ones.
    fn lyapunov_note(&self) -> Option<String> {
        None
    }

    /// Why the reset cannot do what the theorem's reset does at this state, if it cannot:
    /// for example a command filter whose magnitude limit is below the state it must start
    /// at, so that the filtered command is clamped and the compensated error is not zeroed.
    /// The switching checks then report that start instead of judging it. None by default.
    fn reset_outside_assumptions(&self, _mode: &Self::Mode, _t: f64, _z: &[f64]) -> Option<String> {
        None
    }

    /// What the reset cannot zero at this state, by compensated-error coordinate: each
    /// coordinate's name (as the behavior's structure names it) and the largest magnitude
    /// the reset leaves in it (a clamped command filter's state beyond its limit). The
    /// switching ISS check allows exactly this at such a start, and judges it; a start the
    /// vehicle says is outside the reset but gives no residual for is reported, not judged.
    /// None by default.
    fn reset_residual(&self, _mode: &Self::Mode, _t: f64, _z: &[f64]) -> Vec<(String, f64)> {
        Vec::new()
    }

    /// Standard deviation of the random perturbation of each state entry that the
    /// derivative check adds to states along a trace (0 for entries that must not move,
    /// such as a clock), so that the identity is also tested where the compensated errors
    /// are not zero. Default 1 for every entry.
    fn perturbation_scale(&self) -> Vec<f64> {
        vec![1.0; self.state_names().len()]
    }

    /// Options that take the whole run outside the theorem's assumptions (noise, current,
    /// model error); empty for a perfect model.
    fn departures(&self) -> Vec<String> {
        Vec::new()
    }
}

pub use cfbs_kernel::system::Coefficients;

/// A loop's discrete-time part ([`ClosedLoop::sampler`]).
pub trait Sampler<S: ClosedLoop> {
    /// At time `t`, after the step that reached `z` (or at the start, before the first
    /// behavior's reset), in `mode`: update the discrete state and write the sampled
    /// states of `z`.
    fn sample(&mut self, sys: &S, mode: &S::Mode, t: f64, z: &mut [f64]);

    /// At time `t`, in `mode`, just before a step from `z`: after the last
    /// [`Sampler::sample`] and after any reset the planner applied since, so `z` is the
    /// state the step integrates from. A discrete part that measures the motion over the
    /// step (an IMU's mean over its sample period) takes the motion's start here: a sample
    /// or a reset changes what the controller reads, and with it the acceleration. Nothing
    /// by default: a discrete part that only samples.
    fn starts_step(&mut self, _sys: &S, _mode: &S::Mode, _t: f64, _z: &[f64]) {}
}

/// A closed loop whose behaviors expose their compensated-error structure (for the
/// certificates): the exact matrices, and the error vector and coefficients at a state.
pub trait Structured: ClosedLoop {
    /// The structure of behavior `behavior` (see [`cfbs_kernel::structure`]).
    fn structure(&self, behavior: Self::Behavior) -> cfbs_kernel::structure::ErrorStructure;

    /// The error vector `nu` of `behavior` at `z`, in the structure's coordinate order.
    fn errors<T: Real>(&self, behavior: Self::Behavior, z: &[T]) -> Vec<T>;

    /// [`Structured::errors`] written into `out` (cleared first): the robust checks ask at
    /// every row, and a loop that writes them in place saves an allocation there. By
    /// default, [`Structured::errors`] copied.
    fn errors_into<T: Real>(&self, behavior: Self::Behavior, z: &[T], out: &mut Vec<T>) {
        out.clear();
        out.extend(self.errors(behavior, z));
    }

    /// The coefficients `sigma` of `behavior` at `z`, in the structure's order: generic, so
    /// that the proofs through the code ([`crate::proof`]) evaluate the same function the
    /// robust checks bound.
    fn sigma<T: Real>(&self, behavior: Self::Behavior, z: &[T]) -> Vec<T>;

    /// [`Structured::sigma`] written into `out` (cleared first), as
    /// [`Structured::errors_into`]. By default, [`Structured::sigma`] copied.
    fn sigma_into(&self, behavior: Self::Behavior, z: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.extend(self.sigma(behavior, z));
    }

    /// Where `behavior`'s coefficients range: the envelope the rate and dissipation
    /// inequalities are certified on. By default a structure without coefficients is
    /// [`Coefficients::Constant`], and one with coefficients has no envelope stated (its
    /// robust certificate is then not proved, and the robust checks say not verified).
    fn coefficients(&self, behavior: Self::Behavior) -> Coefficients {
        let st = self.structure(behavior);
        match st.sigma.first() {
            None => Coefficients::Constant,
            Some((name, _)) => Coefficients::Envelope {
                statement: "no envelope stated".into(),
                envelope: Err(cfbs_kernel::envelope::Unbounded { coefficient: name.clone() }),
            },
        }
    }

    /// Wider envelopes than [`Structured::coefficients`]'s, narrowest first: a run whose
    /// activations of `behavior` leave the first is judged against the narrowest of these
    /// that holds them (certified the same way, at the lower rates a wider box allows).
    /// None by default.
    fn wider_coefficients(&self, _behavior: Self::Behavior) -> Vec<Coefficients> {
        Vec::new()
    }

    /// The same closed loop under the theorem's assumptions: the plant the controller
    /// models, no current, no measurement noise, no actuator saturation; the controller
    /// (with any defect it has) unchanged. The robust checks take the difference of the two
    /// vector fields at a state as the disturbance the departures cause.
    fn nominal(&self) -> Self
    where
        Self: Sized;

    /// This loop with its actuators unlimited, if they have a limit: the departure whose
    /// effect the run knows exactly at every state (the thrust delivered beside the thrust
    /// requested). The robust checks carry its defect through the certified error dynamics
    /// as a known input (the response `zeta`, docs/CHECKS.md) instead of admitting it as a
    /// disturbance of unknown direction. `None` by default: a saturation defect then counts
    /// as disturbance.
    fn without_actuator_limits(&self) -> Option<Self>
    where
        Self: Sized,
    {
        None
    }

    /// Whether this loop is its nominal form ([`Structured::nominal`]) but for what its
    /// readout shows (a saturated actuator): then, at a state whose readout shows the
    /// theorem's assumptions holding ([`ClosedLoop::outside_assumptions_in`] none), the
    /// nominal loop's field is this loop's, bit for bit, and the robust checks take the
    /// field the trace recorded there for the nominal one instead of evaluating it again.
    /// False by default: the nominal field is always evaluated.
    fn nominal_but_for_readout(&self) -> bool {
        false
    }

    /// Whether `variant` (one of this loop's [`Structured::nominal`],
    /// [`Structured::departure_channels`] or [`Structured::departure_budgets`] loops)
    /// controls as this loop does at every state: the same controller reading the same
    /// measurements, so that its field follows from this loop's field and readout at a
    /// state ([`Structured::field_after_readout`]). False by default.
    fn shares_control(&self, _variant: &Self) -> bool
    where
        Self: Sized,
    {
        false
    }

    /// This loop's field at `(mode, t, z)` into `out`, given the field `field` and the
    /// readout `readout` that a loop `source` with `source.shares_control(self)` had at the
    /// same point (the row the simulation recorded): a loop whose field after its readout
    /// is cheap (the plant driven by the recorded thrusts) computes only that part. Bit for
    /// bit [`ClosedLoop::field`], which is the default.
    fn field_after_readout(&self, mode: &Self::Mode, t: f64, z: &[f64], _field: &[f64], _readout: &[f64], out: &mut [f64]) {
        self.field(mode, t, z, out);
    }

    /// The departures one at a time, for the reports: each is [`Structured::nominal`] with
    /// only that departure put back (`("current", ...)`, `("noise", ...)`), so that the
    /// robust checks can say how much of the disturbance each one makes. Together they
    /// must be every way the loop's field differs from the nominal one: with one channel,
    /// that channel is the loop itself (and the checks use the loop's own disturbance for
    /// it). Empty by default.
    fn departure_channels(&self) -> Vec<(Channel, Self)>
    where
        Self: Sized,
    {
        Vec::new()
    }

    /// The stated worst case of each departure the scenario bounds (a current's magnitude,
    /// a model error's factor), as loops: the a-priori budget the run's disturbance is held
    /// to ([`crate::checks::budget`]). Empty by default (nothing is stated).
    fn departure_budgets(&self) -> Vec<DepartureBudget<Self>>
    where
        Self: Sized,
    {
        Vec::new()
    }
}

/// The name of a departure channel: what [`Structured::departure_channels`] and
/// [`Structured::departure_budgets`] agree on and the robust checks report by. The shared
/// departures are the constants; a vehicle's own names its own ([`Channel::own`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct Channel(&'static str);

impl Channel {
    /// A current in the water.
    pub const CURRENT: Channel = Channel("ocean current");
    /// Noise on the measurements the controller reads.
    pub const NOISE: Channel = Channel("measurement noise");
    /// The controller reads a navigation filter's estimate, not the state.
    pub const NAVIGATION: Channel = Channel("navigation error");
    /// The plant's parameters differ from the controller's model.
    pub const MODEL_ERROR: Channel = Channel("model error");
    /// A thruster at its limit.
    pub const SATURATION: Channel = Channel("thruster saturation");

    /// A channel of a vehicle's own, named `name`.
    pub const fn own(name: &'static str) -> Channel {
        Channel(name)
    }

    /// Its name in reports.
    pub const fn name(self) -> &'static str {
        self.0
    }
}

impl std::fmt::Display for Channel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

/// A departure's stated worst case. At a state `z` the budget is
/// `sqrt(sum over groups of max over the group's loops of |J_nu(z) (F_loop(z) - F_nom(z))|^2)`:
/// a group per independent direction of the departure (a current's three axes), the loops
/// of a group its extremes along it (plus and minus), so that a departure whose effect is
/// linear in its value is bounded by the Frobenius norm of its sensitivity times its stated
/// size.
#[derive(Clone, Debug)]
pub struct DepartureBudget<S> {
    /// The departure channel it bounds (a name from [`Structured::departure_channels`]).
    pub channel: Channel,
    /// How the worst case was derived from the scenario, for the report.
    pub how: String,
    /// The loops under the stated worst case, grouped by direction.
    pub groups: Vec<Vec<S>>,
}

impl<S> DepartureBudget<S> {
    /// A departure of magnitude at most `size` in any direction of three axes (a current):
    /// one group per axis, the loops `at(+size e_i)` and `at(-size e_i)`.
    pub fn along_axes(channel: Channel, how: String, size: f64, at: impl Fn([f64; 3]) -> S) -> Self {
        let groups = (0..3)
            .map(|i| {
                let axis = |s: f64| std::array::from_fn(|k| if k == i { s * size } else { 0.0 });
                vec![at(axis(1.0)), at(axis(-1.0))]
            })
            .collect();
        DepartureBudget { channel, how, groups }
    }

    /// A model error stated as a factor `f` (the plant's `what` within `1/f` and `f` times
    /// the controller's model): one group of the loops `at(f)` and `at(1/f)`. With none
    /// stated, the factor is 1: the model itself, a budget of 0.
    pub fn within_factor(stated: Option<f64>, what: &str, at: impl Fn(f64) -> S) -> Self {
        let f = stated.unwrap_or(1.0);
        DepartureBudget {
            channel: Channel::MODEL_ERROR,
            how: match stated {
                Some(f) => format!("plant {what} between 1/{f} and {f} times the model's"),
                None => "no model error stated: the plant is the controller's model".into(),
            },
            groups: vec![vec![at(f), at(1.0 / f)]],
        }
    }
}
