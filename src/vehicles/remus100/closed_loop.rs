//! The REMUS 100's closed loop: plant, the three chains' controller and the planner's
//! survey legs as one hybrid system, with the reset of Theorem 2 at every behavior start,
//! and its structured form for the certificates (proofs/remus100.md, C9).

use super::controller::{chain_states, couplings, Control, CtlState, RemusController};
use super::plant::RemusPlant;
use crate::derivations::remus100::{StatedEnvelope, COORDINATES};
use crate::kernel::structure::ErrorStructure;
use crate::real::Real;
use crate::system::{Behavior, Channel, ClosedLoop, Coefficients, Structured};
use cfbs_core::system::DepartureBudget;

/// `eta` (6), `nu` (6), `delta_r, delta_s, n`, the nine chain filters (9 x 2), `xi` (6),
/// `e` (3).
pub const DIM: usize = 42;
/// Offset of the actuators `(delta_r, delta_s, n)`.
pub const ACT: usize = 12;
/// Offset of the chain filters `(x_c_k, x_c_k')`, in [`COORDINATES`] order.
pub const FILT: usize = 15;
/// Offset of `xi` (psi, z, zeta, r, q, u).
pub const XI: usize = 33;
/// Offset of the integral errors (r, q, u).
pub const EI: usize = 39;

/// Pose coordinate names.
pub const POSE: [&str; 6] = ["x", "y", "z", "phi", "theta", "psi"];
/// Body velocity names.
pub const VEL: [&str; 6] = ["u", "v", "w", "p", "q", "r"];
/// Actuator names.
pub const ACTUATORS: [&str; 3] = ["delta_r", "delta_s", "n"];

/// The two behaviors: both fly a survey leg by line of sight at a depth and a speed; they
/// differ in their gains.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RemusBehavior {
    /// A survey line: gentle gains, for a steady track.
    Line,
    /// A turn onto the next line: stiffer heading gains.
    Turn,
}

impl Behavior for RemusBehavior {
    const ALL: &'static [Self] = &[RemusBehavior::Line, RemusBehavior::Turn];

