//! The AUV closed loop (ch. 3-4): plant, shared inner loops, behaviors B1/B2/B3, the
//! Theorem-4 reset, and the environment options (current, measurement noise, model error).
//!
//! State layout (49 entries):
//! `0-11` plant `n e d phi theta psi u v w p q r`; `12-33` filters (position, rate) for
//! `n_c e_c d_c phi_c theta_c psi_c u_c w_c p_c q_c r_c`; `34-39` `xi_n xi_e xi_d xi_phi
//! xi_theta xi_psi`; `40-44` integral errors `e_u e_w e_p e_q e_r`; `45` the segment clock
//! (time since the behavior started; the planner's commands are functions of it); `46-48`
//! the Gauss-Markov current (NED, m/s). With navigation in the loop, the navigation block
//! ([`crate::navigation::columns`]) follows from 49 on.

use crate::kernel::structure::ErrorStructure;
use crate::navigation::columns as nav;
use crate::navigation::truth::Truth;
use crate::navigation::{Navigated, NavigationConfig, Navigator};
use crate::planner::leg::Leg;
use crate::planner::signal::Signal;
use crate::real::Real;
use crate::seeded::gaussian;
use crate::system::{Channel, ClosedLoop};
use crate::vehicles::auv::attitude::{Rotation, Tilt};
use crate::vehicles::auv::controller::{AuvBehavior, AuvControl, AuvController, AuvCtlState, OuterLoop};
use crate::vehicles::auv::plant::{AuvPlant, AuvState};
use crate::vehicles::auv::scene::AuvScene;
use crate::vehicles::auv::surface::{parallel_attitude, Surface};
use nalgebra::{UnitQuaternion, Vector3, Vector5};

/// Number of states without navigation in the loop (with it, [`nav::LEN`] more).
pub const DIM: usize = 49;
const FILT: usize = 12;
const XI: usize = 34;
const EI: usize = 40;
const CLOCK: usize = 45;
const CUR: usize = 46;

/// Largest roll/pitch command B3 derives from a surface (rad): 60 deg.
pub const SURFACE_ATTITUDE_LIMIT: f64 = std::f64::consts::FRAC_PI_3;

/// A behavior with the planner's commands; command signals are functions of the time since
/// the behavior started.
#[derive(Clone, Debug, PartialEq)]
pub enum AuvMode {
    /// B1: follow the straight leg (NED, m; its end is the waypoint), holding roll and
    /// pitch `attitude` (rad).
    B1 {
        /// The leg.
        leg: Leg<3>,
        /// `[phi, theta]` commands (rad).
        attitude: [f64; 2],
        /// Swim backwards.
        reverse: bool,
    },
    /// B2: depth, attitude and surge speed commands.
    B2 {
        /// Depth (m).
        depth: Signal,
        /// Roll, pitch, yaw (rad).
        attitude: [Signal; 3],
        /// Surge speed (m/s).
        speed: Signal,
    },
    /// B3: follow the horizontal leg `[n, e]` at a standoff (m) from a surface (below:
    /// altitude; above: distance under a hull), parallel to it.
    B3 {
        /// The leg.
        leg: Leg<2>,
        /// The surface, the standoff and how B3 senses it.
        follow: Following,
    },
}

/// What B3 follows, how far from it, and how it knows where it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Following {
    /// The surface.
    pub surface: Surface,
    /// Distance to keep from it (m).
    pub standoff: f64,
    /// How B3 senses it.
    pub sensing: Sensing,
}

/// How B3 knows where its surface is (a segment's `sensing`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sensing {
    /// From the surface's map at the measured position.
    Map,
    /// From the range sensors alone (the altimeters under a hull, the DVL's beams over a
    /// bottom), through the navigation system: the plane through their returns.
    Ranges,
}

/// Measurement noise on what the controller sees: standard deviations, held for `period`.
#[derive(Clone, Debug, PartialEq)]
pub struct Noise {
    /// Position (m).
    pub position: f64,
    /// Attitude (rad).
    pub attitude: f64,
    /// Body velocity (m/s).
    pub velocity: f64,
    /// Body rates (rad/s).
    pub rate: f64,
    /// Sample-and-hold period (s).
    pub period: f64,
    /// Seed.
    pub seed: u64,
    /// A fixed measurement error (position, attitude, velocity, rates; 3 each) in place of
    /// the random one: the extremes a noise budget evaluates. `None` in a scenario.
    pub offset: Option<[f64; 12]>,
}

/// Radius of the noise budget in standardized errors: the 12 measurement errors, each
/// divided by its standard deviation, have a norm of at most 8 except with probability
/// `P(chi2_12 > 64)`, about 1e-8 per noise sample.
pub const NOISE_BUDGET_RADIUS: f64 = 8.0;

/// An ocean current (NED): constant plus a first-order Gauss-Markov part.
#[derive(Clone, Debug, PartialEq)]
pub struct Current {
    /// Constant part (m/s).
    pub constant: [f64; 3],
    /// Gauss-Markov correlation time (s); `None` for no random part.
    pub tau: Option<f64>,
    /// Gauss-Markov standard deviation (m/s).
    pub sigma: f64,
    /// Driving-noise hold period (s).
    pub period: f64,
    /// Seed.
    pub seed: u64,
    /// The driving noise of the run's hold periods, drawn once ([`Current::white`]).
    pub drawn: DrawnNoise,
}

/// Standard normal triples drawn up front for one seed, one per hold period from period
/// 0: a cache of [`gaussian`]'s values, so every loop holding it is equal whatever it holds,
/// and a current whose seed is not the one drawn for ignores it.
#[derive(Clone, Default)]
pub struct DrawnNoise {
    seed: u64,
    draws: std::sync::Arc<[[f64; 3]]>,
    /// `(tau, sigma, period)` when drawn and the driving gain of [`Current::gain`] at them.
    gain: Option<([f64; 3], f64)>,
}

