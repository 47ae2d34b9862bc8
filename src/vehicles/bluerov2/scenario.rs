//! BlueROV2 scenario files (`example = "bluerov2"`): the vehicle file, the gains file, the
//! start, the environment (a constant current, a model error) and the mission, a sequence
//! of station keeps and tracked legs. Angles in the file are degrees.

use super::claims::ExactGains;
use super::closed_loop::{RovLoop, RovMode, DIM, EI};
use super::controller::{allocation_inverse, RovController};
use super::plant::{RovParams, RovPlant, VehicleFile};
use super::propulsion::Propulsion;
use crate::fault::Fault;
use crate::planner::leg::Leg;
use crate::planner::{Guard, Planner, Segment, SegmentEnd};
use crate::scenario::limits::{self, magnitude, positive_at_most};
use crate::scenario::{finite, nonnegative, positive, read_toml, FieldError, Files, RawPlanner, DEFAULT_MAX_SWITCHES};
use crate::sim::Mission;
use crate::system::ClosedLoop;
use serde::Deserialize;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Roll and pitch commands must stay inside the certified envelope (30 deg).
const ATTITUDE_LIMIT_DEG: f64 = 30.0;

crate::vehicle::schema::scenario_schema! {
    /// A scenario file as written (and as a campaign writes a drawn mission's).
    #[derive(serde::Serialize)]
    pub struct Raw {
        /// The vehicle file (relative to the scenario's folder).
        pub vehicle: String,
        /// The gains file.
        pub gains: String,
        /// The start.
        #[serde(default)]
        pub initial: RawInitial,
        /// A constant current, NED (m/s).
        #[serde(default)]
        #[serde(deserialize_with = "crate::scenario::exact::option")]
        pub current: Option<[f64; 3]>,
        /// The plant's drag is this factor times the model's (the stated model error).
        #[serde(default)]
        pub model_error: Option<f64>,
        /// The planner.
        #[serde(default)]
        pub planner: RawPlanner,
        /// What the mission needs.
        #[serde(default)]
        pub tolerances: crate::outcome::Tolerances,
        /// The mission.
        pub segment: Vec<RawSegment>
    }
}

/// `[initial]`.
#[derive(Clone, Debug, Default, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawInitial {
    /// `[x, y, z, roll, pitch, yaw]` (m, deg).
    #[serde(default, rename = "pose_deg", alias = "pose")]
    #[serde(deserialize_with = "crate::scenario::exact::option")]
    pub pose: Option<[f64; 6]>,
    /// Body velocity `[u, v, w, p, q, r]` (m/s, deg/s).
    #[serde(default, rename = "velocity_deg", alias = "velocity")]
    #[serde(deserialize_with = "crate::scenario::exact::option")]
    pub velocity: Option<[f64; 6]>,
    /// Integral errors `e_u .. e_r`.
    #[serde(default)]
    #[serde(deserialize_with = "crate::scenario::exact::option")]
    pub integral_errors: Option<[f64; 6]>,
}

crate::vehicle::schema::segment_schema! {
    /// One `[[segment]]`.
    #[derive(serde::Serialize)]
    pub struct RawSegment {
        /// Station: `[x, y, z, roll, pitch, yaw]` (m, deg).
        #[serde(default, rename = "pose_deg", alias = "pose")]
        #[serde(deserialize_with = "crate::scenario::exact::option")]
        pub pose: Option<[f64; 6]>,
        /// Track: the leg's end (m); it starts where the previous segment's reference ended.
        #[serde(default)]
        #[serde(deserialize_with = "crate::scenario::exact::option")]
        pub to: Option<[f64; 3]>,
        /// Track: speed along the leg (m/s).
        #[serde(default)]
        pub speed: Option<f64>,
        /// Track: heading held (deg); default along the leg's horizontal direction.
        #[serde(default, rename = "heading_deg", alias = "heading")]
        pub heading: Option<f64>,
    }
}

