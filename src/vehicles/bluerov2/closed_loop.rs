//! The BlueROV2 Heavy's closed loop: plant, controller and planner modes as one hybrid
//! system, with the reset of Theorem 2 at every behavior start, and its structured form
//! for the certificates (proofs/bluerov2.md, R15).

use super::claims::{self, envelope};
use super::controller::{Control, CtlState, RovController};
use super::plant::{angular, kinematics, rotation, RovParams, RovPlant};
use super::propulsion::Propulsion;
use crate::kernel::structure::ErrorStructure;
use crate::planner::leg::Leg;
use crate::real::Real;
use crate::system::{Behavior, Channel, ClosedLoop, Coefficients, Structured};
use cfbs_core::system::DepartureBudget;

/// `eta` (6), `nu` (6), pose filters (6 x 2), velocity filters (6 x 2), `xi` (6), `e` (6),
/// clock, the propellers' normalized speeds (8; 0 for thrusters without a lag).
pub const DIM: usize = 57;
/// Offset of the pose filters `(eta_c_k, eta_c_k')`.
pub const POSE_FILT: usize = 12;
/// Offset of the velocity filters `(nu_c_k, nu_c_k')`.
pub const VEL_FILT: usize = 24;
/// Offset of `xi`.
pub const XI: usize = 36;
/// Offset of the integral errors.
pub const EI: usize = 42;
/// The behavior's clock (time since it started), for the tracking reference.
pub const CLOCK: usize = 48;
/// Offset of the propellers' normalized speeds `s_1 .. s_8` (R17).
pub const SPEED: usize = 49;

/// Pose coordinate names.
pub const POSE: [&str; 6] = ["x", "y", "z", "phi", "theta", "psi"];
/// Body velocity names.
pub const VEL: [&str; 6] = ["u", "v", "w", "p", "q", "r"];

/// The two behaviors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RovBehavior {
    /// Hold a pose.
    Station,
    /// Follow a straight 3-D leg at a speed.
    Track,
}

impl Behavior for RovBehavior {
    const ALL: &'static [Self] = &[RovBehavior::Station, RovBehavior::Track];