impl PartialEq for DrawnNoise {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for DrawnNoise {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "DrawnNoise({} periods of seed {})", self.draws.len(), self.seed)
    }
}

impl Current {
    /// Most hold periods drawn up front (24 MB); later periods are drawn when asked.
    pub const MAX_DRAWN: usize = 1 << 20;

    /// The driving noise drawn for the hold periods that begin before `horizon` (s).
    pub fn drawn_to(self, horizon: f64) -> Self {
        let periods = (horizon / self.period).ceil().clamp(0.0, Self::MAX_DRAWN as f64) as usize;
        let draws: Vec<[f64; 3]> = (0..periods).map(|k| Self::draw(self.seed, k as i64)).collect();
        let gain = self
            .tau
            .map(|tau| ([tau, self.sigma, self.period], Self::gain_of(tau, self.sigma, self.period)));
        Current {
            drawn: DrawnNoise {
                seed: self.seed,
                draws: draws.into(),
                gain,
            },
            ..self
        }
    }

    /// The white noise's gain in the Gauss-Markov part's derivative,
    /// `sigma sqrt(2 / tau) / sqrt(period)` (a held standard normal per period, so that
    /// the part's variance is `sigma^2`): formed when the noise was drawn, unless the
    /// parameters changed since.
    pub fn gain(&self, tau: f64) -> f64 {
        match self.drawn.gain {
            Some(([t, s, p], g)) if t == tau && s == self.sigma && p == self.period => g,
            _ => Self::gain_of(tau, self.sigma, self.period),
        }
    }

    fn gain_of(tau: f64, sigma: f64, period: f64) -> f64 {
        sigma * (2.0 / tau).sqrt() / period.sqrt()
    }

    /// The driving noise of hold period `k`: a standard normal per axis, seeded by
    /// `(seed, k)` alone.
    pub fn white(&self, k: i64) -> [f64; 3] {
        usize::try_from(k)
            .ok()
            .filter(|_| self.drawn.seed == self.seed)
            .and_then(|i| self.drawn.draws.get(i))
            .copied()
            .unwrap_or_else(|| Self::draw(self.seed, k))
    }

    fn draw(seed: u64, k: i64) -> [f64; 3] {
        std::array::from_fn(|i| gaussian(seed, k, 100 + i as u64))
    }
}

/// Navigation in the loop: the navigation system, what its range sensors see, and what the
/// controller reads (the navigation block is there whatever it reads).
#[derive(Clone, Debug, PartialEq)]
pub struct AuvNavigation {
    /// The sensors, the filter's settings and the checks'.
    pub config: NavigationConfig,
    /// The surfaces the DVL and the LBL paths meet.
    pub scene: AuvScene,
    /// The IMU's sample period: the integration step (s).
    pub imu_period: f64,
    /// What the controller reads.
    pub reads: Reads,
}

/// What the AUV's controller reads with navigation in the loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reads {
    /// The filter's estimate: the truth plus the error the navigation block holds (the
    /// loop).
    Estimate,
    /// The truth (the nominal loop the robust checks compare with).
    Truth,
    /// The truth plus `k` of the filter's stated standard deviations of one quantity
    /// ([`nav::QUANTITIES`]), held in the navigation block: an extreme of the navigation
    /// error's budget ([`crate::system::Structured::departure_budgets`]).
    SigmaOffset {
        /// Which quantity.
        quantity: usize,
        /// How many standard deviations.
        k: f64,
    },
}

/// The AUV closed loop.
#[derive(Clone, Debug, PartialEq)]
pub struct AuvLoop {
    /// The vehicle.
    pub plant: AuvPlant,
    /// The controller.
    pub controller: AuvController,
    /// Current, if any.
    pub current: Option<Current>,
    /// Noise, if any.
    pub noise: Option<Noise>,
    /// Integral-error equilibria `e*` for V's shifted coordinates (0 with a perfect model).
    pub e_star: [f64; 5],
    /// The stated model error: the plant's drag and buoyancy are this factor times the
    /// controller's model's (`[environment] model_error`), if any.
    pub model_error: Option<f64>,
    /// Navigation in the loop, if any.
    pub navigation: Option<AuvNavigation>,
}

fn ctl_state<T: Real>(z: &[T]) -> AuvCtlState<T> {
    // one length check for the whole block, then fixed offsets
    let c: &[T; EI + 5 - FILT] = z[FILT..EI + 5].try_into().expect("the state holds the controller's block");
    let f = |k: usize| (c[2 * k], c[2 * k + 1]);
    let (xi, ei) = (XI - FILT, EI - FILT);
    AuvCtlState {
        pos: [f(0), f(1), f(2)],
        att: [f(3), f(4), f(5)],
        vel: [f(6), f(7)],
        rate: [f(8), f(9), f(10)],
        xi_ned: [c[xi], c[xi + 1], c[xi + 2]],
        xi_att: [c[xi + 3], c[xi + 4], c[xi + 5]],
        e: [c[ei], c[ei + 1], c[ei + 2], c[ei + 3], c[ei + 4]],
    }
}

fn write_ctl<T: Real>(d: &AuvCtlState<T>, dz: &mut [T]) {
    let filters = [
        d.pos[0], d.pos[1], d.pos[2], d.att[0], d.att[1], d.att[2], d.vel[0], d.vel[1], d.rate[0], d.rate[1], d.rate[2],
    ];
    for (k, (a, b)) in filters.into_iter().enumerate() {
        dz[FILT + 2 * k] = a;
        dz[FILT + 2 * k + 1] = b;
    }
    dz[XI..XI + 3].copy_from_slice(&d.xi_ned);
    dz[XI + 3..XI + 6].copy_from_slice(&d.xi_att);
    dz[EI..EI + 5].copy_from_slice(&d.e);
}

impl AuvLoop {
    /// Length of the state vector: [`DIM`], and the navigation block if there is one.
    pub fn dim(&self) -> usize {
        DIM + if self.navigation.is_some() { nav::LEN } else { 0 }
    }