/// A parsed BlueROV2 scenario.
pub type RovScenario = crate::vehicle::MissionFile<RovLoop>;

/// Reads and checks the vehicle file `name`.
pub fn load_vehicle(files: Files<'_>, name: &str) -> Result<RovParams, FieldError> {
    let raw: VehicleFile = read_toml(files, name, "vehicle")?;
    let p = RovParams::try_from(raw).map_err(|e| crate::scenario::in_file("vehicle", name, e))?;
    positive("vehicle.mass", p.mass)?;
    positive("vehicle.volume", p.volume)?;
    positive("vehicle.density", p.density)?;
    positive("vehicle.gravity", p.gravity)?;
    for k in 0..3 {
        positive(&format!("vehicle.inertia[{k}]"), p.inertia[k])?;
        finite(&format!("vehicle.buoyancy_centre[{k}]"), p.buoyancy_centre[k])?;
    }
    for k in 0..6 {
        nonnegative(&format!("vehicle.added_mass[{k}]"), p.added_mass[k])?;
        nonnegative(&format!("vehicle.linear_drag[{k}]"), p.linear_drag[k])?;
        nonnegative(&format!("vehicle.quadratic_drag[{k}]"), p.quadratic_drag[k])?;
    }
    for (i, t) in p.thrusters.iter().enumerate() {
        for k in 0..3 {
            finite(&format!("vehicle.thrusters[{i}].position[{k}]"), t.position[k])?;
            finite(&format!("vehicle.thrusters[{i}].direction[{k}]"), t.direction[k])?;
        }
        let norm = t.direction.iter().map(|x| x * x).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(FieldError::new(
                format!("vehicle.thrusters[{i}].direction"),
                format!("must be a unit vector, has length {norm}"),
            ));
        }
    }
    vehicle_bounds(&p)?;
    limits::near_weight(
        "vehicle.volume",
        p.density * p.volume,
        p.mass,
        "the mass",
        "the displaced mass density x volume; a volume in litres?",
    )?;
    if allocation_inverse(&p.allocation()).is_none() {
        return Err(FieldError::new(
            "vehicle.thrusters",
            "the thrusters do not span all six wrench directions (the allocation has rank < 6)",
        ));
    }
    Ok(p)
}

/// Each of the vehicle's numbers within the physical bound of its kind
/// ([`limits::MAX_MASS`] and the others): an added mass of 1e308 kg is no vehicle, and
/// the field overflows.
fn vehicle_bounds(p: &RovParams) -> Result<(), FieldError> {
    let one = |field: String, x: f64, max: f64, unit: &str| magnitude(&field, x, max, unit).map(|_| ());
    one("vehicle.mass".into(), p.mass, limits::MAX_MASS, "kg")?;
    one("vehicle.volume".into(), p.volume, limits::MAX_VOLUME, "m^3")?;
    one("vehicle.density".into(), p.density, limits::MAX_DENSITY, "kg/m^3")?;
    one("vehicle.gravity".into(), p.gravity, limits::MAX_GRAVITY, "m/s^2")?;
    for k in 0..3 {
        one(format!("vehicle.inertia[{k}]"), p.inertia[k], limits::MAX_INERTIA, "kg m^2")?;
        one(
            format!("vehicle.buoyancy_centre[{k}]"),
            p.buoyancy_centre[k],
            limits::MAX_LENGTH,
            "m",
        )?;
    }
    for k in 0..6 {
        let (max, unit) = if k < 3 {
            (limits::MAX_MASS, "kg")
        } else {
            (limits::MAX_INERTIA, "kg m^2")
        };
        one(format!("vehicle.added_mass[{k}]"), p.added_mass[k], max, unit)?;
        one(
            format!("vehicle.linear_drag[{k}]"),
            p.linear_drag[k],
            limits::MAX_DRAG,
            "(its unit)",
        )?;
        one(
            format!("vehicle.quadratic_drag[{k}]"),
            p.quadratic_drag[k],
            limits::MAX_DRAG,
            "(its unit)",
        )?;
    }
    for (i, t) in p.thrusters.iter().enumerate() {
        for k in 0..3 {
            one(
                format!("vehicle.thrusters[{i}].position[{k}]"),
                t.position[k],
                limits::MAX_LENGTH,
                "m",
            )?;
        }
    }
    Ok(())
}