    fn name(self) -> &'static str {
        match self {
            RovBehavior::Station => "station",
            RovBehavior::Track => "track",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// A behavior with its commands.
#[derive(Clone, Debug, PartialEq)]
pub enum RovMode {
    /// Station keeping at `pose` (m, rad).
    Station {
        /// `[x, y, z, phi, theta, psi]`.
        pose: [f64; 6],
    },
    /// Trajectory tracking: the reference moves along the leg (m), heading `heading`.
    Track {
        /// The leg.
        leg: Leg<3>,
        /// Heading held along it (rad).
        heading: f64,
    },
}

/// The loop: plant, controller, the environment and what the scenario states of it.
#[derive(Clone, Debug, PartialEq)]
pub struct RovLoop {
    /// The vehicle.
    pub plant: RovPlant,
    /// The controller.
    pub controller: RovController,
    /// Constant NED current (m/s), if any.
    pub current: Option<[f64; 3]>,
    /// The stated model error: the plant's drag within this factor of the model's either way.
    pub model_error: Option<f64>,
}

fn ctl<T: Real>(z: &[T]) -> CtlState<T> {
    CtlState {
        eta_c: std::array::from_fn(|k| z[POSE_FILT + 2 * k]),
        eta_c_rate: std::array::from_fn(|k| z[POSE_FILT + 2 * k + 1]),
        nu_c: std::array::from_fn(|k| z[VEL_FILT + 2 * k]),
        nu_c_rate: std::array::from_fn(|k| z[VEL_FILT + 2 * k + 1]),
        xi: std::array::from_fn(|k| z[XI + k]),
        e: std::array::from_fn(|k| z[EI + k]),
    }
}

/// `angle + 2 pi k` nearest to `near`.
fn unwrap_near(angle: f64, near: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    angle + tau * ((near - angle) / tau).round()
}

impl RovLoop {
    /// The pose reference the pose filters follow in `mode`, with the filtered heading
    /// `psi_c` (the reference heading is unwrapped to it) and the behavior's clock.
    pub fn reference(mode: &RovMode, psi_c: f64, clock: f64) -> [f64; 6] {
        match mode {
            RovMode::Station { pose } => [pose[0], pose[1], pose[2], pose[3], pose[4], unwrap_near(pose[5], psi_c)],
            RovMode::Track { leg, heading } => {
                let p = leg.at(clock);
                [p[0], p[1], p[2], 0.0, 0.0, unwrap_near(*heading, psi_c)]
            }
        }
    }

    /// Writes `z'` at `z` into `dz` (the field, [`ClosedLoop::field`]) and gives the
    /// controller's output and the thrusts applied there.
    fn field_control<T: Real>(&self, mode: &RovMode, z: &[T], dz: &mut [T]) -> (Control<T>, nalgebra::SVector<T, 8>) {
        let (out, applied) = self.control(mode, z);
        self.plant_field(z, &out.thrust, &applied, dz);
        let reference = Self::reference(mode, z[POSE_FILT + 10].value(), z[CLOCK].value());
        let f = &self.controller.filters;
        for k in 0..6 {
            let (a, b) = f.pose[k].derivative(z[POSE_FILT + 2 * k], z[POSE_FILT + 2 * k + 1], T::c(reference[k]));
            dz[POSE_FILT + 2 * k] = a;
            dz[POSE_FILT + 2 * k + 1] = b;
            let (a, b) = f.velocity[k].derivative(z[VEL_FILT + 2 * k], z[VEL_FILT + 2 * k + 1], out.alpha[k]);
            dz[VEL_FILT + 2 * k] = a;
            dz[VEL_FILT + 2 * k + 1] = b;
            dz[XI + k] = out.xi_rate[k];
            dz[EI + k] = out.e_rate[k];
        }
        dz[CLOCK] = T::one();
        (out, applied)
    }

    /// Writes the plant's rows of `z'` at `z` (the vehicle's and the propellers') with the
    /// thrusts `asked` of the thrusters, `applied` by them, and this loop's current.
    fn plant_field<T: Real>(&self, z: &[T], asked: &nalgebra::SVector<T, 8>, applied: &nalgebra::SVector<T, 8>, dz: &mut [T]) {
        self.plant
            .derivative(&z[..6], &z[6..12], applied, self.current.unwrap_or([0.0; 3]), &mut dz[..12]);
        self.plant.speed_rates(asked, &z[SPEED..SPEED + 8], &mut dz[SPEED..SPEED + 8]);
    }

    /// The control law at `z` in `mode`, the thrusts asked for and the thrusts applied.
    pub fn control<T: Real>(&self, mode: &RovMode, z: &[T]) -> (Control<T>, nalgebra::SVector<T, 8>) {
        let b = self.behavior_of(mode).index();
        let out = self.controller.control(b, &z[..6], &z[6..12], &ctl(z));
        let applied = self.plant.delivered(&out.thrust, &z[SPEED..SPEED + 8]);
        (out, applied)
    }

    /// Starts each propeller at the speed that delivers the thrust asked of it at `z` in
    /// `mode` (a vehicle that was already holding its pose; nothing for thrusters without
    /// a lag).
    pub fn settle_propellers(&self, mode: &RovMode, z: &mut [f64]) {
        let (out, _) = self.control(mode, z);
        for k in 0..8 {
            z[SPEED + k] = self.plant.params.propulsion.settled_speed(out.thrust[k]);
        }
    }
}

/// The BlueROV2's readout ([`ClosedLoop::readout_names`]) of one evaluation of its loop, as
/// the trace records it: the thrusts delivered and asked for, 1 where they differ (a limit
/// or the propellers' lag, else 0), and 1 where a thrust asked for is beyond the limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RovReadout {
    /// Thrusts the thrusters delivered (N).
    pub applied: [f64; 8],
    /// Thrusts the allocation asked for (N).
    pub asked: [f64; 8],
    /// Whether a delivered thrust differs from the one asked for.
    pub saturated: bool,
    /// Whether a thrust asked for is beyond the thruster's limits.
    pub limited: bool,
}

impl RovReadout {
    /// Its length in a trace.
    pub const LEN: usize = 18;

    /// The readout of the controller's output `out` and the thrusts it led to, on `plant`.
    fn of(plant: &RovPlant, out: &Control<f64>, applied: &nalgebra::SVector<f64, 8>) -> Self {
        RovReadout {
            applied: std::array::from_fn(|k| applied[k]),
            asked: std::array::from_fn(|k| out.thrust[k]),
            saturated: (out.thrust - applied).amax() > 0.0,
            limited: out.thrust.iter().any(|&f| plant.params.propulsion.beyond_limits(f)),
        }
    }