    /// What the controller measures at time `t`: the plant states plus noise, or the
    /// navigation estimate (the truth plus the filter's error the navigation block holds).
    fn measured<T: Real>(&self, t: f64, z: &[T]) -> AuvState<T> {
        let mut y = AuvState::from_slice(z);
        if let Some(n) = &self.navigation {
            let groups: [&mut [T; 3]; 4] = [&mut y.p, &mut y.att, &mut y.vel, &mut y.rate];
            for (g, arr) in groups.into_iter().enumerate() {
                for (i, x) in arr.iter_mut().enumerate() {
                    let j = 3 * g + i;
                    match n.reads {
                        Reads::Estimate => *x += z[DIM + nav::ERR + j],
                        Reads::SigmaOffset { quantity, k } if quantity == j => *x += z[DIM + nav::SIGMA + j] * T::c(k),
                        _ => {}
                    }
                }
            }
        }
        if let Some(n) = &self.noise {
            let k = (t / n.period).floor() as i64;
            let sd = [n.position, n.attitude, n.velocity, n.rate];
            let groups: [&mut [T; 3]; 4] = [&mut y.p, &mut y.att, &mut y.vel, &mut y.rate];
            for (g, (arr, s)) in groups.into_iter().zip(sd).enumerate() {
                for (i, x) in arr.iter_mut().enumerate() {
                    let j = 3 * g + i;
                    *x += T::c(match &n.offset {
                        Some(o) => o[j],
                        None => s * gaussian(n.seed, k, j as u64),
                    });
                }
            }
        }
        y
    }

    /// Whether the controller reads the plant's state itself: no measurement noise and no
    /// navigation error ([`AuvLoop::measured`] is then the state).
    fn reads_truth(&self) -> bool {
        self.noise.is_none() && self.navigation.as_ref().is_none_or(|n| n.reads == Reads::Truth)
    }

    /// The surface as the range sensors see it (the navigation block's held ranges, the
    /// measured attitude): the altimeters' plane for a surface above, the DVL beams' below.
    fn patch<T: Real>(&self, above: bool, y: &AuvState<T>, z: &[T]) -> Option<crate::navigation::ranges::Patch> {
        let n = self.navigation.as_ref()?;
        let rays = crate::navigation::ranges::rays(&n.config.altimeters, &n.config.dvl, above);
        let first = DIM + nav::RANGES + if above { 0 } else { 3 };
        let ranges: Vec<f64> = (0..rays.len()).map(|k| z[first + k].value()).collect();
        let r = UnitQuaternion::from_euler_angles(y.att[0].value(), y.att[1].value(), y.att[2].value());
        crate::navigation::ranges::surface_patch(&rays, &ranges, r.to_rotation_matrix().matrix())
    }

    /// The outer-loop commands of `mode` at measured state `y` (state `z`), segment clock
    /// `tau`.
    fn outer<T: Real>(&self, mode: &AuvMode, y: &AuvState<T>, z: &[T], tau: f64) -> OuterLoop<T> {
        match mode {
            AuvMode::B1 { leg, attitude, reverse } => OuterLoop::Trajectory {
                p_c_o: leg.at(tau).map(T::c),
                att_c_o: attitude.map(T::c),
                reverse: *reverse,
                altitude: false,
            },
            AuvMode::B2 { depth, attitude, speed } => OuterLoop::Depth {
                d_c_o: T::c(depth.eval(tau)),
                att_c_o: std::array::from_fn(|i| T::c(attitude[i].eval(tau))),
                u_c_o: T::c(speed.eval(tau)),
            },
            AuvMode::B3 { leg, follow } => {
                let Following {
                    surface,
                    standoff,
                    sensing,
                } = follow;
                let [n, e] = leg.at(tau);
                let (yn, ye, yd) = (y.p[0].value(), y.p[1].value(), y.p[2].value());
                let above = surface.is_above();
                let (ground, gradient) = match sensing {
                    Sensing::Map => (surface.depth(yn, ye), surface.gradient(yn, ye)),
                    Sensing::Ranges => match self.patch(above, y, z) {
                        Some(p) => (yd + p.offset, p.gradient),
                        // no plane in sight: hold the depth, level
                        None => (if above { yd - standoff } else { yd + standoff }, [0.0; 2]),
                    },
                };
                let d_c_o = if above { ground + standoff } else { ground - standoff };
                let att = parallel_attitude(gradient, y.att[2].value(), SURFACE_ATTITUDE_LIMIT);
                OuterLoop::Trajectory {
                    p_c_o: [T::c(n), T::c(e), T::c(d_c_o)],
                    att_c_o: att.map(T::c),
                    reverse: false,
                    altitude: true,
                }
            }
        }
    }

    /// Controller output and the thrusts: requested (N) and applied after saturation (N).
    pub fn control<T: Real>(&self, mode: &AuvMode, t: f64, z: &[T]) -> (AuvControl<T>, Vector5<T>, Vector5<T>) {
        let y = self.measured(t, z);
        self.control_of(mode, &y, Rotation::new(y.att), z)
    }

    /// [`AuvLoop::control`] at measured state `y` of attitude `att`.
    fn control_of<T: Real>(&self, mode: &AuvMode, y: &AuvState<T>, att: Rotation<T>, z: &[T]) -> (AuvControl<T>, Vector5<T>, Vector5<T>) {
        let outer = self.outer(mode, y, z, z[CLOCK].value());
        let out = self.controller.control(y, &att, &ctl_state(z), &outer);
        let requested = self.controller.allocate(&out.wrench);
        let applied = self.plant.saturate(requested);
        (out, requested, applied)
    }

