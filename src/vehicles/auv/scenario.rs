//! AUV missions (ch. 5). The vehicle and the gains come from their own files, named
//! relative to the scenario; see `docs/SCENARIOS.md`. Angles are in degrees here.

use crate::derivations::auv::gains::AuvGains as ExactAuvGains;
use crate::fault::Fault;
use crate::planner::leg::Leg;
use crate::planner::signal::Signal;
use crate::planner::{Guard, Planner, Segment, SegmentEnd};
use crate::scenario::limits::{self, magnitude, nonnegative_at_most, positive_at_most};
use crate::scenario::{finite, nonnegative, positive, read_toml, FieldError, Files, RawPlanner, DEFAULT_MAX_SWITCHES};
use crate::sim::Mission;
use crate::vehicles::auv::closed_loop::{AuvLoop, AuvMode, AuvNavigation, Current, Following, Noise, Reads, Sensing, DIM};
use crate::vehicles::auv::controller::AuvController;
use crate::vehicles::auv::plant::{AuvParams, AuvPlant};
use crate::vehicles::auv::scene::AuvScene;
use crate::vehicles::auv::surface::Surface;
use serde::Deserialize;
use std::collections::BTreeMap;

crate::vehicle::schema::scenario_schema! {
    /// The file's fields, as written (and as a campaign writes a drawn mission's).
    #[derive(serde::Serialize)]
    pub struct Raw {
        /// The vehicle file.
        pub vehicle: String,
        /// The gains file.
        pub gains: String,
        /// Thrust limit (% of full).
        #[serde(default = "hundred")]
        pub thrust_limit: f64,
        /// The start.
        #[serde(default)]
        pub initial: RawInitial,
        /// The planner.
        #[serde(default)]
        pub planner: RawPlanner,
        /// Current, noise, model error.
        #[serde(default)]
        pub environment: RawEnvironment,
        /// The surfaces B3 follows, by name.
        #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
        pub surfaces: BTreeMap<String, Surface>,
        /// Navigation in the loop.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub navigation: Option<crate::navigation::NavigationConfig>,
        /// What the mission needs.
        #[serde(default)]
        pub tolerances: crate::outcome::Tolerances,
        /// The segments.
        pub segment: Vec<RawSegment>
    }
}

fn hundred() -> f64 {
    100.0
}

/// `[initial]`: position (m), attitude (deg), body velocity (m/s), rates (deg/s), the
/// integral errors.
#[derive(Clone, Debug, Default, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawInitial {
    #[serde(default)]
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub position: [f64; 3],
    #[serde(default, rename = "attitude_deg", alias = "attitude")]
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub attitude: [f64; 3],
    #[serde(default)]
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub velocity: [f64; 3],
    #[serde(default, rename = "rates_deg", alias = "rates")]
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub rates: [f64; 3],
    #[serde(default)]
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub integral_errors: [f64; 5],
}

/// `[environment]`.
#[derive(Clone, Debug, Default, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawEnvironment {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current: Option<RawCurrent>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<RawNoise>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_error: Option<f64>,
}

/// `[environment.current]`.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawCurrent {
    #[serde(default)]
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub constant: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau: Option<f64>,
    #[serde(default)]
    pub sigma: f64,
    #[serde(default = "tenth")]
    pub period: f64,
    #[serde(default)]
    pub seed: u64,
}

fn tenth() -> f64 {
    0.1
}

/// `[environment.noise]`.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawNoise {
    #[serde(default)]
    pub position: f64,
    #[serde(default, rename = "attitude_deg", alias = "attitude")]
    pub attitude: f64,
    #[serde(default)]
    pub velocity: f64,
    #[serde(default, rename = "rate_deg", alias = "rate")]
    pub rate: f64,
    #[serde(default = "tenth")]
    pub period: f64,
    #[serde(default)]
    pub seed: u64,
}

/// A number or a signal (angles in degrees).
#[derive(Clone, Debug, serde::Serialize)]
#[serde(untagged)]
pub enum Value {
    /// A constant.
    Number(f64),
    /// A signal of time.
    Signal(Signal),
}

