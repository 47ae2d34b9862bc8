//! REMUS 100 scenario files (`example = "remus100"`): the vehicle file, the gains file, the
//! start, a constant current and the survey, a sequence of legs each flown by line of
//! sight at a depth and a speed, as a line or as a turn. Angles in the file are degrees.

use super::closed_loop::{RemusBehavior, RemusLoop, RemusMode, SurveyLeg, ACT, DIM, EI};
use super::controller::RemusController;
use super::plant::{RemusParams, RemusPlant};
use crate::derivations::remus100::ExactGains;
use crate::fault::Fault;
use crate::planner::{Guard, Planner, Segment, SegmentEnd};
use crate::scenario::limits::{self, magnitude, nonnegative_at_most, positive_at_most};
use crate::scenario::{read_toml, FieldError, Files, RawPlanner, DEFAULT_MAX_SWITCHES};
use crate::sim::Mission;
use crate::system::ClosedLoop;
use serde::Deserialize;

const DEG: f64 = std::f64::consts::PI / 180.0;

crate::vehicle::schema::scenario_schema! {
    /// A scenario file as written.
    pub struct Raw {
        /// The vehicle file (relative to the scenario's folder).
        pub vehicle: String,
        /// The gains file.
        pub gains: String,
        /// The start.
        #[serde(default)]
        pub initial: RawInitial,
        /// A constant current.
        #[serde(default)]
        pub current: Option<RawCurrent>,
        /// The line-of-sight guidance's look-ahead distance (m; default 20, about the turning diameter at full rudder).
        #[serde(default)]
        pub lookahead: Option<f64>,
        /// The planner.
        #[serde(default)]
        pub planner: RawPlanner,
        /// What the mission needs.
        #[serde(default)]
        pub tolerances: crate::outcome::Tolerances,
        /// The survey.
        pub segment: Vec<RawSegment>
    }
}

/// `[initial]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawInitial {
    /// `[x, y, z, roll, pitch, yaw]` (m, deg); default at the first leg's depth, heading
    /// along it.
    #[serde(default, rename = "pose_deg")]
    pub pose: Option<[f64; 6]>,
    /// Surge speed (m/s); default the first leg's.
    #[serde(default)]
    pub speed: Option<f64>,
    /// Integral errors `e_r, e_q, e_u`.
    #[serde(default)]
    pub integral_errors: Option<[f64; 3]>,
}

/// `[current]`: speed and the direction it comes from.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCurrent {
    /// `V_c` (m/s).
    pub speed: f64,
    /// `beta_c` (deg).
    pub direction_deg: f64,
}

crate::vehicle::schema::segment_schema! {
    /// One `[[segment]]`: `behavior = "line"` or `"turn"`.
    pub struct RawSegment {
        /// The leg's end `[north, east]` (m); it starts where the previous one ended.
        pub to: [f64; 2],
        /// Depth (m).
        pub depth: f64,
        /// Surge speed (m/s).
        pub speed: f64,
    }
}

/// A parsed REMUS 100 scenario.
pub type RemusScenario = crate::vehicle::MissionFile<RemusLoop>;

/// Reads and checks the vehicle file `name`.
pub fn load_vehicle(files: Files<'_>, name: &str) -> Result<RemusPlant, FieldError> {
    let p: RemusParams = read_toml(files, name, "vehicle")?;
    check_vehicle(&p).map_err(|e| crate::scenario::in_file("vehicle", name, e))?;
    RemusPlant::new(p).ok_or_else(|| FieldError::new("vehicle", format!("{name}: the mass matrix is singular")))
}