    /// Writes `z'` at `z` into `dz` (the field, [`ClosedLoop::field`]) and gives the
    /// controller's output and the thrusts requested and applied there.
    fn field_control<T: Real>(&self, mode: &AuvMode, t: f64, z: &[T], dz: &mut [T]) -> (AuvControl<T>, Vector5<T>, Vector5<T>) {
        let x = AuvState::from_slice(z);
        let rot = Rotation::new(x.att);
        let y = self.measured(t, z);
        // (decided by the loop, not by comparing values: a dual number compares its real
        // part only, and the derivatives may differ where the values agree)
        let att = if self.reads_truth() { rot } else { Rotation::new(y.att) };
        let (out, requested, applied) = self.control_of(mode, &y, att, z);
        self.plant_field(t, z, &x, &rot, &applied, dz);
        write_ctl(&out.d, dz);
        dz[CLOCK] = T::one();
        dz[DIM..].iter_mut().for_each(|d| *d = T::zero());
        (out, requested, applied)
    }

    /// Writes the rows of `z'` that follow from the thrusts `applied` at plant state `x`
    /// (of rotation `rot`): the plant's, under this loop's current, and the current's own.
    fn plant_field<T: Real>(&self, t: f64, z: &[T], x: &AuvState<T>, rot: &Rotation<T>, applied: &Vector5<T>, dz: &mut [T]) {
        self.plant.derivative(x, rot, applied, self.current_at(z), &mut dz[..12]);
        self.current_field(t, z, dz);
    }

    /// Writes the current's rows of `z'` into `dz`: its Gauss-Markov part's, 0 without one.
    fn current_field<T: Real>(&self, t: f64, z: &[T], dz: &mut [T]) {
        match &self.current {
            Some(
                c @ Current {
                    tau: Some(tau), period, ..
                },
            ) => {
                let w = c.white((t / period).floor() as i64);
                let gain = c.gain(*tau);
                for i in 0..3 {
                    dz[CUR + i] = -z[CUR + i] / T::c(*tau) + T::c(gain * w[i]);
                }
            }
            _ => dz[CUR..CUR + 3].iter_mut().for_each(|d| *d = T::zero()),
        }
    }

    /// The NED current at `z`.
    fn current_at<T: Real>(&self, z: &[T]) -> [T; 3] {
        match &self.current {
            None => [T::zero(); 3],
            // without a random part the current's state stays 0: the constant alone
            Some(c) if c.tau.is_none() => c.constant.map(T::c),
            Some(c) => std::array::from_fn(|i| T::c(c.constant[i]) + z[CUR + i]),
        }
    }

    /// Altitude above the mode's surface (B3), NaN otherwise.
    pub fn standoff(mode: &AuvMode, z: &[f64]) -> f64 {
        match mode {
            AuvMode::B3 { follow, .. } => {
                let s = follow.surface.depth(z[0], z[1]);
                if follow.surface.is_above() {
                    z[2] - s
                } else {
                    s - z[2]
                }
            }
            _ => f64::NAN,
        }
    }
}

/// The AUV's readout ([`ClosedLoop::readout_names`]) of one evaluation of its loop, as the
/// trace records it: the applied thrusts, 1 where the thrust limit cut a requested thrust
/// (else 0), 1 where the yaw command fell back (else 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AuvReadout {
    /// Thrusts applied after saturation (N).
    pub applied: [f64; 5],
    /// Whether the thrust limit cut a requested thrust.
    pub saturated: bool,
    /// Whether the yaw command fell back ([`AuvControl::yaw_fallback`]).
    pub yaw_fallback: bool,
}

impl AuvReadout {
    /// Its length in a trace.
    pub const LEN: usize = 7;

    /// The readout of the controller's output `out` and the thrusts it led to.
    fn of(out: &AuvControl<f64>, requested: &Vector5<f64>, applied: &Vector5<f64>) -> Self {
        AuvReadout {
            applied: std::array::from_fn(|k| applied[k]),
            saturated: (requested - applied).amax() > 0.0,
            yaw_fallback: out.yaw_fallback,
        }
    }

    /// Reads it from a trace's row (`r` of length [`AuvReadout::LEN`]).
    pub fn read(r: &[f64]) -> Self {
        AuvReadout {
            applied: std::array::from_fn(|k| r[k]),
            saturated: r[5] > 0.0,
            yaw_fallback: r[6] > 0.0,
        }
    }

    /// Writes it into a trace's row.
    fn write(&self, r: &mut [f64]) {
        r[..5].copy_from_slice(&self.applied);
        r[5] = if self.saturated { 1.0 } else { 0.0 };
        r[6] = if self.yaw_fallback { 1.0 } else { 0.0 };
    }
}

/// A command filter the reset would start outside its magnitude range (Theorem 2/4's
/// reset then clamps the filtered command and leaves the excess in its compensated error).
struct Clamped {
    /// The filter's command, in words.
    name: &'static str,
    /// The compensated error it leaves, by the structure's coordinate name.
    coordinate: &'static str,
    /// The state the filter must start at.
    value: f64,
    /// The filter's magnitude range.
    range: (f64, f64),
}

impl AuvLoop {
    /// Every filter the reset at `(t, z)` cannot start at its state.
    fn clamped_at_reset(&self, t: f64, z: &[f64]) -> Vec<Clamped> {
        let y = self.measured(t, z);
        let f = &self.controller.filters;
        let filters: [(&crate::filter::CommandFilter, f64, &'static str, &'static str); 11] = [
            (&f.ne, y.p[0], "north", "nu_n"),
            (&f.ne, y.p[1], "east", "nu_e"),
            (&f.d, y.p[2], "depth", "nu_d"),
            (&f.att[0], y.att[0], "roll", "nu_phi"),
            (&f.att[1], y.att[1], "pitch", "nu_theta"),
            (&f.att[2], y.att[2], "yaw", "nu_psi"),
            (&f.vel[0], y.vel[0], "surge speed", "nu_u"),
            (&f.vel[1], y.vel[2], "heave speed", "nu_w"),
            (&f.rate[0], y.rate[0], "roll rate", "nu_p"),
            (&f.rate[1], y.rate[1], "pitch rate", "nu_q"),
            (&f.rate[2], y.rate[2], "yaw rate", "nu_r"),
        ];
        filters
            .into_iter()
            .filter_map(|(filter, value, name, coordinate)| {
                let range = filter.limits().magnitude?;
                (value < range.0 || value > range.1).then_some(Clamped {
                    name,
                    coordinate,
                    value,
                    range,
                })
            })
            .collect()
    }
}