impl<'de> Deserialize<'de> for Value {
    /// A number, or a signal table read with its own path ([`crate::scenario::tagged`]).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match toml::Value::deserialize(d)? {
            toml::Value::Float(x) => Ok(Value::Number(x)),
            toml::Value::Integer(i) => Ok(Value::Number(i as f64)),
            toml::Value::Table(t) => crate::scenario::tagged::body(t).map(Value::Signal),
            other => Err(serde::de::Error::custom(format!(
                "a {} where a number or a signal table ({{ kind = \"constant\", \"sine\" or \"step\", ... }}) is expected",
                other.type_str()
            ))),
        }
    }
}

crate::vehicle::schema::segment_schema! {
    /// One `[[segment]]`.
    #[derive(serde::Serialize)]
    pub struct RawSegment {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub to: Option<Vec<f64>>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub speed: Option<Value>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub depth: Option<Value>,
        #[serde(default, rename = "attitude_deg", alias = "attitude", skip_serializing_if = "Option::is_none")]
        pub attitude: Option<Vec<Value>>,
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        pub reverse: bool,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub standoff: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub surface: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub sensing: Option<Sensing>,
    }
}

/// A checked AUV scenario.
pub type AuvScenario = crate::vehicle::MissionFile<AuvLoop>;

const DEG: f64 = std::f64::consts::PI / 180.0;

impl crate::vehicle::Faults for AuvLoop {
    fn inject(m: &mut Mission<Self>, f: Fault) -> Result<(), FieldError> {
        match f {
            Fault::DropBackstepping => m.system.controller.drop_backstepping = true,
            Fault::DropIntegral => m.system.controller.drop_integral = true,
            Fault::FlipRollSign => m.system.controller.flip_roll_sign = true,
            Fault::UnderestimatedDrag => m.system.controller.model = m.system.controller.model.drag_scaled(0.5),
            Fault::SkipFilterReset => m.planner.reset_on_switch = false,
            Fault::ZeroDwell => m.planner = zero_dwell(&m.planner)?,
            Fault::NavIgnoreGyroBias | Fault::NavFlipDvlBeam => {
                let n = m.system.navigation.as_mut().ok_or_else(|| {
                    FieldError::new(
                        "faults",
                        format!("{f} is a defect of the navigation filter: the scenario needs a [navigation] table"),
                    )
                })?;
                if f == Fault::NavIgnoreGyroBias {
                    n.config.ignores_gyro_bias = true;
                } else {
                    n.config.dvl.flipped_beam = Some(2);
                }
            }
        }
        Ok(())
    }
}

/// The `zero-dwell` mutant for the AUV: a planner that picks, from the depth alone and
/// without memory, dwell or hysteresis, between a depth-changing B1 leg and the B2 hold
/// before it, switching at the leg's mid-depth. The hold pulls the vehicle back across the
/// switching depth and the leg pushes it forward again: the guard chatters.
fn zero_dwell(plan: &Planner<AuvMode>) -> Result<Planner<AuvMode>, FieldError> {
    plan.zero_dwell_between(|hold, leg| match (hold, leg) {
        (AuvMode::B2 { .. }, AuvMode::B1 { leg, .. }) if (leg.to[2] - leg.from[2]).abs() > 0.5 => {
            Some(Guard::midway(2, "d", leg.from[2], leg.to[2]))
        }
        _ => None,
    })
    .ok_or_else(|| {
        FieldError::new(
            "faults",
            "zero-dwell needs a B1 leg that changes depth by more than 0.5 m right after a B2 segment",
        )
    })
}

/// Reads the vehicle file `name`.
pub fn load_vehicle(files: Files<'_>, name: &str) -> Result<AuvParams, FieldError> {
    let p: AuvParams = read_toml(files, name, "vehicle")?;
    for (f, v) in p.fields() {
        finite(&format!("vehicle.{f}"), v)?;
    }
    for (f, v) in [
        ("m", p.m),
        ("weight", p.weight),
        ("buoyancy", p.buoyancy),
        ("ixx", p.ixx),
        ("iyy", p.iyy),
        ("izz", p.izz),
        ("full_horizontal", p.full_horizontal),
        ("full_vertical", p.full_vertical),
    ] {
        positive(&format!("vehicle.{f}"), v)?;
    }
    // drag coefficients are magnitudes (the plant subtracts them, (3.16)-(3.22))
    for (f, v) in [
        ("xu", p.xu),
        ("xuu", p.xuu),
        ("xv", p.xv),
        ("xvv", p.xvv),
        ("zw", p.zw),
        ("zww", p.zww),
        ("kp", p.kp),
        ("kpp", p.kpp),
        ("mq", p.mq),
        ("mqq", p.mqq),
        ("nr", p.nr),
        ("nrr", p.nrr),
    ] {
        nonnegative(&format!("vehicle.{f}"), v)?;
    }
    vehicle_bounds(&p)?;
    limits::near_weight(
        "vehicle.weight",
        p.weight,
        p.m * limits::STANDARD_GRAVITY,
        "m g",
        "a mass in g, or a weight in kgf?",
    )?;
    limits::near_weight("vehicle.buoyancy", p.buoyancy, p.weight, "the weight", "a force in kgf or lbf?")?;
    if p.allocation().try_inverse().is_none() {
        return Err(FieldError::new(
            "vehicle",
            "the thruster allocation matrix is singular (check lrx, lry, lfx, lby)",
        ));
    }
    Ok(p)
}