/// Each of the vehicle file's numbers in the range of its kind.
fn check_vehicle(p: &RemusParams) -> Result<(), FieldError> {
    let f = |name: &str| format!("vehicle.{name}");
    positive_at_most(&f("length"), p.length, limits::MAX_LENGTH, "m")?;
    positive_at_most(&f("diameter"), p.diameter, limits::MAX_LENGTH, "m")?;
    if p.diameter >= p.length {
        return Err(FieldError::new(f("diameter"), "must be below the length (a prolate spheroid)"));
    }
    positive_at_most(&f("density"), p.density, limits::MAX_DENSITY, "kg/m^3")?;
    positive_at_most(&f("gravity"), p.gravity, limits::MAX_GRAVITY, "m/s^2")?;
    for k in 0..3 {
        magnitude(
            &format!("{}[{k}]", f("gravity_centre")),
            p.gravity_centre[k],
            p.length,
            "m (within the hull)",
        )?;
        magnitude(
            &format!("{}[{k}]", f("buoyancy_centre")),
            p.buoyancy_centre[k],
            p.length,
            "m (within the hull)",
        )?;
    }
    if p.gravity_centre[2] <= p.buoyancy_centre[2] {
        return Err(FieldError::new(
            f("gravity_centre[2]"),
            "the centre of gravity must lie below the centre of buoyancy (z_g > z_b): the model's roll and pitch damping rest on that restoring moment",
        ));
    }
    positive_at_most(&f("drag_coefficient"), p.drag_coefficient, 10.0, "(a drag coefficient)")?;
    nonnegative_at_most(&f("roll_added_inertia"), p.roll_added_inertia, 10.0, "(a fraction of I_x)")?;
    for k in 0..3 {
        positive_at_most(
            &format!("{}[{k}]", f("damping_time_constants")),
            p.damping_time_constants[k],
            limits::MAX_TIME,
            "s",
        )?;
    }
    for k in 0..2 {
        positive_at_most(
            &format!("{}[{k}]", f("damping_ratios")),
            p.damping_ratios[k],
            10.0,
            "(a damping ratio)",
        )?;
        positive_at_most(&format!("{}[{k}]", f("fin_lift")), p.fin_lift[k], 10.0, "(a lift coefficient)")?;
    }
    positive_at_most(&f("fin_area"), p.fin_area, p.length * p.length, "m^2")?;
    positive_at_most(&f("fin_limit_deg"), p.fin_limit_deg, 45.0, "deg")?;
    limits::between(&f("fin_time_constant"), p.fin_time_constant, (0.01, 100.0), "s (a time in ms?)")?;
    let pr = &p.propeller;
    let g = |name: &str| format!("vehicle.propeller.{name}");
    positive_at_most(&g("diameter"), pr.diameter, p.length, "m")?;
    limits::between(&g("thrust_deduction"), pr.thrust_deduction, (0.0, 0.9), "(a fraction)")?;
    limits::between(&g("advance_ratio"), pr.advance_ratio, (0.0, 2.0), "(a fraction)")?;
    for k in 0..2 {
        positive_at_most(&format!("{}[{k}]", g("kt_kq_zero")), pr.kt_kq_zero[k], 2.0, "(a coefficient)")?;
        nonnegative_at_most(&format!("{}[{k}]", g("kt_kq_max")), pr.kt_kq_max[k], 2.0, "(a coefficient)")?;
    }
    positive_at_most(&g("j_max"), pr.j_max, 10.0, "(an advance number)")?;
    nonnegative_at_most(&g("roll_moment_scale"), pr.roll_moment_scale, 1.0, "(a fraction)")?;
    positive_at_most(&g("max_rpm"), pr.max_rpm, 1e5, "rpm")?;
    limits::between(&g("time_constant"), pr.time_constant, (0.01, 100.0), "s (a time in ms?)")?;
    Ok(())
}

fn segments(raw: &Raw, start: [f64; 2], radius: f64) -> Result<Vec<Segment<RemusMode>>, FieldError> {
    if raw.segment.is_empty() {
        return Err(FieldError::new("segment", "a survey needs at least one segment"));
    }
    let mut at = start;
    let mut out = Vec::new();
    for (i, s) in raw.segment.iter().enumerate() {
        let f = |name: &str| format!("segment[{i}].{name}");
        let behavior = match s.behavior.as_str() {
            "line" => RemusBehavior::Line,
            "turn" => RemusBehavior::Turn,
            other => {
                return Err(FieldError::new(
                    f("behavior"),
                    format!("unknown behavior {other:?} (expected \"line\" or \"turn\")"),
                ))
            }
        };
        if s.duration.is_some() {
            return Err(FieldError::new(
                f("duration"),
                "a leg ends where it arrives: it takes to, depth and speed only",
            ));
        }
        for k in 0..2 {
            magnitude(&format!("{}[{k}]", f("to")), s.to[k], limits::MAX_DISTANCE, "m")?;
        }
        let length = libm::hypot(s.to[0] - at[0], s.to[1] - at[1]);
        if length <= 2.0 * radius {
            return Err(FieldError::new(
                f("to"),
                format!("the leg is {length:.2} m long: it must be longer than twice the arrival radius ({radius} m)"),
            ));
        }
        let depth = positive_at_most(&f("depth"), s.depth, limits::MAX_DEPTH, "m")?;
        let speed = positive_at_most(&f("speed"), s.speed, limits::MAX_SPEED, "m/s")?;
        let leg = SurveyLeg {
            from: at,
            to: s.to,
            depth,
            speed,
        };
        at = s.to;
        let guard = Guard::Arrival {
            states: vec![0, 1],
            target: s.to.to_vec(),
            radius,
        };
        out.push(Segment {
            mode: RemusMode { behavior, leg },
            end: SegmentEnd::Guard(guard),
        });
    }
    Ok(out)
}