impl ClosedLoop for AuvLoop {
    type Mode = AuvMode;
    type Behavior = AuvBehavior;

    fn state_names(&self) -> Vec<String> {
        let mut names: Vec<String> = ["n", "e", "d", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
            .map(String::from)
            .to_vec();
        for f in ["n_c", "e_c", "d_c", "phi_c", "theta_c", "psi_c", "u_c", "w_c", "p_c", "q_c", "r_c"] {
            names.push(f.to_string());
            names.push(format!("{f}_dot"));
        }
        names.extend(
            [
                "xi_n",
                "xi_e",
                "xi_d",
                "xi_phi",
                "xi_theta",
                "xi_psi",
                "e_u",
                "e_w",
                "e_p",
                "e_q",
                "e_r",
                "clock",
                "current_n",
                "current_e",
                "current_d",
            ]
            .map(String::from),
        );
        if self.navigation.is_some() {
            names.extend(nav::names());
        }
        names
    }

    fn behavior_of(&self, mode: &AuvMode) -> AuvBehavior {
        match mode {
            AuvMode::B1 { .. } => AuvBehavior::B1,
            AuvMode::B2 { .. } => AuvBehavior::B2,
            AuvMode::B3 { .. } => AuvBehavior::B3,
        }
    }

    fn field<T: Real>(&self, mode: &AuvMode, t: f64, z: &[T], dz: &mut [T]) {
        self.field_control(mode, t, z, dz);
    }

    /// The thrusts applied (N), whether one saturated and whether the yaw command fell back
    /// ([`AuvLoop::control`]), from the evaluation of the field.
    fn readout_names(&self) -> Vec<String> {
        let mut names: Vec<String> = ["T0", "T1", "T2", "T3", "T4"].map(String::from).to_vec();
        names.extend(["saturated", "yaw_fallback"].map(String::from));
        names
    }

    fn field_and_readout(&self, mode: &AuvMode, t: f64, z: &[f64], dz: &mut [f64], readout: &mut [f64]) {
        let (out, requested, applied) = self.field_control(mode, t, z, dz);
        AuvReadout::of(&out, &requested, &applied).write(readout);
    }

    /// (the controller alone: the plant's rows are not needed for it)
    fn readout(&self, mode: &AuvMode, t: f64, z: &[f64]) -> Vec<f64> {
        let (out, requested, applied) = self.control(mode, t, z);
        let mut readout = vec![0.0; AuvReadout::LEN];
        AuvReadout::of(&out, &requested, &applied).write(&mut readout);
        readout
    }

    fn outside_assumptions_in(&self, readout: &[f64]) -> Option<String> {
        AuvReadout::read(readout).saturated.then(|| "thruster saturation".to_string())
    }

    fn sampler(&self) -> Option<Box<dyn crate::system::Sampler<Self>>> {
        let n = self.navigation.as_ref()?;
        Some(Box::new(Navigator::new(&n.config)))
    }

    fn reset(&self, _mode: &AuvMode, t: f64, z: &mut [f64]) {
        let y = self.measured(t, z);
        let f = &self.controller.filters;
        let rot = Rotation::new(y.att);
        let pd = rot.body_to_ned(y.vel);
        let ad = rot.tilt.omega_times(y.rate);
        let pos_filters = [&f.ne, &f.ne, &f.d];
        let mut set = |k: usize, (a, b): (f64, f64)| {
            z[FILT + 2 * k] = a;
            z[FILT + 2 * k + 1] = b;
        };
        for i in 0..3 {
            set(i, pos_filters[i].reset_state(y.p[i], pd[i])); // p' = R v (3.1)
            set(3 + i, f.att[i].reset_state(y.att[i], ad[i])); // Theta' = Omega w (3.2)
            set(8 + i, f.rate[i].reset_state(y.rate[i], 0.0));
        }
        set(6, f.vel[0].reset_state(y.vel[0], 0.0));
        set(7, f.vel[1].reset_state(y.vel[2], 0.0));
        z[XI..XI + 6].iter_mut().for_each(|x| *x = 0.0);
        z[CLOCK] = 0.0;
    }

    /// A command filter whose magnitude limit excludes the state it must start at: the
    /// reset clamps the filtered command, and the compensated error it should zero is left
    /// (for example a roll rate above the rate filter's 10 deg/s at a switch).
    fn reset_outside_assumptions(&self, _mode: &AuvMode, t: f64, z: &[f64]) -> Option<String> {
        self.clamped_at_reset(t, z).into_iter().next().map(|c| {
            let (lo, hi) = c.range;
            format!(
                "the {} command filter's range [{lo:.4}, {hi:.4}] does not hold the state {:.4}: the reset cannot start it there",
                c.name, c.value
            )
        })
    }

    fn reset_residual(&self, _mode: &AuvMode, t: f64, z: &[f64]) -> Vec<(String, f64)> {
        self.clamped_at_reset(t, z)
            .into_iter()
            .map(|c| (c.coordinate.to_string(), (c.value - c.value.clamp(c.range.0, c.range.1)).abs()))
            .collect()
    }

    fn lyapunov<T: Real>(&self, behavior: AuvBehavior, z: &[T]) -> T {
        self.controller
            .lyapunov(behavior, &AuvState::from_slice(z), &ctl_state(z), &self.e_star)
    }

    /// The compensated errors once, `V` of each behavior from them.
    fn lyapunov_all(&self, z: &[f64], out: &mut [f64]) {
        let s = ctl_state(z);
        let nu = self.controller.compensated(&AuvState::from_slice(z), &s);
        for (v, b) in out.iter_mut().zip(<AuvBehavior as crate::system::Behavior>::ALL) {
            *v = self.controller.lyapunov_of(*b, &nu, &s, &self.e_star);
        }
    }

    /// `V` reads the compensated errors and the integral errors: not the sway, the filters'
    /// rates, the clock or the current; B2's not the north and east errors either.
    fn lyapunov_ignores(&self, behavior: AuvBehavior) -> Vec<usize> {
        const SWAY: usize = 7; // v, the plant state's eighth entry
        let mut k = Vec::with_capacity(22);
        k.extend([SWAY, CLOCK, CUR, CUR + 1, CUR + 2]);
        k.extend((0..11).map(|f| FILT + 2 * f + 1));
        if behavior == AuvBehavior::B2 {
            k.extend([0, 1, FILT, FILT + 2, XI, XI + 1]);
        }
        k
    }

    fn decrease<T: Real>(&self, behavior: AuvBehavior, z: &[T]) -> T {
        self.controller.decrease(behavior, &AuvState::from_slice(z), &ctl_state(z))
    }

    fn output_names(&self) -> Vec<String> {
        let mut names: Vec<String> = ["T0", "T1", "T2", "T3", "T4"].map(String::from).to_vec();
        names.extend(["T0_pct", "T1_pct", "T2_pct", "T3_pct", "T4_pct"].map(String::from));
        names.extend(
            [
                "n_c_o",
                "e_c_o",
                "d_c_o",
                "phi_c_o",
                "theta_c_o",
                "psi_c_o",
                "u_c_o",
                "w_c_o",
                "p_c_o",
                "q_c_o",
                "r_c_o",
            ]
            .map(String::from),
        );
        names.extend(["standoff", "saturated", "yaw_fallback"].map(String::from));
        names
    }

    fn outputs(&self, mode: &AuvMode, t: f64, z: &[f64]) -> Vec<f64> {
        let (out, requested, applied) = self.control(mode, t, z);
        let a = &self.plant.params;
        let mut v: Vec<f64> = Vec::with_capacity(24);
        v.extend(applied.iter());
        v.extend((0..5).map(|k| 100.0 * applied[k] / a.full_thrust(k)));
        v.extend(out.raw);
        v.push(Self::standoff(mode, z));
        let r = AuvReadout::of(&out, &requested, &applied);
        v.push(if r.saturated { 1.0 } else { 0.0 });
        v.push(if r.yaw_fallback { 1.0 } else { 0.0 });
        v
    }

    fn perturbation_scale(&self) -> Vec<f64> {
        let mut s = vec![0.0; self.dim()];
        let plant = [1.0, 1.0, 0.5, 0.1, 0.1, 0.3, 0.05, 0.05, 0.05, 0.02, 0.02, 0.02];
        s[..12].copy_from_slice(&plant);
        for k in 0..11 {
            s[FILT + 2 * k] = if k < 3 {
                0.5
            } else if k < 6 {
                0.1
            } else {
                0.03
            };
            s[FILT + 2 * k + 1] = 0.02;
        }
        s[XI..XI + 3].iter_mut().for_each(|x| *x = 0.3);
        s[XI + 3..XI + 6].iter_mut().for_each(|x| *x = 0.05);
        s[EI..EI + 5].iter_mut().for_each(|x| *x = 0.01);
        s
    }

    fn departures(&self) -> Vec<String> {
        let mut d = Vec::new();
        if self.noise.is_some() {
            d.push("measurement noise".to_string());
        }
        if self.current.is_some() {
            d.push("ocean current".to_string());
        }
        if self.navigation.as_ref().is_some_and(|n| n.reads == Reads::Estimate) {
            d.push("navigation error (the controller reads the filter's estimate)".to_string());
        }
        if self.plant.params != self.controller.model {
            d.push("model error (plant parameters differ from the controller's model)".to_string());
        }
        d
    }

    fn lyapunov_note(&self) -> Option<String> {
        (self.e_star.iter().any(|e| *e != 0.0)).then(|| format!("V in shifted integral coordinates e - e*, e* = {:?}", self.e_star))
    }
}

impl crate::system::Structured for AuvLoop {
    fn structure(&self, behavior: AuvBehavior) -> ErrorStructure {
        let g = self.controller.gains[behavior as usize].map(|x| crate::proof::constant::read(*x));
        match behavior {
            AuvBehavior::B2 => crate::derivations::auv::structure::depth(&g),
            b => crate::derivations::auv::structure::trajectory(&g, b == AuvBehavior::B3),
        }
    }