/// Each of the vehicle's numbers within the physical bound of its kind
/// ([`limits::MAX_MASS`] and the others): a lever arm of 1e12 m or a drag of 1e308 is no
/// vehicle, and the field overflows or loses its digits.
fn vehicle_bounds(p: &AuvParams) -> Result<(), FieldError> {
    for (f, v) in p.fields() {
        let (max, unit) = match f {
            "m" => (limits::MAX_MASS, "kg"),
            "weight" | "buoyancy" | "full_horizontal" | "full_vertical" => (limits::MAX_FORCE, "N"),
            "xb" | "yb" | "zb" | "lrx" | "lry" | "lfx" | "lby" => (limits::MAX_LENGTH, "m"),
            "ixx" | "iyy" | "izz" => (limits::MAX_INERTIA, "kg m^2"),
            _ => (limits::MAX_DRAG, "(its unit)"),
        };
        magnitude(&format!("vehicle.{f}"), v, max, unit)?;
    }
    Ok(())
}

/// Reads the `[auv]` gains of the gains file `name`.
pub fn load_gains(files: Files<'_>, name: &str) -> Result<ExactAuvGains, FieldError> {
    let text = files.read(name).map_err(|e| FieldError::new("gains", e.to_string()))?;
    let set = crate::gains::parse(&text).map_err(|e| crate::scenario::in_file("gains", name, e))?;
    set.auv
        .ok_or_else(|| FieldError::new("gains", format!("{name} has no [auv] section")))
}

/// A command: a number or a signal, in the file's unit times `scale`, whose values stay
/// within `max` (in the file's `unit`) and whose frequency and step time are physical.
fn value(field: &str, v: &Value, scale: f64, max: f64, unit: &str) -> Result<Signal, FieldError> {
    let s = raw_value(field, v, scale)?;
    limits::signal(field, &s, scale, max, unit)?;
    Ok(s)
}

fn raw_value(field: &str, v: &Value, scale: f64) -> Result<Signal, FieldError> {
    let s = match v {
        Value::Number(x) => Signal::Constant {
            value: finite(field, *x)? * scale,
        },
        Value::Signal(s) => {
            s.validate().map_err(|e| e.within(field))?;
            match s.clone() {
                Signal::Constant { value } => Signal::Constant { value: value * scale },
                Signal::Sine {
                    amplitude,
                    omega,
                    phase,
                    offset,
                } => Signal::Sine {
                    amplitude: amplitude * scale,
                    omega,
                    phase,
                    offset: offset * scale,
                },
                Signal::Step { time, before, after } => Signal::Step {
                    time,
                    before: before * scale,
                    after: after * scale,
                },
            }
        }
    };
    Ok(s)
}

/// The largest absolute value a signal takes.
/// A waypoint coordinate (m), within [`limits::MAX_DISTANCE`].
fn waypoint_at(field: &str, x: f64) -> Result<f64, FieldError> {
    magnitude(field, x, limits::MAX_DISTANCE, "m")
}

/// The Gauss-Markov current's time constant: the integrator resolves it only if it is at
/// least one step (RK4 on `c' = -c / tau` is unstable beyond `dt / tau = 2.79`).
pub(crate) fn current_tau(field: &str, tau: f64, dt: f64) -> Result<f64, FieldError> {
    positive_at_most(field, tau, limits::MAX_TIME, "s")?;
    if tau < dt {
        return Err(FieldError::new(
            field,
            format!(
                "{} s is shorter than the step dt = {dt} s: the integrator cannot resolve the current's time constant (tau >= dt)",
                limits::show(tau)
            ),
        ));
    }
    Ok(tau)
}