/// Checks every field and builds the scenario, reading the vehicle and gains from `files`.
pub fn build(raw: Raw, files: Files<'_>) -> Result<RemusScenario, FieldError> {
    let plant = load_vehicle(files, &raw.vehicle)?;
    let text = files.read(&raw.gains).map_err(|e| FieldError::new("gains", e.to_string()))?;
    let gains = ExactGains::parse(&text).map_err(|e| crate::scenario::in_file("gains", &raw.gains, e))?;
    let crate::scenario::FlownDwell {
        min_dwell,
        hysteresis,
        source: dwell_source,
    } = crate::scenario::FlownDwell::of(&raw.planner, Some(&gains.dwell), "remus100", &raw.gains)?;
    let radius = raw.planner.arrival_radius_or(10.0)?;
    let zeno_window = raw.planner.zeno_window_or(60.0)?;
    let config = crate::scenario::sim_config(raw.dt, raw.t_end, raw.planner.max_switches.unwrap_or(DEFAULT_MAX_SWITCHES))?;
    let filters = super::claims::command_filters(&gains);
    limits::step_resolves(config.dt, filters.0.iter().map(|f| f.wn()))?;
    let p = &plant.params;
    let fastest = p.fin_time_constant.min(p.propeller.time_constant);
    if config.dt > limits::MAX_STEP_PER_FILTER * fastest {
        return Err(FieldError::new(
            "dt",
            format!(
                "{} s does not resolve the actuators' lag (time constant {fastest} s in {}): give dt <= {} s",
                config.dt,
                raw.vehicle,
                limits::MAX_STEP_PER_FILTER * fastest
            ),
        ));
    }
    let lookahead = positive_at_most("lookahead", raw.lookahead.unwrap_or(20.0), limits::MAX_DISTANCE, "m")?;
    let first = &raw
        .segment
        .first()
        .ok_or_else(|| FieldError::new("segment", "a survey needs at least one segment"))?;
    let pose = match raw.initial.pose {
        Some(v) => {
            for (k, x) in v.iter().enumerate() {
                let (max, unit) = if k < 3 {
                    (limits::MAX_DISTANCE, "m")
                } else {
                    (limits::MAX_ANGLE_DEG, "deg")
                };
                magnitude(&format!("initial.pose_deg[{k}]"), *x, max, unit)?;
            }
            [v[0], v[1], v[2], v[3] * DEG, v[4] * DEG, v[5] * DEG]
        }
        None => {
            let heading = libm::atan2(first.to[1], first.to[0]);
            [0.0, 0.0, first.depth, 0.0, 0.0, heading]
        }
    };
    limits::below_surface("initial.pose_deg[2]", pose[2])?;
    let speed = positive_at_most("initial.speed", raw.initial.speed.unwrap_or(first.speed), limits::MAX_SPEED, "m/s")?;
    let integral = raw.initial.integral_errors.unwrap_or([0.0; 3]);
    for (k, x) in integral.iter().enumerate() {
        magnitude(
            &format!("initial.integral_errors[{k}]"),
            *x,
            limits::MAX_INTEGRAL_ERROR,
            "(its integral's unit)",
        )?;
    }
    let current = match &raw.current {
        Some(c) => Some((
            nonnegative_at_most("current.speed", c.speed, limits::MAX_CURRENT, "m/s")?,
            magnitude("current.direction_deg", c.direction_deg, limits::MAX_ANGLE_DEG, "deg")? * DEG,
        )),
        None => None,
    };
    let controller = RemusController {
        gains: super::claims::flown(&gains),
        filters,
        model: super::closed_loop::unlimited(&plant),
        drop_backstepping: false,
        drop_integral: false,
        flip_rudder: false,
    };
    let system = RemusLoop {
        plant,
        controller,
        current,
        lookahead,
        envelope: gains.envelope.clone(),
    };
    let segments = segments(&raw, [pose[0], pose[1]], radius)?;
    let mut initial = vec![0.0; DIM];
    initial[..6].copy_from_slice(&pose);
    initial[6] = speed;
    initial[EI..EI + 3].copy_from_slice(&integral);
    settle(&system, &segments[0].mode, &mut initial);
    raw.tolerances.validate("tolerances")?;
    let mut header = raw.header("REMUS 100 survey", vec![dwell_source]);
    header.tolerances = raw.tolerances.clone();
    let mission = Mission {
        system,
        planner: Planner::sequence(segments, min_dwell, hysteresis),
        initial,
        config,
        required_dwell: min_dwell,
        zeno_window,
    };
    crate::vehicle::MissionFile::checked(header, mission)
}