    /// The AUV envelope of [`crate::derivations::auv::envelope::sixty`], as the certificates use it.
    fn coefficients(&self, behavior: AuvBehavior) -> crate::system::Coefficients {
        crate::system::Coefficients::Envelope {
            statement: crate::derivations::auv::envelope::AUV_ENVELOPE.into(),
            envelope: crate::derivations::auv::envelope::sixty(&self.structure(behavior)),
        }
    }

    /// The wider AUV envelope of [`crate::derivations::auv::envelope::seventy`] (|roll|, |pitch| up
    /// to 70 deg), for runs that leave the first.
    fn wider_coefficients(&self, behavior: AuvBehavior) -> Vec<crate::system::Coefficients> {
        vec![crate::system::Coefficients::Envelope {
            statement: crate::derivations::auv::envelope::AUV_ENVELOPE_WIDE.into(),
            envelope: crate::derivations::auv::envelope::seventy(&self.structure(behavior)),
        }]
    }

    fn errors<T: Real>(&self, behavior: AuvBehavior, z: &[T]) -> Vec<T> {
        let mut v = Vec::with_capacity(16);
        self.errors_into(behavior, z, &mut v);
        v
    }

    fn errors_into<T: Real>(&self, behavior: AuvBehavior, z: &[T], v: &mut Vec<T>) {
        let (nu_ned, nu_att, nu_k) = self.controller.compensated(&AuvState::from_slice(z), &ctl_state(z));
        v.clear();
        if behavior == AuvBehavior::B2 {
            v.push(nu_ned[2]);
        } else {
            v.extend(nu_ned);
        }
        v.extend(nu_att);
        v.extend(nu_k);
        v.extend((0..5).map(|k| z[EI + k] - T::c(self.e_star[k])));
    }