    /// Reads it from a trace's row (`r` of length [`RovReadout::LEN`]).
    pub fn read(r: &[f64]) -> Self {
        RovReadout {
            applied: std::array::from_fn(|k| r[k]),
            asked: std::array::from_fn(|k| r[8 + k]),
            saturated: r[16] > 0.0,
            limited: r[17] > 0.0,
        }
    }

    /// Writes it into a trace's row.
    fn write(&self, r: &mut [f64]) {
        r[..8].copy_from_slice(&self.applied);
        r[8..16].copy_from_slice(&self.asked);
        r[16] = if self.saturated { 1.0 } else { 0.0 };
        r[17] = if self.limited { 1.0 } else { 0.0 };
    }
}

impl ClosedLoop for RovLoop {
    type Mode = RovMode;
    type Behavior = RovBehavior;

    fn state_names(&self) -> Vec<String> {
        let mut names: Vec<String> = POSE.iter().chain(&VEL).map(|s| s.to_string()).collect();
        for p in POSE {
            names.push(format!("{p}_c"));
            names.push(format!("{p}_c_dot"));
        }
        for v in VEL {
            names.push(format!("{v}_c"));
            names.push(format!("{v}_c_dot"));
        }
        names.extend(POSE.iter().map(|p| format!("xi_{p}")));
        names.extend(VEL.iter().map(|v| format!("e_{v}")));
        names.push("clock".into());
        names.extend((1..=8).map(|k| format!("s{k}")));
        names
    }

    fn behavior_of(&self, mode: &RovMode) -> RovBehavior {
        match mode {
            RovMode::Station { .. } => RovBehavior::Station,
            RovMode::Track { .. } => RovBehavior::Track,
        }
    }

    fn field<T: Real>(&self, mode: &RovMode, _t: f64, z: &[T], dz: &mut [T]) {
        self.field_control(mode, z, dz);
    }

    /// The thrusts delivered and asked for (N), whether they differ and whether one asked
    /// for is beyond the limits ([`RovLoop::control`]), from the evaluation of the field.
    fn readout_names(&self) -> Vec<String> {
        let mut names: Vec<String> = (1..=8).map(|k| format!("T{k}")).collect();
        names.extend((1..=8).map(|k| format!("T{k}_cmd")));
        names.push("saturated".into());
        names.push("limited".into());
        names
    }

    fn field_and_readout(&self, mode: &RovMode, _t: f64, z: &[f64], dz: &mut [f64], readout: &mut [f64]) {
        let (out, applied) = self.field_control(mode, z, dz);
        RovReadout::of(&self.plant, &out, &applied).write(readout);
    }

    /// (the controller alone: the plant's rows are not needed for it)
    fn readout(&self, mode: &RovMode, _t: f64, z: &[f64]) -> Vec<f64> {
        let (out, applied) = self.control(mode, z);
        let mut readout = vec![0.0; RovReadout::LEN];
        RovReadout::of(&self.plant, &out, &applied).write(&mut readout);
        readout
    }

    fn outside_assumptions_in(&self, readout: &[f64]) -> Option<String> {
        let r = RovReadout::read(readout);
        r.saturated.then(|| {
            if r.limited || !self.plant.params.propulsion.is_dynamic() {
                "thruster saturation".to_string()
            } else {
                "thruster lag (the thrust delivered is not yet the thrust asked for)".to_string()
            }
        })
    }

    /// Theorem 2's reset: each pose filter starts at the pose moving at `J nu` (the
    /// kinematics), each velocity filter at the velocity at rest, `xi = 0`, the clock at 0;
    /// the integral errors are kept.
    fn reset(&self, _mode: &RovMode, _t: f64, z: &mut [f64]) {
        let rates = kinematics(&z[..6], &z[6..12]);
        let f = &self.controller.filters;
        for k in 0..6 {
            let (a, b) = f.pose[k].reset_state(z[k], rates[k]);
            z[POSE_FILT + 2 * k] = a;
            z[POSE_FILT + 2 * k + 1] = b;
            let (a, b) = f.velocity[k].reset_state(z[6 + k], 0.0);
            z[VEL_FILT + 2 * k] = a;
            z[VEL_FILT + 2 * k + 1] = b;
            z[XI + k] = 0.0;
        }
        z[CLOCK] = 0.0;
    }