/// Starts the actuators where they hold the vehicle at `z` in `mode` (a vehicle that was
/// already cruising): the propeller's revolutions at which surge is steady, by bisection,
/// and the fins at the controller's virtual controls for them, a few rounds of each.
fn settle(system: &RemusLoop, mode: &RemusMode, z: &mut [f64]) {
    let model = &system.controller.model;
    let (fin, rpm) = (system.plant.fin_limit(), system.plant.params.propeller.max_rpm);
    let surge = |z: &[f64], n: f64| {
        let mut x = z[..ACT + 3].to_vec();
        x[ACT + 2] = n;
        let mut d = vec![0.0; ACT + 3];
        model.derivative(&x, [x[ACT], x[ACT + 1], n], (0.0, 0.0), &mut d);
        d[6]
    };
    for _ in 0..5 {
        let (mut lo, mut hi) = (0.0, rpm);
        if surge(z, hi) < 0.0 {
            lo = hi;
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if surge(z, mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        z[ACT + 2] = 0.5 * (lo + hi);
        system.reset(mode, 0.0, z);
        let (out, _) = system.control(mode, z);
        for j in 0..2 {
            if out.inputs[6 + j].is_finite() {
                z[ACT + j] = out.inputs[6 + j].clamp(-fin, fin);
            }
        }
    }
    system.reset(mode, 0.0, z);
}

impl crate::vehicle::Faults for RemusLoop {
    fn inject(m: &mut Mission<Self>, f: Fault) -> Result<(), FieldError> {
        let c = &mut m.system.controller;
        match f {
            Fault::DropBackstepping => c.drop_backstepping = true,
            Fault::DropIntegral => c.drop_integral = true,
            // the controller inverts the rudder with the wrong sign (the vehicle has no
            // roll actuator: the one sign its allocation has)
            Fault::FlipRollSign => c.flip_rudder = true,
            Fault::UnderestimatedDrag => {
                let mut params = c.model.params.clone();
                params.drag_coefficient *= 0.5;
                c.model = RemusPlant::new(params).expect("the drag keeps M");
            }
            Fault::SkipFilterReset => m.planner.reset_on_switch = false,
            Fault::ZeroDwell => m.planner = zero_dwell(&m.planner)?,
            Fault::NavIgnoreGyroBias | Fault::NavFlipDvlBeam => return Err(crate::fault::no_navigation_filter(f)),
        }
        Ok(())
    }
}

/// The `zero-dwell` mutant: a planner that picks, from the heading alone and without
/// memory, dwell or hysteresis, between a leg and the next one of another direction,
/// switching where the heading is midway between theirs. Each leg turns the vehicle back
/// across it: the guard chatters.
fn zero_dwell(plan: &Planner<RemusMode>) -> Result<Planner<RemusMode>, FieldError> {
    let direction = |l: &SurveyLeg| libm::atan2(l.to[1] - l.from[1], l.to[0] - l.from[0]);
    let guard = |a: &RemusMode, b: &RemusMode| {
        let (from, to) = (direction(&a.leg), direction(&b.leg));
        let turn = libm::remainder(to - from, std::f64::consts::TAU);
        (turn.abs() > 0.2).then(|| Guard::midway(5, "psi", from, from + turn))
    };
    plan.zero_dwell_between(guard).ok_or_else(|| {
        FieldError::new(
            "faults",
            "zero-dwell needs two consecutive legs whose directions differ by more than 0.2 rad",
        )
    })
}
