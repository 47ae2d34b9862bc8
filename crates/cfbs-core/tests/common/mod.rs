//! A toy hybrid system defined outside the crate, through the public traits only, small
//! enough that every figure a check reports can be computed by hand.
//!
//! State `z = [x, f, r]`: a plant `x`, a filtered command `f` (a "command filter" state
//! that the reset sets to the behavior's target) and its rate `r` (which `V` does not
//! depend on unless `r_weight` says so; `r' = r_rate r`, 0 unless set). Behavior `b` (0 or 1) has `V_b = w_b/2 (x - f)^2` with `w = [1, 2]`, and the
//! field `x' = -k (x - f) + bias`, `f' = 0`, `r' = 0`, so that `V_b' = -w_b k (x - f)^2 =
//! -W_b` exactly when `bias = 0`.

#![allow(dead_code)]

use cfbs_core::planner::{Guard, Planner, Segment, SegmentEnd, Supervision};
use cfbs_core::real::Real;
use cfbs_core::sim::{Mission, SimConfig};
use cfbs_core::system::{Behavior, ClosedLoop, Structured};
use cfbs_kernel::rational::{from_f64, Q};
use cfbs_kernel::structure::ErrorStructure;

/// A behavior and its target.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    pub behavior: usize,
    pub target: f64,
}

/// The toy loop and its knobs for planted faults.
#[derive(Clone, Debug)]
pub struct Toy {
    /// Gain `k` of the field.
    pub k: f64,
    /// Gain the decrease `W` claims (differs from `k` in a planted fault).
    pub k_claimed: f64,
    /// Constant added to `x'` (0 for the theorem's model).
    pub bias: f64,
    /// `|x - f|` beyond which the "actuator saturates" (outside the assumptions).
    pub saturation: f64,
    /// Departures from the theorem's model the run reports.
    pub departures: Vec<String>,
    /// Whether the reset also sets the filter rate to 0 (Theorem 2's reset as specified).
    pub reset_rates: bool,
    /// The stated bound on the push `|bias|`, if the "scenario" states one.
    pub budget: Option<f64>,
    /// A second constant push, a departure with no stated bound (0 for none).
    pub drift: f64,
    /// `[on, off)`: the push `bias` acts only in this interval of time (always if `None`).
    pub pulse: Option<(f64, f64)>,
    /// Whether the toy says it is its nominal form but for its readout where it is (no push,
    /// no drift: the "saturation" is a flag, not in the field).
    pub claims_nominal: bool,
    /// `x'` gains `ramp t^3` (0 for none): a field that depends on time, for the
    /// integrator's stage times.
    pub ramp: f64,
    /// Whether the toy says its variants control as it does (the same gain `k`), so that
    /// their fields follow from its recorded rows.
    pub shares: bool,
    /// How many fields were taken from a recorded row (`Structured::field_after_readout`).
    pub after_readout: std::sync::Arc<std::sync::atomic::AtomicUsize>,
    /// `r' = r_rate r` (0: the rate stays put).
    pub r_rate: f64,
    /// `V_b` gains `r_weight/2 r^2` (0: `V` does not read `r`).
    pub r_weight: f64,
    /// The states the toy says `V` does not read (`ClosedLoop::lyapunov_ignores`).
    pub ignores: Vec<usize>,
    /// How many times its field was evaluated.
    pub evaluations: std::sync::Arc<std::sync::atomic::AtomicUsize>,
    /// With a log, the toy has a discrete part: each sample sets `r` to the number of
    /// samples so far, and the time and state each step starts from are logged.
    pub step_starts: Option<StepLog>,
}

/// The `(t, z)` a toy's discrete part was given at each step's start.
pub type StepLog = std::sync::Arc<std::sync::Mutex<Vec<(f64, Vec<f64>)>>>;

/// The toy's discrete part ([`Toy::step_starts`]).
struct Counter {
    samples: f64,
    log: StepLog,
}

impl cfbs_core::system::Sampler<Toy> for Counter {
    fn sample(&mut self, _sys: &Toy, _mode: &Mode, _t: f64, z: &mut [f64]) {
        self.samples += 1.0;
        z[2] = self.samples;
    }

    fn starts_step(&mut self, _sys: &Toy, _mode: &Mode, t: f64, z: &[f64]) {
        self.log.lock().unwrap().push((t, z.to_vec()));
    }
}

pub const WEIGHTS: [f64; 2] = [1.0, 2.0];