    fn name(self) -> &'static str {
        match self {
            RemusBehavior::Line => "line",
            RemusBehavior::Turn => "turn",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// A survey leg: a horizontal line from `from` to `to` (north, east; m) flown at `depth`
/// (m) and `speed` (m/s).
#[derive(Clone, Debug, PartialEq)]
pub struct SurveyLeg {
    /// Where the line starts.
    pub from: [f64; 2],
    /// Where it ends.
    pub to: [f64; 2],
    /// Depth (m).
    pub depth: f64,
    /// Surge speed (m/s).
    pub speed: f64,
}

/// A behavior with its leg.
#[derive(Clone, Debug, PartialEq)]
pub struct RemusMode {
    /// The behavior.
    pub behavior: RemusBehavior,
    /// The leg.
    pub leg: SurveyLeg,
}

/// The loop: plant, controller, the environment and the guidance.
#[derive(Clone, Debug, PartialEq)]
pub struct RemusLoop {
    /// The vehicle.
    pub plant: RemusPlant,
    /// The controller.
    pub controller: RemusController,
    /// Constant current `(V_c, beta_c)` (m/s, rad), if any.
    pub current: Option<(f64, f64)>,
    /// The line-of-sight guidance's look-ahead distance (m).
    pub lookahead: f64,
    /// The envelope the gains file states (the certificates' hypothesis).
    pub envelope: StatedEnvelope,
}

fn ctl<T: Real>(z: &[T]) -> CtlState<T> {
    CtlState {
        command: std::array::from_fn(|k| z[FILT + 2 * k]),
        rate: std::array::from_fn(|k| z[FILT + 2 * k + 1]),
        xi: std::array::from_fn(|k| z[XI + k]),
        e: std::array::from_fn(|k| z[EI + k]),
    }
}

/// `angle + 2 pi k` nearest to `near`.
fn unwrap_near(angle: f64, near: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    angle + tau * ((near - angle) / tau).round()
}

/// The same plant with the fin and propeller limits of `limits`.
fn with_limits_of(p: &RemusPlant, limits: &RemusPlant) -> RemusPlant {
    let mut params = p.params.clone();
    params.fin_limit_deg = limits.params.fin_limit_deg;
    params.propeller.max_rpm = limits.params.propeller.max_rpm;
    RemusPlant::new(params).expect("the limits do not change M")
}

/// The same plant with actuators that take any value (no fin or propeller limit): the
/// controller's view of the vehicle.
pub fn unlimited(p: &RemusPlant) -> RemusPlant {
    let mut params = p.params.clone();
    params.fin_limit_deg = f64::INFINITY;
    params.propeller.max_rpm = f64::INFINITY;
    RemusPlant::new(params).expect("the limits do not change M")
}

impl RemusLoop {
    /// The references `(psi, z, u)` in `mode` at the vehicle's position `(x, y)` and body
    /// velocity over ground `(u, v)`: the line-of-sight course `chi - atan(e / lookahead)`
    /// (`chi` the line's direction, `e` the cross-track error, to starboard) less the
    /// crab angle `atan2(v, u)` the current and the turn give, unwrapped to the filtered
    /// heading `psi_c`.
    pub fn reference(&self, mode: &RemusMode, [x, y]: [f64; 2], [u, v]: [f64; 2], psi_c: f64) -> [f64; 3] {
        let leg = &mode.leg;
        let (dx, dy) = (leg.to[0] - leg.from[0], leg.to[1] - leg.from[1]);
        let chi = libm::atan2(dy, dx);
        let (s, c) = libm::sincos(chi);
        let cross = -(x - leg.from[0]) * s + (y - leg.from[1]) * c;
        let psi = chi + libm::atan2(-cross, self.lookahead) - libm::atan2(v, u);
        [unwrap_near(psi, psi_c), leg.depth, leg.speed]
    }

    /// The control law at `z` in `mode`: the controller's output and the commands the
    /// actuators take (clipped at the plant's limits).
    pub fn control<T: Real>(&self, mode: &RemusMode, z: &[T]) -> (Control<T>, [T; 3]) {
        let reference = self.reference(mode, [z[0].value(), z[1].value()], [z[6].value(), z[7].value()], z[FILT].value());
        let out = self.controller.control(mode.behavior.index(), &z[..ACT + 3], &ctl(z), reference);
        let (fin, rpm) = (self.plant.fin_limit(), self.plant.params.propeller.max_rpm);
        let applied = [
            crate::real::clip(out.command[0], -fin, fin),
            crate::real::clip(out.command[1], -fin, fin),
            crate::real::clip(out.command[2], -rpm, rpm),
        ];
        (out, applied)
    }

    fn field_control<T: Real>(&self, mode: &RemusMode, z: &[T], dz: &mut [T]) -> (Control<T>, [T; 3]) {
        let (out, applied) = self.control(mode, z);
        self.plant
            .derivative(&z[..ACT + 3], applied, self.current.unwrap_or((0.0, 0.0)), &mut dz[..ACT + 3]);
        for k in 0..9 {
            let (a, b) = self.controller.filters.0[k].derivative(z[FILT + 2 * k], z[FILT + 2 * k + 1], out.inputs[k]);
            dz[FILT + 2 * k] = a;
            dz[FILT + 2 * k + 1] = b;
        }
        dz[XI..XI + 6].copy_from_slice(&out.xi_rate);
        dz[EI..EI + 3].copy_from_slice(&out.e_rate);
        (out, applied)
    }

    /// Where Theorem 2's reset starts each chain filter at `z`: at its chain state, the
    /// heading, depth and `zeta = sin(theta)` filters moving at the rates the kinematics
    /// give (`psi'`, `z'`, `cos(theta) theta'`: the bumpless reset), the others at rest.
    fn filter_starts(z: &[f64]) -> [(f64, f64); 9] {
        let (s, a) = chain_states(&z[..ACT + 3]);
        let rot = crate::vehicles::kinematics::rotation(z[3], z[4], z[5]);
        let ang = crate::vehicles::kinematics::angular(z[3], z[4]);
        let lin = crate::vehicles::kinematics::times(&rot, [z[6], z[7], z[8]]);
        let turn = crate::vehicles::kinematics::times(&ang, [z[9], z[10], z[11]]);
        let rates = [turn[2], lin[2], libm::cos(z[4]) * turn[1]];
        std::array::from_fn(|k| {
            if k < 6 {
                (s[k], if k < 3 { rates[k] } else { 0.0 })
            } else {
                (a[k - 6], 0.0)
            }
        })
    }
}

/// The REMUS 100's readout of one evaluation of its loop: the actuator commands asked for
/// and taken, and 1 where one was clipped at its limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RemusReadout {
    /// The commands asked for `(delta_r, delta_s, n)` (rad, rad, rpm).
    pub asked: [f64; 3],
    /// The commands taken, within the limits.
    pub applied: [f64; 3],
    /// Whether one was clipped, or an actuator is beyond its limit.
    pub saturated: bool,
}

impl RemusReadout {
    /// Its length in a trace.
    pub const LEN: usize = 7;