    fn reset_outside_assumptions(&self, _mode: &RovMode, _t: f64, z: &[f64]) -> Option<String> {
        let rates = kinematics(&z[..6], &z[6..12]);
        let f = &self.controller.filters;
        (0..6).find_map(|k| {
            let checks = [(&f.pose[k], z[k], rates[k], POSE[k]), (&f.velocity[k], z[6 + k], 0.0, VEL[k])];
            checks
                .into_iter()
                .find_map(|(filter, value, rate, name)| filter.reset_clamped(name, value, rate))
        })
    }

    fn lyapunov<T: Real>(&self, behavior: RovBehavior, z: &[T]) -> T {
        self.controller.lyapunov(behavior.index(), &z[..6], &z[6..12], &ctl(z))
    }

    fn decrease<T: Real>(&self, behavior: RovBehavior, z: &[T]) -> T {
        self.controller.decrease(behavior.index(), &z[..6], &z[6..12], &ctl(z))
    }

    fn output_names(&self) -> Vec<String> {
        let mut names: Vec<String> = (1..=8).map(|k| format!("T{k}")).collect();
        names.extend((1..=8).map(|k| format!("T{k}_pct")));
        names.extend((1..=8).map(|k| format!("T{k}_cmd")));
        names.extend(POSE.iter().map(|p| format!("{p}_ref")));
        names.push("saturated".into());
        names.push("limited".into());
        names
    }

    /// The thrusts delivered, the same in percent of the limit on their side (forward or
    /// reverse), the thrusts asked for, the pose reference and the two flags.
    fn outputs(&self, mode: &RovMode, _t: f64, z: &[f64]) -> Vec<f64> {
        let (out, applied) = self.control(mode, z);
        let r = RovReadout::of(&self.plant, &out, &applied);
        let mut v: Vec<f64> = applied.iter().copied().collect();
        v.extend(applied.iter().map(|&f| self.plant.params.propulsion.percent(f)));
        v.extend(out.thrust.iter().copied());
        v.extend(Self::reference(mode, z[POSE_FILT + 10], z[CLOCK]));
        v.push(if r.saturated { 1.0 } else { 0.0 });
        v.push(if r.limited { 1.0 } else { 0.0 });
        v
    }

    fn perturbation_scale(&self) -> Vec<f64> {
        let mut s = vec![0.0; DIM];
        s[..6].copy_from_slice(&[0.3, 0.3, 0.2, 0.05, 0.05, 0.1]);
        s[6..12].copy_from_slice(&[0.05, 0.05, 0.05, 0.02, 0.02, 0.02]);
        for k in 0..6 {
            s[POSE_FILT + 2 * k] = if k < 3 { 0.2 } else { 0.05 };
            s[POSE_FILT + 2 * k + 1] = 0.02;
            s[VEL_FILT + 2 * k] = 0.03;
            s[VEL_FILT + 2 * k + 1] = 0.02;
            s[XI + k] = if k < 3 { 0.1 } else { 0.02 };
            s[EI + k] = 0.01;
        }
        s[SPEED..SPEED + 8].fill(0.05);
        s
    }

    fn departures(&self) -> Vec<String> {
        let mut d = Vec::new();
        if self.current.is_some() {
            d.push("ocean current".to_string());
        }
        if self.plant.params != self.controller.model {
            d.push("model error (plant parameters differ from the controller's model)".to_string());
        }
        if self.plant.params.propulsion.is_dynamic() {
            d.push("thruster lag (the propellers' speeds follow the input with a time constant)".to_string());
        }
        d
    }
}

impl Structured for RovLoop {
    fn structure(&self, behavior: RovBehavior) -> ErrorStructure {
        claims::structure(&self.controller.gains[behavior.index()].map(|x| crate::proof::constant::read(*x)))
    }

    fn coefficients(&self, behavior: RovBehavior) -> Coefficients {
        envelope(&self.structure(behavior))
    }

    fn errors<T: Real>(&self, _behavior: RovBehavior, z: &[T]) -> Vec<T> {
        let (nub, z2) = super::controller::errors(&z[..6], &z[6..12], &ctl(z));
        let mut v = nub.to_vec();
        v.extend(z2);
        v.extend((0..6).map(|k| z[EI + k]));
        v
    }

    fn sigma<T: Real>(&self, _behavior: RovBehavior, z: &[T]) -> Vec<T> {
        let r = rotation(z[3], z[4], z[5]);
        let t = angular(z[3], z[4]);
        let mut s: Vec<T> = r.iter().flatten().copied().collect();
        s.extend(claims::ANGULAR_COEFFICIENTS.iter().map(|&(i, j)| t[i][j]));
        s
    }