impl Toy {
    pub fn new(k: f64) -> Self {
        Self {
            k,
            k_claimed: k,
            bias: 0.0,
            saturation: f64::INFINITY,
            departures: Vec::new(),
            reset_rates: true,
            budget: None,
            drift: 0.0,
            pulse: None,
            claims_nominal: true,
            ramp: 0.0,
            shares: false,
            after_readout: Default::default(),
            r_rate: 0.0,
            r_weight: 0.0,
            ignores: Vec::new(),
            evaluations: Default::default(),
            step_starts: None,
        }
    }
}

/// The toy's two behaviors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToyBehavior {
    B1,
    B2,
}

impl Behavior for ToyBehavior {
    const ALL: &'static [Self] = &[ToyBehavior::B1, ToyBehavior::B2];

    fn name(self) -> &'static str {
        match self {
            ToyBehavior::B1 => "B1",
            ToyBehavior::B2 => "B2",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

impl ClosedLoop for Toy {
    type Mode = Mode;
    type Behavior = ToyBehavior;

    fn state_names(&self) -> Vec<String> {
        vec!["x".into(), "f".into(), "r".into()]
    }

    fn behavior_of(&self, mode: &Mode) -> ToyBehavior {
        ToyBehavior::ALL[mode.behavior]
    }

    fn field<T: Real>(&self, _mode: &Mode, t: f64, z: &[T], dz: &mut [T]) {
        self.evaluations.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let push = match self.pulse {
            Some((on, off)) if t < on || t >= off => 0.0,
            _ => self.bias,
        };
        dz[0] = -(z[0] - z[1]) * T::c(self.k) + T::c(push) + T::c(self.drift) + T::c(self.ramp * t.powi(3));
        dz[1] = T::zero();
        dz[2] = z[2] * T::c(self.r_rate);
    }

    fn sampler(&self) -> Option<Box<dyn cfbs_core::system::Sampler<Self>>> {
        self.step_starts.as_ref().map(|log| {
            Box::new(Counter {
                samples: 0.0,
                log: log.clone(),
            }) as Box<dyn cfbs_core::system::Sampler<Self>>
        })
    }

    fn reset(&self, mode: &Mode, _t: f64, z: &mut [f64]) {
        z[1] = mode.target;
        if self.reset_rates {
            z[2] = 0.0;
        }
    }

    fn lyapunov<T: Real>(&self, behavior: ToyBehavior, z: &[T]) -> T {
        let e = z[0] - z[1];
        e * e * T::c(0.5 * WEIGHTS[behavior.index()]) + z[2] * z[2] * T::c(0.5 * self.r_weight)
    }

    fn lyapunov_ignores(&self, _behavior: ToyBehavior) -> Vec<usize> {
        self.ignores.clone()
    }

    fn decrease<T: Real>(&self, behavior: ToyBehavior, z: &[T]) -> T {
        let e = z[0] - z[1];
        e * e * T::c(WEIGHTS[behavior.index()] * self.k_claimed)
    }

    fn outputs(&self, _mode: &Mode, _t: f64, _z: &[f64]) -> Vec<f64> {
        Vec::new()
    }

    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }

    fn readout_names(&self) -> Vec<String> {
        vec!["error".into(), "x".into()]
    }

    fn field_and_readout(&self, mode: &Mode, t: f64, z: &[f64], dz: &mut [f64], readout: &mut [f64]) {
        self.field(mode, t, z, dz);
        readout[0] = z[0] - z[1];
        readout[1] = z[0];
    }

    fn outside_assumptions_in(&self, readout: &[f64]) -> Option<String> {
        (readout[0].abs() > self.saturation).then(|| "the actuator saturates".to_string())
    }

    fn perturbation_scale(&self) -> Vec<f64> {
        vec![0.1, 0.0, 0.0]
    }

    fn departures(&self) -> Vec<String> {
        self.departures.clone()
    }
}

/// The structure the certificate is about: `nu = [x - f]`, `nu' = -k_claimed nu`,
/// `V = w/2 nu^2`. A loop whose actual gain `k` differs from `k_claimed` is not the
/// certified one.
impl Structured for Toy {
    fn structure(&self, behavior: ToyBehavior) -> ErrorStructure {
        ErrorStructure {
            names: vec!["nu".into()],
            p: vec![from_f64(WEIGHTS[behavior.index()])],
            k: vec![from_f64(self.k_claimed)],
            constant: vec![vec![Q::from_integer(0.into())]],
            // a coefficient that does not enter (S = 0), for envelope tests
            sigma: vec![("x".into(), vec![vec![Q::from_integer(0.into())]])],
        }
    }