    /// The readout of the controller's output `out`, the commands `applied` and the
    /// actuators `a` of the state (beyond a limit only at a state no run reaches, since the
    /// commands are clipped there), on `plant`.
    fn of(plant: &RemusPlant, out: &Control<f64>, applied: &[f64; 3], a: &[f64]) -> Self {
        let limits = [plant.fin_limit(), plant.fin_limit(), plant.params.propeller.max_rpm];
        RemusReadout {
            asked: out.command,
            applied: *applied,
            saturated: out.command != *applied || a.iter().zip(limits).any(|(x, l)| x.abs() > l),
        }
    }

    /// Reads it from a trace's row.
    pub fn read(r: &[f64]) -> Self {
        RemusReadout {
            asked: [r[0], r[1], r[2]],
            applied: [r[3], r[4], r[5]],
            saturated: r[6] > 0.0,
        }
    }

    fn write(&self, r: &mut [f64]) {
        r[..3].copy_from_slice(&self.asked);
        r[3..6].copy_from_slice(&self.applied);
        r[6] = if self.saturated { 1.0 } else { 0.0 };
    }
}

impl ClosedLoop for RemusLoop {
    type Mode = RemusMode;
    type Behavior = RemusBehavior;

    fn state_names(&self) -> Vec<String> {
        let mut names: Vec<String> = POSE.iter().chain(&VEL).chain(&ACTUATORS).map(|s| s.to_string()).collect();
        for c in COORDINATES {
            names.push(format!("{c}_c"));
            names.push(format!("{c}_c_dot"));
        }
        names.extend(COORDINATES[..6].iter().map(|c| format!("xi_{c}")));
        names.extend(["r", "q", "u"].iter().map(|c| format!("e_{c}")));
        names
    }

    fn behavior_of(&self, mode: &RemusMode) -> RemusBehavior {
        mode.behavior
    }

    fn field<T: Real>(&self, mode: &RemusMode, _t: f64, z: &[T], dz: &mut [T]) {
        self.field_control(mode, z, dz);
    }

    /// The actuator commands asked for and taken, and whether one was clipped.
    fn readout_names(&self) -> Vec<String> {
        let mut names: Vec<String> = ACTUATORS.iter().map(|a| format!("{a}_cmd")).collect();
        names.extend(ACTUATORS.iter().map(|a| format!("{a}_applied")));
        names.push("saturated".into());
        names
    }