    /// Without current or a model error, and with thrusters that follow their input at
    /// once, the loop is its nominal form but for the thrust limits, which the readout's
    /// saturation flag shows. (With a lag the propellers' speeds are states the nominal
    /// loop leaves still, so its field is evaluated.)
    fn nominal_but_for_readout(&self) -> bool {
        let params = RovParams {
            propulsion: self.controller.model.propulsion,
            ..self.plant.params.clone()
        };
        self.current.is_none() && params == self.controller.model && !self.plant.params.propulsion.is_dynamic()
    }

    /// The same controller (it reads the plant's state itself): then the thrusts asked for
    /// are this loop's, and the variant's own thrusters deliver from them.
    fn shares_control(&self, variant: &Self) -> bool {
        self.controller == variant.controller
    }

    /// The controller's rows as recorded; the plant's rows (the vehicle's and the
    /// propellers') from the recorded thrusts asked for, through this loop's own
    /// thrusters, plant and current.
    fn field_after_readout(&self, _mode: &RovMode, _t: f64, z: &[f64], field: &[f64], readout: &[f64], out: &mut [f64]) {
        let asked = nalgebra::SVector::<f64, 8>::from_column_slice(&RovReadout::read(readout).asked);
        out.copy_from_slice(field);
        let applied = self.plant.delivered(&asked, &z[SPEED..SPEED + 8]);
        self.plant_field(z, &asked, &applied, out);
    }

    /// The same loop with thrusters that deliver what is asked for, at once.
    fn without_actuator_limits(&self) -> Option<Self> {
        (self.plant.params.propulsion != Propulsion::Ideal).then(|| RovLoop {
            plant: RovPlant::new(RovParams {
                propulsion: Propulsion::Ideal,
                ..self.plant.params.clone()
            }),
            ..self.clone()
        })
    }

    fn nominal(&self) -> Self {
        let mut params = self.controller.model.clone();
        params.propulsion = Propulsion::Ideal;
        RovLoop {
            plant: RovPlant::new(params),
            current: None,
            model_error: None,
            ..self.clone()
        }
    }

    /// The current has no budget: it enters through the relative velocity of quadratic drag
    /// and Coriolis, not linearly, so `|c|` along each axis would not bound it from every
    /// direction, and the stated constant current itself would be a budget that cannot be
    /// exceeded. Its disturbance is measured, like saturation's. The model error: the plant's drag at the stated factor `f` and at `1/f` times the
    /// model's (none stated: the model itself, a budget of 0). Saturation has no stated
    /// bound.
    fn departure_budgets(&self) -> Vec<DepartureBudget<Self>> {
        let base = self.nominal();
        let mut out = Vec::new();
        if self.plant.params != self.controller.model {
            out.push(DepartureBudget::within_factor(self.model_error, "drag", |g| {
                let mut params = self.controller.model.drag_scaled(g);
                params.propulsion = Propulsion::Ideal;
                RovLoop {
                    plant: RovPlant::new(params),
                    ..base.clone()
                }
            }));
        }
        out
    }

    /// Each departure alone on the nominal loop: the current, the plant's own parameters,
    /// the thrust limits, and the propellers' lag with them.
    fn departure_channels(&self) -> Vec<(Channel, Self)> {
        let base = self.nominal();
        let plant = |params: RovParams| RovLoop {
            plant: RovPlant::new(params),
            ..base.clone()
        };
        let current = self.current.map(|c| RovLoop {
            current: Some(c),
            ..base.clone()
        });
        let model = (self.plant.params != self.controller.model).then(|| {
            plant(RovParams {
                propulsion: Propulsion::Ideal,
                ..self.plant.params.clone()
            })
        });
        let thrusters = |propulsion: Propulsion| {
            plant(RovParams {
                propulsion,
                ..self.controller.model.clone()
            })
        };
        let propulsion = self.plant.params.propulsion;
        let saturation = (propulsion != Propulsion::Ideal).then(|| thrusters(propulsion.without_lag()));
        let lag = propulsion.is_dynamic().then(|| thrusters(propulsion));
        [
            (Channel::CURRENT, current),
            (Channel::MODEL_ERROR, model),
            (Channel::SATURATION, saturation),
            (Channel::own("thruster lag and limits"), lag),
        ]
        .into_iter()
        .filter_map(|(name, l)| l.map(|l| (name, l)))
        .collect()
    }
}