fn angles(field: &str, v: [f64; 6]) -> Result<[f64; 6], FieldError> {
    for (k, x) in v.iter().enumerate() {
        let (max, unit) = if k < 3 {
            (limits::MAX_DISTANCE, "m")
        } else {
            (limits::MAX_ANGLE_DEG, "deg")
        };
        magnitude(&format!("{field}[{k}]"), *x, max, unit)?;
    }
    for k in [3, 4] {
        if v[k].abs() > ATTITUDE_LIMIT_DEG {
            return Err(FieldError::new(
                format!("{field}[{k}]"),
                format!(
                    "{} deg is outside the certified envelope (|roll|, |pitch| <= {ATTITUDE_LIMIT_DEG} deg)",
                    v[k]
                ),
            ));
        }
    }
    Ok([v[0], v[1], v[2], v[3] * DEG, v[4] * DEG, v[5] * DEG])
}

fn segments(raw: &Raw, start: [f64; 6], radius: f64) -> Result<Vec<Segment<RovMode>>, FieldError> {
    if raw.segment.is_empty() {
        return Err(FieldError::new("segment", "a mission needs at least one segment"));
    }
    let mut at = [start[0], start[1], start[2]];
    let mut heading = start[5];
    let mut out = Vec::new();
    for (i, s) in raw.segment.iter().enumerate() {
        let f = |name: &str| format!("segment[{i}].{name}");
        let (mode, end) = match s.behavior.as_str() {
            "station" => {
                if s.to.is_some() || s.speed.is_some() || s.heading.is_some() {
                    return Err(FieldError::new(f("behavior"), "a station segment takes pose_deg and duration only"));
                }
                let pose = angles(&f("pose_deg"), s.pose.ok_or_else(|| FieldError::new(f("pose_deg"), "missing"))?)?;
                limits::below_surface(&format!("{}[2]", f("pose_deg")), pose[2])?;
                let d = positive_at_most(
                    &f("duration"),
                    s.duration.ok_or_else(|| FieldError::new(f("duration"), "missing"))?,
                    limits::MAX_TIME,
                    "s",
                )?;
                at = [pose[0], pose[1], pose[2]];
                heading = pose[5];
                (RovMode::Station { pose }, SegmentEnd::Duration(d))
            }
            "track" => {
                if s.pose.is_some() || s.duration.is_some() {
                    return Err(FieldError::new(
                        f("behavior"),
                        "a track segment takes to, speed and heading_deg only",
                    ));
                }
                let to = s.to.ok_or_else(|| FieldError::new(f("to"), "missing"))?;
                for (k, x) in to.iter().enumerate() {
                    magnitude(&format!("{}[{k}]", f("to")), *x, limits::MAX_DISTANCE, "m")?;
                }
                limits::below_surface(&format!("{}[2]", f("to")), to[2])?;
                let speed = positive_at_most(
                    &f("speed"),
                    s.speed.ok_or_else(|| FieldError::new(f("speed"), "missing"))?,
                    limits::MAX_SPEED,
                    "m/s",
                )?;
                let (dx, dy) = (to[0] - at[0], to[1] - at[1]);
                heading = match s.heading {
                    Some(h) => magnitude(&f("heading_deg"), h, limits::MAX_ANGLE_DEG, "deg")? * DEG,
                    None if libm::hypot(dx, dy) > 1e-9 => libm::atan2(dy, dx),
                    None => heading,
                };
                let mode = RovMode::Track {
                    leg: Leg { from: at, to, speed },
                    heading,
                };
                at = to;
                let guard = Guard::Arrival {
                    states: vec![0, 1, 2],
                    target: to.to_vec(),
                    radius,
                };
                (mode, SegmentEnd::Guard(guard))
            }
            other => {
                return Err(FieldError::new(
                    f("behavior"),
                    format!("unknown behavior {other:?} (expected \"station\" or \"track\")"),
                ))
            }
        };
        out.push(Segment { mode, end });
    }
    Ok(out)
}