    fn field_and_readout(&self, mode: &RemusMode, _t: f64, z: &[f64], dz: &mut [f64], readout: &mut [f64]) {
        let (out, applied) = self.field_control(mode, z, dz);
        RemusReadout::of(&self.plant, &out, &applied, &z[ACT..ACT + 3]).write(readout);
    }

    fn readout(&self, mode: &RemusMode, _t: f64, z: &[f64]) -> Vec<f64> {
        let (out, applied) = self.control(mode, z);
        let mut r = vec![0.0; RemusReadout::LEN];
        RemusReadout::of(&self.plant, &out, &applied, &z[ACT..ACT + 3]).write(&mut r);
        r
    }

    fn outside_assumptions_in(&self, readout: &[f64]) -> Option<String> {
        RemusReadout::read(readout)
            .saturated
            .then(|| "actuator saturation (a fin or the propeller commanded past its limit)".to_string())
    }

    /// Theorem 2's reset: heading, depth and `zeta` filters start at the state moving at
    /// its kinematic rate, the others at the state at rest, `xi = 0`; the integral errors
    /// are kept.
    fn reset(&self, _mode: &RemusMode, _t: f64, z: &mut [f64]) {
        let starts = Self::filter_starts(z);
        for (k, filter) in self.controller.filters.0.iter().enumerate() {
            let (v, r) = filter.reset_state(starts[k].0, starts[k].1);
            z[FILT + 2 * k] = v;
            z[FILT + 2 * k + 1] = r;
        }
        z[XI..XI + 6].fill(0.0);
    }

    fn reset_outside_assumptions(&self, _mode: &RemusMode, _t: f64, z: &[f64]) -> Option<String> {
        let starts = Self::filter_starts(z);
        self.controller
            .filters
            .0
            .iter()
            .zip(starts)
            .zip(COORDINATES)
            .find_map(|((f, (value, rate)), name)| f.reset_clamped(name, value, rate))
    }

    fn lyapunov<T: Real>(&self, behavior: RemusBehavior, z: &[T]) -> T {
        self.controller.lyapunov(behavior.index(), &z[..ACT + 3], &ctl(z))
    }

    fn decrease<T: Real>(&self, behavior: RemusBehavior, z: &[T]) -> T {
        self.controller.decrease(behavior.index(), &z[..ACT + 3], &ctl(z))
    }

    fn output_names(&self) -> Vec<String> {
        let mut names = self.readout_names();
        names.extend(["psi_ref", "z_ref", "u_ref", "delta_r_deg", "delta_s_deg", "n_pct"].map(String::from));
        names
    }

    /// The readout, the references, the fins in degrees and the propeller in percent of
    /// its largest revolutions.
    fn outputs(&self, mode: &RemusMode, _t: f64, z: &[f64]) -> Vec<f64> {
        let (out, applied) = self.control(mode, z);
        let mut v = vec![0.0; RemusReadout::LEN];
        RemusReadout::of(&self.plant, &out, &applied, &z[ACT..ACT + 3]).write(&mut v);
        v.extend(self.reference(mode, [z[0], z[1]], [z[6], z[7]], z[FILT]));
        v.extend([
            z[ACT].to_degrees(),
            z[ACT + 1].to_degrees(),
            100.0 * z[ACT + 2] / self.plant.params.propeller.max_rpm,
        ]);
        v
    }

    fn perturbation_scale(&self) -> Vec<f64> {
        let mut s = vec![0.0; DIM];
        s[..6].copy_from_slice(&[0.5, 0.5, 0.2, 0.02, 0.02, 0.05]);
        s[6..12].copy_from_slice(&[0.05, 0.02, 0.02, 0.01, 0.01, 0.01]);
        s[ACT..ACT + 3].copy_from_slice(&[0.01, 0.01, 20.0]);
        let command = [0.05, 0.2, 0.02, 0.01, 0.01, 0.05, 0.01, 0.01, 20.0];
        for (k, c) in command.iter().enumerate() {
            s[FILT + 2 * k] = *c;
            s[FILT + 2 * k + 1] = 0.1 * c;
        }
        s[XI..XI + 6].copy_from_slice(&[0.01, 0.05, 0.005, 0.005, 0.005, 0.01]);
        s[EI..EI + 3].fill(0.005);
        s
    }