    fn sigma<T: Real>(&self, behavior: AuvBehavior, z: &[T]) -> Vec<T> {
        let mut s = Vec::with_capacity(17);
        sigma_into(behavior, z, &mut s);
        s
    }

    fn sigma_into(&self, behavior: AuvBehavior, z: &[f64], s: &mut Vec<f64>) {
        sigma_into(behavior, z, s);
    }

    /// Without current, noise, the navigation estimate or a model error the loop is its
    /// nominal form but for the thrust limit, which the readout's saturation flag shows.
    fn nominal_but_for_readout(&self) -> bool {
        self.current.is_none() && self.reads_truth() && self.plant.params == self.controller.model
    }

    /// The same controller reading the plant's state itself (no noise, no navigation
    /// error), the same range sensors (a B3 on ranges reads them), the same thrusters at
    /// full thrust and the same limit or none: then the control is this loop's, and the
    /// thrusts applied are this loop's wherever its readout shows no saturation.
    fn shares_control(&self, variant: &Self) -> bool {
        let (p, q) = (&self.plant, &variant.plant);
        let thrusters = p.params.full_horizontal == q.params.full_horizontal
            && p.params.full_vertical == q.params.full_vertical
            && (p.thrust_limit_pct == q.thrust_limit_pct || q.thrust_limit_pct == f64::INFINITY);
        let ranges = (
            self.navigation.as_ref().map(|n| &n.config),
            variant.navigation.as_ref().map(|n| &n.config),
        );
        self.reads_truth() && variant.reads_truth() && thrusters && ranges.0 == ranges.1 && self.controller == variant.controller
    }

    /// The plant's rows from the recorded thrusts (this loop's own plant and current), the
    /// controller's rows as recorded; the whole field where the source's thrusts saturated
    /// and this loop has no limit (its thrusts are then not the source's).
    fn field_after_readout(&self, mode: &AuvMode, t: f64, z: &[f64], field: &[f64], readout: &[f64], out: &mut [f64]) {
        let r = AuvReadout::read(readout);
        if r.saturated && self.plant.thrust_limit_pct == f64::INFINITY {
            self.field(mode, t, z, out);
            return;
        }
        out.copy_from_slice(field);
        let x = AuvState::from_slice(z);
        self.plant_field(t, z, &x, &Rotation::new(x.att), &Vector5::from_column_slice(&r.applied), out);
    }

    /// The same loop with thrusters that deliver what is requested.
    fn without_actuator_limits(&self) -> Option<Self> {
        (self.plant.thrust_limit_pct != f64::INFINITY).then(|| AuvLoop {
            plant: AuvPlant {
                thrust_limit_pct: f64::INFINITY,
                ..self.plant.clone()
            },
            ..self.clone()
        })
    }

    fn nominal(&self) -> Self {
        AuvLoop {
            plant: AuvPlant {
                params: self.controller.model.clone(),
                thrust_limit_pct: f64::INFINITY,
            },
            current: None,
            noise: None,
            model_error: None,
            navigation: self.navigation.clone().map(|n| AuvNavigation { reads: Reads::Truth, ..n }),
            ..self.clone()
        }
    }

    /// The current: `cbar = |constant| + 3 sigma sqrt(3)` (the Gauss-Markov part within 3
    /// standard deviations on each axis), as a constant current of `+-cbar` along north,
    /// east and down (one group per axis). The noise: each measurement error at
    /// `+-NOISE_BUDGET_RADIUS` standard deviations (one group per error; the realized
    /// disturbance, linear in the errors, is within the budget while the standardized
    /// errors' norm is within the radius). The model error, wherever the plant differs
    /// from the controller's model: the plant at the stated factor `f` and at `1/f` times the
    /// controller's model (a model error within the factor either way; with none stated, the
    /// model itself, a budget of 0). Saturation has no stated bound: the thrust limit is the
    /// run's own, its defect what the commands ask beyond it.
    fn departure_budgets(&self) -> Vec<cfbs_core::system::DepartureBudget<Self>> {
        let base = self.nominal();
        let mut out = Vec::new();
        if let Some(c) = &self.current {
            let mean = c.constant.iter().map(|x| x * x).sum::<f64>().sqrt();
            let random = if c.tau.is_some() { 3.0 * c.sigma * 3f64.sqrt() } else { 0.0 };
            let cbar = mean + random;
            let at = |v: [f64; 3]| AuvLoop {
                current: Some(Current {
                    constant: v,
                    tau: None,
                    sigma: 0.0,
                    ..c.clone()
                }),
                ..base.clone()
            };
            out.push(cfbs_core::system::DepartureBudget::along_axes(
                Channel::CURRENT,
                format!(
                    "|c| <= {mean:.4} + 3 x {:.4} x sqrt(3) = {cbar:.4} m/s",
                    if c.tau.is_some() { c.sigma } else { 0.0 }
                ),
                cbar,
                at,
            ));
        }
        if let Some(n) = &self.noise {
            let sd = [n.position, n.attitude, n.velocity, n.rate];
            let groups = (0..12)
                .filter(|j| sd[j / 3] > 0.0)
                .map(|j| {
                    let at = |sign: f64| {
                        let mut offset = [0.0; 12];
                        offset[j] = sign * NOISE_BUDGET_RADIUS * sd[j / 3];
                        AuvLoop {
                            noise: Some(Noise {
                                offset: Some(offset),
                                ..n.clone()
                            }),
                            ..base.clone()
                        }
                    };
                    vec![at(1.0), at(-1.0)]
                })
                .collect();
            out.push(cfbs_core::system::DepartureBudget {
                channel: Channel::NOISE,
                how: format!(
                    "standardized measurement errors within radius {NOISE_BUDGET_RADIUS} (P(chi2_12 > 64) ~ 1e-8 per sample): position {:.3} m, attitude {:.3} deg, velocity {:.4} m/s, rate {:.3} deg/s per sigma",
                    n.position,
                    n.attitude.to_degrees(),
                    n.velocity,
                    n.rate.to_degrees()
                ),
                groups,
            });
        }
        if let Some(n) = self.navigation.as_ref().filter(|n| n.reads == Reads::Estimate) {
            let groups = (0..12)
                .map(|j| {
                    let at = |sign: f64| AuvLoop {
                        navigation: Some(AuvNavigation {
                            reads: Reads::SigmaOffset {
                                quantity: j,
                                k: sign * NOISE_BUDGET_RADIUS,
                            },
                            ..n.clone()
                        }),
                        ..base.clone()
                    };
                    vec![at(1.0), at(-1.0)]
                })
                .collect();
            out.push(cfbs_core::system::DepartureBudget {
                channel: Channel::NAVIGATION,
                how: format!(
                    "the filter's own standard deviations of what the controller reads, its errors standardized by them within radius {NOISE_BUDGET_RADIUS} (navigation_consistency tests those standard deviations)"
                ),
                groups,
            });
        }
        if self.plant.params != self.controller.model {
            // a model error the scenario does not state has the budget of factor 1: none
            out.push(cfbs_core::system::DepartureBudget::within_factor(
                self.model_error,
                "drag and buoyancy",
                |g| AuvLoop {
                    plant: AuvPlant {
                        params: self.controller.model.scaled(g),
                        ..base.plant.clone()
                    },
                    ..base.clone()
                },
            ));
        }
        out
    }