/// Rejects roll or pitch commands at or beyond +-90 deg (the pitch singularity of (3.8),
/// and B2's validity domain).
fn below_singularity(field: &str, s: &Signal) -> Result<(), FieldError> {
    if s.peak() >= 90.0 * DEG - 1e-9 {
        return Err(FieldError::new(
            field,
            format!(
                "{:.1} deg is at or beyond the pitch singularity of Omega (3.8): roll and pitch commands must stay inside +-90 deg",
                s.peak() / DEG
            ),
        ));
    }
    Ok(())
}

/// The AUV scenario file at `path`, its files beside it (the AUV's own unit tests).
#[cfg(test)]
pub(crate) fn read(path: &str) -> AuvScenario {
    let p = std::path::Path::new(path);
    let text = crate::input::read_text(p).expect("reads");
    let dir = p.parent().expect("a file in a folder");
    build(crate::scenario::from_toml(&text).expect("TOML"), Files::Folder(dir)).expect("an AUV scenario")
}

/// Checks every field and builds the scenario, reading the vehicle and gains from `files`.
pub fn build(raw: Raw, files: Files<'_>) -> Result<AuvScenario, FieldError> {
    debug_assert_eq!(raw.example, "auv");
    let params = load_vehicle(files, &raw.vehicle)?;
    let exact = load_gains(files, &raw.gains)?;
    let gains = exact.behaviors.each_ref().map(|b| b.map(crate::kernel::rational::to_f64));
    let filters = super::controller::auv_filters(&exact.filters);
    let thrust_limit = limits::thrust_percent("thrust_limit", raw.thrust_limit)?;
    let config = crate::scenario::sim_config(raw.dt, raw.t_end, raw.planner.max_switches.unwrap_or(DEFAULT_MAX_SWITCHES))?;
    let f = &filters;
    let all = [&f.ne, &f.d, &f.a].into_iter().chain(&f.att).chain(&f.vel).chain(&f.rate);
    limits::step_resolves(config.dt, all.map(|x| x.wn()))?;
    // `[auv.planner]` is what `cfbs certify` certifies (the zeno claim)
    let crate::scenario::FlownDwell {
        min_dwell,
        hysteresis,
        source: dwell_source,
    } = crate::scenario::FlownDwell::of(&raw.planner, exact.dwell.as_ref(), "auv", &raw.gains)?;
    let radius = raw.planner.arrival_radius_or(1.0)?;
    let zeno_window = raw.planner.zeno_window_or(60.0)?;

    let env = &raw.environment;
    let current = match &env.current {
        None => None,
        Some(c) => {
            for (k, v) in c.constant.iter().enumerate() {
                magnitude(&format!("environment.current.constant[{k}]"), *v, limits::MAX_CURRENT, "m/s")?;
            }
            if let Some(t) = c.tau {
                current_tau("environment.current.tau", t, config.dt)?;
            }
            let current = Current {
                constant: c.constant,
                tau: c.tau,
                sigma: nonnegative_at_most("environment.current.sigma", c.sigma, limits::MAX_CURRENT, "m/s")?,
                period: positive_at_most("environment.current.period", c.period, limits::MAX_TIME, "s")?,
                seed: c.seed,
                drawn: Default::default(),
            };
            // the stages of the last step reach t_end
            Some(current.drawn_to(config.t_end))
        }
    };
    let noise = match &env.noise {
        None => None,
        Some(n) => Some(Noise {
            position: nonnegative_at_most("environment.noise.position", n.position, limits::MAX_DISTANCE, "m")?,
            attitude: nonnegative_at_most("environment.noise.attitude_deg", n.attitude, limits::MAX_ANGLE_NOISE_DEG, "deg")? * DEG,
            velocity: nonnegative_at_most("environment.noise.velocity", n.velocity, limits::MAX_SPEED, "m/s")?,
            rate: nonnegative_at_most("environment.noise.rate_deg", n.rate, limits::MAX_RATE_NOISE_DEG, "deg/s")? * DEG,
            period: positive_at_most("environment.noise.period", n.period, limits::MAX_TIME, "s")?,
            seed: n.seed,
            offset: None,
        }),
    };
    let (plant_params, model_error) = match env.model_error {
        None => (params.clone(), None),
        Some(f) => (
            params.scaled(limits::between(
                "environment.model_error",
                f,
                limits::MODEL_ERROR_FACTOR,
                "(a factor)",
            )?),
            (f != 1.0).then_some(f),
        ),
    };

    let mut surfaces = raw.surfaces.clone();
    for (name, s) in &mut surfaces {
        if let Surface::Mesh(m) = s {
            m.load(files).map_err(|e| e.within(&format!("surfaces.{name}")))?;
        }
        s.validate().map_err(|e| e.within(&format!("surfaces.{name}")))?;
    }
    let navigation = match &raw.navigation {
        None => None,
        Some(n) => {
            n.validate()?;
            if noise.is_some() {
                return Err(FieldError::new(
                    "navigation",
                    "[environment.noise] and [navigation] both say what the controller measures: give one",
                ));
            }
            Some(AuvNavigation {
                config: n.clone(),
                scene: AuvScene {
                    surfaces: surfaces.values().cloned().collect(),
                    seafloor: n.seafloor_depth,
                },
                imu_period: config.dt,
                reads: Reads::Estimate,
            })
        }
    };

    let ini = &raw.initial;
    let mut z0 = vec![0.0; DIM + if navigation.is_some() { crate::navigation::columns::LEN } else { 0 }];
    for i in 0..3 {
        z0[i] = magnitude(&format!("initial.position[{i}]"), ini.position[i], limits::MAX_DISTANCE, "m")?;
        if i == 2 {
            limits::below_surface("initial.position[2]", z0[2])?;
        }
        z0[3 + i] = magnitude(&format!("initial.attitude_deg[{i}]"), ini.attitude[i], limits::MAX_ANGLE_DEG, "deg")? * DEG;
        z0[6 + i] = magnitude(&format!("initial.velocity[{i}]"), ini.velocity[i], limits::MAX_SPEED, "m/s")?;
        z0[9 + i] = magnitude(&format!("initial.rates_deg[{i}]"), ini.rates[i], limits::MAX_RATE_DEG, "deg/s")? * DEG;
    }
    if z0[4].abs() >= 90.0 * DEG {
        return Err(FieldError::new(
            "initial.attitude_deg[1]",
            "pitch at or beyond the singularity of Omega (3.8)",
        ));
    }
    for k in 0..5 {
        z0[40 + k] = magnitude(
            &format!("initial.integral_errors[{k}]"),
            ini.integral_errors[k],
            limits::MAX_INTEGRAL_ERROR,
            "(its integral's unit)",
        )?;
    }

    if raw.segment.is_empty() {
        return Err(FieldError::new("segment", "a mission needs at least one [[segment]]"));
    }
    let mut waypoint = [z0[0], z0[1], z0[2]];
    let mut segments = Vec::new();
    for (k, s) in raw.segment.iter().enumerate() {
        let seg = segment(s, &mut waypoint, radius, &surfaces, navigation.is_some()).map_err(|e| e.within(&format!("segment[{k}]")))?;
        segments.push(seg);
    }
    let system = AuvLoop {
        plant: AuvPlant {
            params: plant_params,
            thrust_limit_pct: thrust_limit,
        },
        controller: AuvController {
            model: params,
            gains,
            filters,
            drop_backstepping: false,
            drop_integral: false,
            flip_roll_sign: false,
            printed: Default::default(),
        },
        current,
        noise,
        e_star: [0.0; 5],
        model_error,
        navigation,
    };
    raw.tolerances.validate("tolerances")?;
    let mut header = raw.header("AUV mission", vec![dwell_source]);
    header.tolerances = raw.tolerances.clone();
    let mission = Mission {
        system,
        planner: Planner::sequence(segments, min_dwell, hysteresis),
        initial: z0,
        config,
        required_dwell: min_dwell,
        zeno_window,
    };
    crate::vehicle::MissionFile::checked(header, mission)
}