    fn errors<T: Real>(&self, _behavior: ToyBehavior, z: &[T]) -> Vec<T> {
        vec![z[0] - z[1]]
    }

    fn sigma<T: Real>(&self, _behavior: ToyBehavior, z: &[T]) -> Vec<T> {
        vec![z[0]]
    }

    fn nominal_but_for_readout(&self) -> bool {
        self.claims_nominal && self.bias == 0.0 && self.drift == 0.0 && self.ramp == 0.0
    }

    fn shares_control(&self, variant: &Self) -> bool {
        self.shares && variant.k == self.k
    }

    /// The control `-k (x - f)` from the recorded error, the pushes its own.
    fn field_after_readout(&self, _mode: &Mode, t: f64, _z: &[f64], _field: &[f64], readout: &[f64], out: &mut [f64]) {
        self.after_readout.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let push = match self.pulse {
            Some((on, off)) if t < on || t >= off => 0.0,
            _ => self.bias,
        };
        out[0] = -readout[0] * self.k + push + self.drift + self.ramp * t.powi(3);
        out[1] = 0.0;
        out[2] = 0.0;
    }

    fn nominal(&self) -> Self {
        Toy {
            bias: 0.0,
            drift: 0.0,
            ramp: 0.0,
            saturation: f64::INFINITY,
            departures: Vec::new(),
            ..self.clone()
        }
    }

    fn departure_budgets(&self) -> Vec<cfbs_core::system::DepartureBudget<Self>> {
        let at = |bias: f64| Toy { bias, ..self.nominal() };
        self.budget
            .map(|b| cfbs_core::system::DepartureBudget {
                channel: cfbs_core::system::Channel::own("push"),
                how: format!("|push| <= {b}"),
                groups: vec![vec![at(b), at(-b)]],
            })
            .into_iter()
            .collect()
    }

    fn departure_channels(&self) -> Vec<(cfbs_core::system::Channel, Self)> {
        let mut out = vec![(
            cfbs_core::system::Channel::own("push"),
            Toy {
                bias: self.bias,
                ..self.nominal()
            },
        )];
        if self.drift != 0.0 {
            out.push((
                cfbs_core::system::Channel::own("drift"),
                Toy {
                    drift: self.drift,
                    ..self.nominal()
                },
            ));
        }
        out
    }
}

/// The dissipation certificate of behavior `b` of a toy with gain `k` at rate `alpha`:
/// `V~ = w nu^2` along `nu' = -k nu + d` has `V~' <= -2 alpha V~ + gamma d^2` iff
/// `gamma >= w / (2 (k - alpha))`; the envelope is `|x| <= 10`.
pub fn toy_certificate(b: usize, k: f64, alpha: f64) -> cfbs_core::checks::robust::RobustCertificate {
    cfbs_core::checks::robust::RobustCertificate {
        alpha,
        gamma: WEIGHTS[b] / (2.0 * (k - alpha)),
        gamma_integral: WEIGHTS[b] / (2.0 * (k - alpha)),
        p: vec![vec![WEIGHTS[b]]],
        boxes: vec![(0.0, 10.0)],
        names: vec!["nu".into()],
        sigma_names: vec!["x".into()],
        envelope_statement: "test".into(),
        decay: None,
    }
}

/// A sequence mission of `(behavior, target, duration)` segments from `x0`.
pub fn mission(sys: Toy, segments: &[(usize, f64, f64)], x0: f64, dwell: f64) -> Mission<Toy> {
    let t_end = segments.iter().map(|s| s.2.max(dwell)).sum::<f64>();
    Mission {
        system: sys,
        planner: Planner {
            segments: segments
                .iter()
                .map(|&(behavior, target, d)| Segment {
                    mode: Mode { behavior, target },
                    end: SegmentEnd::Duration(d),
                })
                .collect(),
            min_dwell: dwell,
            hysteresis: 0.0,
            reset_on_switch: true,
            supervision: Supervision::Sequence,
        },
        initial: vec![x0, 0.0, 0.0],
        config: SimConfig {
            dt: 0.01,
            t_end,
            max_switches: 1000,
        },
        required_dwell: dwell,
        zeno_window: 10.0,
    }
}

/// A guard on `x` crossing `level` (rising or falling).
pub fn crossing(level: f64, rising: bool) -> SegmentEnd {
    SegmentEnd::Guard(Guard::Threshold {
        state: 0,
        state_name: "x".into(),
        threshold: cfbs_core::planner::signal::Signal::Constant { value: level },
        rising,
    })
}