    fn departure_channels(&self) -> Vec<(Channel, Self)> {
        let base = self.nominal();
        let mut out = Vec::new();
        if self.current.is_some() {
            let current = self.current.clone();
            out.push((Channel::CURRENT, AuvLoop { current, ..base.clone() }));
        }
        if self.noise.is_some() {
            let noise = self.noise.clone();
            out.push((Channel::NOISE, AuvLoop { noise, ..base.clone() }));
        }
        if self.navigation.as_ref().is_some_and(|n| n.reads == Reads::Estimate) {
            let navigation = self.navigation.clone();
            out.push((
                Channel::NAVIGATION,
                AuvLoop {
                    navigation,
                    ..base.clone()
                },
            ));
        }
        if self.plant.params != self.controller.model {
            let plant = AuvPlant {
                params: self.plant.params.clone(),
                ..base.plant.clone()
            };
            out.push((Channel::MODEL_ERROR, AuvLoop { plant, ..base.clone() }));
        }
        let plant = AuvPlant {
            thrust_limit_pct: self.plant.thrust_limit_pct,
            ..base.plant.clone()
        };
        out.push((Channel::SATURATION, AuvLoop { plant, ..base }));
        out
    }
}

impl Navigated for AuvLoop {
    fn navigation(&self) -> Option<&NavigationConfig> {
        self.navigation.as_ref().map(|n| &n.config)
    }

    fn navigation_block(&self) -> usize {
        DIM
    }

    fn imu_period(&self) -> f64 {
        self.navigation.as_ref().map_or(0.01, |n| n.imu_period)
    }

    fn scene(&self) -> &dyn crate::navigation::truth::Scene {
        static EMPTY: AuvScene = AuvScene {
            surfaces: Vec::new(),
            seafloor: None,
        };
        self.navigation.as_ref().map_or(&EMPTY, |n| &n.scene)
    }

    /// Ground velocity `p' = R v + c` from the field; its derivative
    /// `R (v' + w x v) + c'` (`R' = R [w]x`), `c'` the Gauss-Markov current's.
    fn truth(&self, mode: &AuvMode, t: f64, z: &[f64]) -> Truth {
        let mut dz = vec![0.0; z.len()];
        self.field(mode, t, z, &mut dz);
        let q = UnitQuaternion::from_euler_angles(z[3], z[4], z[5]);
        let v = Vector3::new(z[6], z[7], z[8]);
        let w = Vector3::new(z[9], z[10], z[11]);
        let dv = Vector3::new(dz[6], dz[7], dz[8]);
        let dc = Vector3::new(dz[CUR], dz[CUR + 1], dz[CUR + 2]);
        Truth {
            p: Vector3::new(z[0], z[1], z[2]),
            v: Vector3::new(dz[0], dz[1], dz[2]),
            q,
            accel: q * (dv + w.cross(&v)) + dc,
            omega: w,
        }
    }

    fn controller_truth(&self, z: &[f64]) -> [f64; 12] {
        std::array::from_fn(|i| z[i])
    }
}

/// The coefficients `sigma` of `behavior` at `z` into `s` (cleared first): the structure's
/// order, `C g`, `A`, `B` (B1, B3) or `c(theta) c(phi)` (B2), then `Omega` row by row.
fn sigma_into<T: Real>(behavior: AuvBehavior, z: &[T], s: &mut Vec<T>) {
    let x = AuvState::from_slice(z);
    let tilt = Tilt::new(x.att[0], x.att[1]);
    let Tilt { sf, cf, ct, tt, sec, .. } = tilt;
    let (zero, one) = (T::zero(), T::one());
    let omega = [one, sf * tt, cf * tt, zero, cf, -sf, zero, sf * sec, cf * sec];
    s.clear();
    if behavior == AuvBehavior::B2 {
        s.push(ct * cf);
    } else {
        let psi_c = z[FILT + 10];
        let heading_c = Rotation::with_heading(tilt, psi_c);
        let att = Rotation::with_heading(tilt, x.att[2]);
        let (cg, a, b) = crate::vehicles::auv::controller::position_coupling(&heading_c, &att, x.att[2] - psi_c, x.vel);
        s.extend([cg[0], cg[1]]);
        s.extend(a);
        s.extend(b);
    }
    s.extend(omega);
}