fn segment(
    s: &RawSegment,
    waypoint: &mut [f64; 3],
    radius: f64,
    surfaces: &BTreeMap<String, Surface>,
    navigation: bool,
) -> Result<Segment<AuvMode>, FieldError> {
    let speed_of = |s: &RawSegment| -> Result<f64, FieldError> {
        match &s.speed {
            Some(Value::Number(v)) => positive_at_most("speed", *v, limits::MAX_SPEED, "m/s"),
            Some(Value::Signal(_)) => Err(FieldError::new("speed", "a leg's speed is a number (m/s)")),
            None => Err(FieldError::new("speed", "a leg needs a speed (m/s)")),
        }
    };
    let (mode, arrival) = match s.behavior.as_str() {
        "B1" => {
            let to =
                s.to.as_ref()
                    .ok_or_else(|| FieldError::new("to", "a B1 leg needs a waypoint [n, e, d] (m)"))?;
            if to.len() != 3 {
                return Err(FieldError::new(
                    "to",
                    format!("a B1 waypoint has 3 coordinates [n, e, d], got {}", to.len()),
                ));
            }
            let to = [
                waypoint_at("to[0]", to[0])?,
                waypoint_at("to[1]", to[1])?,
                waypoint_at("to[2]", to[2])?,
            ];
            limits::below_surface("to[2]", to[2])?;
            let att = s.attitude.clone().unwrap_or_else(|| vec![Value::Number(0.0), Value::Number(0.0)]);
            if att.len() != 2 {
                return Err(FieldError::new(
                    "attitude_deg",
                    "a B1 leg takes [roll, pitch] (deg); yaw follows from the leg",
                ));
            }
            let mut a = [0.0; 2];
            for i in 0..2 {
                let sig = value(&format!("attitude_deg[{i}]"), &att[i], DEG, limits::MAX_ANGLE_DEG, "deg")?;
                below_singularity(&format!("attitude_deg[{i}]"), &sig)?;
                match sig {
                    Signal::Constant { value } => a[i] = value,
                    _ => {
                        return Err(FieldError::new(
                            format!("attitude_deg[{i}]"),
                            "a B1 leg's roll and pitch are numbers (deg)",
                        ))
                    }
                }
            }
            let mode = AuvMode::B1 {
                leg: Leg {
                    from: *waypoint,
                    to,
                    speed: speed_of(s)?,
                },
                attitude: a,
                reverse: s.reverse,
            };
            *waypoint = to;
            (
                mode,
                Some(Guard::Arrival {
                    states: vec![0, 1, 2],
                    target: to.to_vec(),
                    radius,
                }),
            )
        }
        "B2" => {
            let depth = value(
                "depth",
                s.depth.as_ref().ok_or_else(|| FieldError::new("depth", "B2 needs a depth (m)"))?,
                1.0,
                limits::MAX_DEPTH,
                "m",
            )?;
            let att = s
                .attitude
                .clone()
                .ok_or_else(|| FieldError::new("attitude_deg", "B2 needs [roll, pitch, yaw] (deg)"))?;
            if att.len() != 3 {
                return Err(FieldError::new("attitude_deg", "B2 takes [roll, pitch, yaw] (deg)"));
            }
            let sig: Vec<Signal> = att
                .iter()
                .enumerate()
                .map(|(i, v)| value(&format!("attitude_deg[{i}]"), v, DEG, limits::MAX_ANGLE_DEG, "deg"))
                .collect::<Result<_, _>>()?;
            below_singularity("attitude_deg[0]", &sig[0])?;
            below_singularity("attitude_deg[1]", &sig[1])?;
            let speed = match &s.speed {
                Some(v) => value("speed", v, 1.0, limits::MAX_SPEED, "m/s")?,
                None => Signal::Constant { value: 0.0 },
            };
            limits::below_surface("depth", depth.lowest())?;
            if let Signal::Constant { value } = depth {
                waypoint[2] = value;
            }
            (
                AuvMode::B2 {
                    depth,
                    attitude: [sig[0].clone(), sig[1].clone(), sig[2].clone()],
                    speed,
                },
                None,
            )
        }
        "B3" => {
            let to =
                s.to.as_ref()
                    .ok_or_else(|| FieldError::new("to", "a B3 leg needs a waypoint [n, e] (m)"))?;
            if to.len() != 2 {
                return Err(FieldError::new(
                    "to",
                    format!("a B3 waypoint has 2 coordinates [n, e], got {}", to.len()),
                ));
            }
            let to = [waypoint_at("to[0]", to[0])?, waypoint_at("to[1]", to[1])?];
            let name = s
                .surface
                .as_ref()
                .ok_or_else(|| FieldError::new("surface", "B3 needs the name of a [surfaces.NAME] table"))?;
            let surface = surfaces
                .get(name)
                .cloned()
                .ok_or_else(|| FieldError::new("surface", format!("no [surfaces.{name}] in the scenario")))?;
            let standoff = positive_at_most(
                "standoff",
                s.standoff.ok_or_else(|| FieldError::new("standoff", "B3 needs a standoff (m)"))?,
                limits::MAX_DISTANCE,
                "m",
            )?;
            let sensing = s.sensing.unwrap_or(Sensing::Map);
            if sensing == Sensing::Ranges && !navigation {
                return Err(FieldError::new(
                    "sensing",
                    "B3 on its range sensors reads them through the navigation system: the scenario needs a [navigation] table",
                ));
            }
            let mode = AuvMode::B3 {
                leg: Leg {
                    from: [waypoint[0], waypoint[1]],
                    to,
                    speed: speed_of(s)?,
                },
                follow: Following {
                    surface,
                    standoff,
                    sensing,
                },
            };
            waypoint[0] = to[0];
            waypoint[1] = to[1];
            (
                mode,
                Some(Guard::Arrival {
                    states: vec![0, 1],
                    target: to.to_vec(),
                    radius,
                }),
            )
        }
        other => {
            return Err(FieldError::new(
                "behavior",
                format!("unknown behavior \"{other}\" (expected \"B1\", \"B2\" or \"B3\")"),
            ))
        }
    };
    let end = match (s.duration, arrival) {
        (Some(d), _) => SegmentEnd::Duration(positive_at_most("duration", d, limits::MAX_TIME, "s")?),
        (None, Some(g)) => SegmentEnd::Guard(g),
        (None, None) => return Err(FieldError::new("duration", "a B2 segment needs a duration (s)")),
    };
    Ok(Segment { mode, end })
}