/// Checks every field and builds the scenario, reading the vehicle and gains from `files`.
pub fn build(raw: Raw, files: Files<'_>) -> Result<RovScenario, FieldError> {
    let params = load_vehicle(files, &raw.vehicle)?;
    let text = files.read(&raw.gains).map_err(|e| FieldError::new("gains", e.to_string()))?;
    let gains = ExactGains::parse(&text).map_err(|e| crate::scenario::in_file("gains", &raw.gains, e))?;
    let crate::scenario::FlownDwell {
        min_dwell,
        hysteresis,
        source: dwell_source,
    } = crate::scenario::FlownDwell::of(&raw.planner, Some(&gains.dwell), "bluerov2", &raw.gains)?;
    let radius = raw.planner.arrival_radius_or(0.3)?;
    let zeno_window = raw.planner.zeno_window_or(60.0)?;
    let config = crate::scenario::sim_config(raw.dt, raw.t_end, raw.planner.max_switches.unwrap_or(DEFAULT_MAX_SWITCHES))?;
    let filters = super::claims::command_filters(&gains);
    limits::step_resolves(config.dt, filters.pose.iter().chain(&filters.velocity).map(|x| x.wn()))?;
    if let Propulsion::Thrusters(m) = params.propulsion {
        if m.is_dynamic() && config.dt > limits::MAX_STEP_PER_FILTER * m.time_constant {
            return Err(FieldError::new(
                "dt",
                format!(
                    "{} s does not resolve the propellers' lag (time constant {} s in {}): give dt <= {} s",
                    config.dt,
                    m.time_constant,
                    raw.vehicle,
                    limits::MAX_STEP_PER_FILTER * m.time_constant
                ),
            ));
        }
    }
    let start = angles("initial.pose_deg", raw.initial.pose.unwrap_or([0.0; 6]))?;
    limits::below_surface("initial.pose_deg[2]", start[2])?;
    let velocity = raw.initial.velocity.unwrap_or([0.0; 6]);
    for (k, x) in velocity.iter().enumerate() {
        let (max, unit) = if k < 3 {
            (limits::MAX_SPEED, "m/s")
        } else {
            (limits::MAX_RATE_DEG, "deg/s")
        };
        magnitude(&format!("initial.velocity_deg[{k}]"), *x, max, unit)?;
    }
    let integral = raw.initial.integral_errors.unwrap_or([0.0; 6]);
    for (k, x) in integral.iter().enumerate() {
        magnitude(
            &format!("initial.integral_errors[{k}]"),
            *x,
            limits::MAX_INTEGRAL_ERROR,
            "(its integral's unit)",
        )?;
    }
    if let Some(c) = raw.current {
        for (k, x) in c.iter().enumerate() {
            magnitude(&format!("current[{k}]"), *x, limits::MAX_CURRENT, "m/s")?;
        }
    }
    let plant_params = match raw.model_error {
        Some(f) => {
            let f = limits::between("model_error", f, limits::MODEL_ERROR_FACTOR, "(a factor)")?;
            params.drag_scaled(f)
        }
        None => params.clone(),
    };
    let controller = RovController {
        gains: super::claims::flown(&gains),
        filters,
        allocation_inverse: allocation_inverse(&params.allocation()).expect("checked by load_vehicle"),
        model: params,
        drop_backstepping: false,
        drop_integral: false,
    };
    let system = RovLoop {
        plant: RovPlant::new(plant_params),
        controller,
        current: raw.current,
        model_error: raw.model_error,
    };
    let segments = segments(&raw, start, radius)?;
    let mut initial = vec![0.0; DIM];
    initial[..6].copy_from_slice(&start);
    for k in 0..6 {
        initial[6 + k] = if k < 3 { velocity[k] } else { velocity[k] * DEG };
        initial[EI + k] = integral[k];
    }
    system.reset(&segments[0].mode, 0.0, &mut initial);
    system.settle_propellers(&segments[0].mode, &mut initial);
    raw.tolerances.validate("tolerances")?;
    let vehicle = files
        .read(&raw.vehicle)
        .and_then(|t| crate::kernel::gains::canonical_toml(&t))
        .map_err(|e| crate::scenario::in_file("vehicle", &raw.vehicle, e))?;
    let canonical = crate::kernel::gains::canonical_toml(&text).map_err(|e| crate::scenario::in_file("gains", &raw.gains, e))?;
    let start_v = {
        use crate::system::ClosedLoop;
        system.lyapunov(system.behavior_of(&segments[0].mode), &initial)
    };
    let mut notes = vec![dwell_source];
    notes.extend(
        super::claims::margins_note(&canonical, vehicle, start_v, raw.current.is_some() || raw.model_error.is_some())
            .map_err(|e| crate::scenario::in_file("gains", &raw.gains, e))?,
    );
    let mut header = raw.header("BlueROV2 mission", notes);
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

impl crate::vehicle::Faults for RovLoop {
    fn inject(m: &mut Mission<Self>, f: Fault) -> Result<(), FieldError> {
        let c = &mut m.system.controller;
        match f {
            Fault::DropBackstepping => c.drop_backstepping = true,
            Fault::DropIntegral => c.drop_integral = true,
            Fault::FlipRollSign => {
                // the controller inverts an allocation whose roll row has the wrong sign
                let mut b = c.model.allocation();
                for j in 0..8 {
                    b[(3, j)] = -b[(3, j)];
                }
                c.allocation_inverse = allocation_inverse(&b).expect("a row sign keeps the rank");
            }
            Fault::UnderestimatedDrag => c.model = c.model.drag_scaled(0.5),
            Fault::SkipFilterReset => m.planner.reset_on_switch = false,
            Fault::ZeroDwell => m.planner = zero_dwell(&m.planner)?,
            Fault::NavIgnoreGyroBias | Fault::NavFlipDvlBeam => return Err(crate::fault::no_navigation_filter(f)),
        }
        Ok(())
    }
}

/// The `zero-dwell` mutant: a planner that picks, from one position coordinate alone and
/// without memory, dwell or hysteresis, between a leg and the station keep at its end,
/// switching 1 % of the leg short of the end. Short of it the station pulls the vehicle on
/// to the leg's end; past it the leg, its reference started again at the leg's start, pulls
/// it back: both push the vehicle onto the guard, which chatters ever faster.
fn zero_dwell(plan: &Planner<RovMode>) -> Result<Planner<RovMode>, FieldError> {
    let line = |track: &RovMode, station: &RovMode| {
        let (RovMode::Track { leg, .. }, RovMode::Station { .. }) = (track, station) else {
            return None;
        };
        let (from, to) = (leg.from, leg.to);
        let run = |a: usize| (to[a] - from[a]).abs();
        let axis = (0..3).max_by(|&a, &b| run(a).total_cmp(&run(b)))?;
        (run(axis) > 0.5).then(|| Guard::midway(axis, ["x", "y", "z"][axis], to[axis] - 0.01 * (to[axis] - from[axis]), to[axis]))
    };
    plan.zero_dwell_between(line).ok_or_else(|| {
        FieldError::new(
            "faults",
            "zero-dwell needs a track leg longer than 0.5 m with a station segment right after it",
        )
    })
}