    fn departures(&self) -> Vec<String> {
        let mut d = Vec::new();
        if self.current.is_some() {
            d.push("ocean current".to_string());
        }
        if unlimited(&self.plant) != self.controller.model {
            d.push("model error (plant parameters differ from the controller's model)".to_string());
        }
        d
    }
}

impl Structured for RemusLoop {
    fn structure(&self, behavior: RemusBehavior) -> ErrorStructure {
        crate::derivations::remus100::structure(&self.controller.gains[behavior.index()].map(|x| crate::proof::constant::read(*x)))
    }

    fn coefficients(&self, behavior: RemusBehavior) -> Coefficients {
        self.envelope.coefficients(&self.structure(behavior))
    }

    fn errors<T: Real>(&self, _behavior: RemusBehavior, z: &[T]) -> Vec<T> {
        let (nub, za) = super::controller::errors(&z[..ACT + 3], &ctl(z));
        let mut v = nub.to_vec();
        v.extend(za);
        v.extend((0..3).map(|k| z[EI + k]));
        v
    }

    fn sigma<T: Real>(&self, _behavior: RemusBehavior, z: &[T]) -> Vec<T> {
        let c = couplings(&self.controller.model, &z[..ACT + 3]);
        let mut s = vec![c.u, c.pitch, c.heading];
        s.extend(c.effect.iter().flatten().copied());
        s
    }

    /// Without current and with the controller's own plant the loop is its nominal form
    /// but for the actuator limits, which the readout's saturation flag shows.
    fn nominal_but_for_readout(&self) -> bool {
        self.current.is_none() && unlimited(&self.plant) == self.controller.model
    }

    /// The same loop with actuators that take any command.
    fn without_actuator_limits(&self) -> Option<Self> {
        Some(RemusLoop {
            plant: unlimited(&self.plant),
            ..self.clone()
        })
    }

    fn nominal(&self) -> Self {
        RemusLoop {
            plant: self.controller.model.clone(),
            current: None,
            ..self.clone()
        }
    }

    /// The model error: the plant's drag coefficient at the factor `f` of the model's
    /// (none is stated for this vehicle: the model itself, a budget of 0). The current has
    /// no budget, as the BlueROV2's: it enters through the relative velocity, not linearly.
    fn departure_budgets(&self) -> Vec<DepartureBudget<Self>> {
        let base = self.nominal();
        let mut out = Vec::new();
        if unlimited(&self.plant) != self.controller.model {
            out.push(DepartureBudget::within_factor(None, "drag", |g| {
                let mut params = self.controller.model.params.clone();
                params.drag_coefficient *= g;
                RemusLoop {
                    plant: RemusPlant::new(params).expect("the drag keeps M"),
                    ..base.clone()
                }
            }));
        }
        out
    }

    /// Each departure alone on the nominal loop: the current, the plant's own parameters
    /// and the actuator limits.
    fn departure_channels(&self) -> Vec<(Channel, Self)> {
        let base = self.nominal();
        let current = self.current.map(|c| RemusLoop {
            current: Some(c),
            ..base.clone()
        });
        let model = (unlimited(&self.plant) != self.controller.model).then(|| RemusLoop {
            plant: unlimited(&self.plant),
            ..base.clone()
        });
        let limits = Some(RemusLoop {
            plant: with_limits_of(&self.controller.model, &self.plant),
            ..base.clone()
        });
        [
            (Channel::CURRENT, current),
            (Channel::MODEL_ERROR, model),
            (Channel::own("actuator saturation"), limits),
        ]
        .into_iter()
        .filter_map(|(name, l)| l.map(|l| (name, l)))
        .collect()
    }
}