#[cfg(test)]
mod tests {
    //! The AUV's unit tests that read a scenario file.
    use super::read;
    use crate::navigation::navigator::{Navigated, Navigator};
    use crate::system::{ClosedLoop, Sampler};
    use nalgebra::Vector5;

    #[test]
    fn the_wrench_is_the_allocation_times_the_thrusts_bit_for_bit() {
        let mut a = read("scenarios/auv_triangle.toml").mission.system.plant.params.clone();
        for k in 0..2000i64 {
            let g = |i: u64| crate::seeded::gaussian(41, k, i);
            if k % 100 == 0 {
                // other geometries too
                (a.lrx, a.lry, a.lfx, a.lby) = (g(10).abs(), g(11).abs(), g(12).abs(), g(13).abs());
            }
            let scale = 10f64.powi((k % 7) as i32 - 3);
            let t = Vector5::from_fn(|i, _| scale * g(i as u64));
            let by_matrix = a.allocation() * t;
            let w = a.wrench(&t);
            for i in 0..5 {
                assert_eq!(w[i].to_bits(), by_matrix[i].to_bits(), "thrusts {t:?}: row {i}");
            }
        }
    }

    /// The IMU's mean over a step starts from the motion the step integrates: after the
    /// sample wrote its estimate (which the controller reads, so the thrust and the
    /// acceleration change there), not the motion the sample saw before writing.
    #[test]
    fn the_imu_mean_starts_from_the_motion_after_the_sample() {
        let scn = read("scenarios/auv_surface_nav.toml");
        let m = &scn.mission;
        let (sys, mode) = (&m.system, &m.planner.segments[0].mode);
        let mut nav = Navigator::new(sys.navigation().expect("navigation"));
        let mut z = m.initial.clone();
        let before = sys.truth(mode, 0.0, &z);
        nav.sample(sys, mode, 0.0, &mut z);
        nav.starts_step(sys, mode, 0.0, &z);
        let after = sys.truth(mode, 0.0, &z);
        assert_ne!(before.accel, after.accel, "the estimate written changes the acceleration");
        let (ideal, imu) = nav.step_start();
        assert_eq!(ideal, Some(imu.ideal(&after)));
        // and so at every step of a few: the start is the row the step leaves from
        let mut rk = crate::sim::rk4::Rk4::new(z.len(), sys.readout_names().len());
        let (mut t, h) = (0.0, m.config.dt);
        let mut z1 = z.clone();
        for _ in 0..5 {
            rk.step(sys, mode, t, &z, h, &mut z1);
            std::mem::swap(&mut z, &mut z1);
            t += h;
            nav.sample(sys, mode, t, &mut z);
            nav.starts_step(sys, mode, t, &z);
            let (ideal, imu) = nav.step_start();
            assert_eq!(ideal, Some(imu.ideal(&sys.truth(mode, t, &z))), "t = {t}");
        }
    }
}
