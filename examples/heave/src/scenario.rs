//! The heave vehicle's scenario files: its vehicle file, its gains file and its mission
//! (segments that hold a depth or a heave speed), every field checked and named in errors.
//! A scenario is a `cfbs::vehicle::MissionFile`: `cfbs run` simulates it, runs every check
//! and writes its trace, report and figures.

use crate::closed_loop::{HeaveBehavior, HeaveMode, HeaveVehicle};
use crate::gains::HeaveGains;
use cfbs::fault::Fault;
use cfbs::filter::{CommandFilter, FilterLimits};
use cfbs::kernel::rational::to_f64;
use cfbs::outcome::judge::Metrics;
use cfbs::outcome::Tolerances;
use cfbs::planner::{Planner, Segment, SegmentEnd, Supervision};
use cfbs::report::figures::{lyapunov_panels, Columns, RobustSeries};
use cfbs::report::plot::{draw, Panel, Style};
use cfbs::report::OutputError;
use cfbs::scenario::{finite, from_toml, limits, positive, read_toml, FieldError, Files, RawPlanner};
use cfbs::sim::trace::Trace;
use cfbs::sim::Mission;
use cfbs::vehicle::schema::Header;
use cfbs::vehicle::{Faults, Figures, MissionFile, OwnChecks};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A heave scenario, ready to run.
pub type HeaveScenario = MissionFile<HeaveVehicle>;

/// The vehicle file: the plant and its command filters' bandwidths.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawVehicle {
    /// Mass with added mass (kg).
    pub mass: f64,
    /// Quadratic drag coefficient (N s^2 / m^2).
    pub drag: f64,
    /// Thruster limit (N).
    pub thrust_limit: f64,
    /// The depth command filter's natural frequency (rad/s).
    pub depth_filter_wn: f64,
    /// The speed command filter's natural frequency (rad/s).
    pub speed_filter_wn: f64,
}

/// What a segment holds.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum RawBehavior {
    /// B1: a depth (m).
    Depth,
    /// B2: a heave speed (m/s, down positive).
    Speed,
}

/// One `[[segment]]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawSegment {
    /// Which behavior.
    pub behavior: RawBehavior,
    /// Its target: a depth (m) or a speed (m/s).
    pub target: f64,
    /// How long it runs (s).
    pub duration: f64,
}

/// A scenario file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Raw {
    /// `"heave"`.
    pub example: String,
    /// Display name.
    #[serde(default)]
    pub name: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// Mission length (s).
    pub t_end: f64,
    /// Integration step (s).
    pub dt: f64,
    /// Faults to inject.
    #[serde(default)]
    pub faults: Vec<Fault>,
    /// The vehicle file, relative to the scenario's folder.
    pub vehicle: String,
    /// The gains file, relative to the scenario's folder.
    pub gains: String,
    /// The start depth (m).
    #[serde(default)]
    pub initial_depth: f64,
    /// Vertical current (m/s, down positive): a departure from the theorem's assumptions.
    #[serde(default)]
    pub current: f64,
    /// The controller's drag over the plant's (1: a perfect model).
    #[serde(default = "one")]
    pub model_drag_factor: f64,
    /// Planner settings (the dwell defaults to the gains file's certified one).
    #[serde(default)]
    pub planner: Option<RawPlanner>,
    /// The segments, in order.
    pub segment: Vec<RawSegment>,
}

fn one() -> f64 {
    1.0
}

/// Deepest target depth and fastest target speed a scenario may ask.
const MAX_DEPTH: f64 = 1e3;
const MAX_SPEED: f64 = 5.0;

/// The vehicle of a vehicle file, with gains `g`.
pub fn vehicle(v: &RawVehicle, g: &HeaveGains) -> Result<HeaveVehicle, FieldError> {
    let mass = limits::positive_at_most("vehicle.mass", v.mass, limits::MAX_MASS, "kg")?;
    let drag = limits::positive_at_most("vehicle.drag", v.drag, limits::MAX_DRAG, "N s^2/m^2")?;
    let thrust_limit = limits::positive_at_most("vehicle.thrust_limit", v.thrust_limit, limits::MAX_FORCE, "N")?;
    let filter = |field: &str, wn: f64| {
        let wn = limits::positive_at_most(field, wn, limits::MAX_OMEGA, "rad/s")?;
        CommandFilter::new(wn, 1.0, FilterLimits::NONE).map_err(|e| FieldError::new(field, e.to_string()))
    };
    let [k1, k2, ki, p2] = g.k.clone().map(|x| to_f64(&x));
    Ok(HeaveVehicle {
        mass,
        drag,
        model_drag: drag,
        thrust_limit,
        current: 0.0,
        k1,
        k2,
        ki,
        p2,
        z_filter: filter("vehicle.depth_filter_wn", v.depth_filter_wn)?,
        w_filter: filter("vehicle.speed_filter_wn", v.speed_filter_wn)?,
        drop_backstepping: false,
    })
}

/// Builds and checks a scenario, its vehicle and gains files from `files`.
pub fn build(raw: Raw, files: Files<'_>) -> Result<HeaveScenario, FieldError> {
    if raw.example != "heave" {
        return Err(FieldError::new(
            "example",
            format!("\"{}\": a heave scenario says \"heave\"", raw.example),
        ));
    }
    let rv: RawVehicle = read_toml(files, &raw.vehicle, "vehicle")?;
    let gains_text = files.read(&raw.gains).map_err(|e| FieldError::new("gains", e.reason))?;
    let g = HeaveGains::parse(&gains_text).map_err(|e| FieldError::new(format!("gains: {}", e.field), e.reason))?;
    let mut sys = vehicle(&rv, &g)?;
    sys.current = limits::magnitude("current", raw.current, limits::MAX_CURRENT, "m/s")?;
    let factor = limits::between("model_drag_factor", raw.model_drag_factor, limits::MODEL_ERROR_FACTOR, "")?;
    sys.model_drag = sys.drag * factor;
    if raw.segment.is_empty() {
        return Err(FieldError::new("segment", "give at least one segment"));
    }
    let mut segments = Vec::new();
    for (i, s) in raw.segment.iter().enumerate() {
        let mode = match s.behavior {
            RawBehavior::Depth => HeaveMode::Depth(limits::magnitude(&format!("segment[{i}].target"), s.target, MAX_DEPTH, "m")?),
            RawBehavior::Speed => HeaveMode::Speed(limits::magnitude(&format!("segment[{i}].target"), s.target, MAX_SPEED, "m/s")?),
        };
        let d = limits::positive_at_most(&format!("segment[{i}].duration"), s.duration, limits::MAX_TIME, "s")?;
        segments.push(Segment {
            mode,
            end: SegmentEnd::Duration(d),
        });
    }
    let planner = raw.planner.clone().unwrap_or_default();
    if planner.arrival_radius.is_some() {
        return Err(FieldError::new(
            "planner.arrival_radius",
            "the heave vehicle's segments end on time, not on arrival",
        ));
    }
    let certified = (to_f64(&g.dwell.min_dwell), to_f64(&g.dwell.hysteresis));
    let min_dwell = match planner.min_dwell {
        Some(d) => limits::nonnegative_at_most("planner.min_dwell", d, limits::MAX_TIME, "s")?,
        None => certified.0,
    };
    let hysteresis = finite("planner.hysteresis", planner.hysteresis.unwrap_or(certified.1))?;
    let zeno_window = planner.zeno_window_or(20.0)?;
    let config = cfbs::scenario::sim_config(raw.dt, raw.t_end, planner.max_switches.unwrap_or(1000))?;
    let z0 = limits::magnitude("initial_depth", raw.initial_depth, MAX_DEPTH, "m")?;
    let mission = Mission {
        system: sys,
        planner: Planner {
            segments,
            min_dwell,
            hysteresis,
            reset_on_switch: true,
            supervision: Supervision::Sequence,
        },
        initial: vec![z0, 0.0, 0.0, z0, 0.0, 0.0, 0.0, 0.0],
        config,
        required_dwell: positive("planner.min_dwell", certified.0)?,
        zeno_window,
    };
    let header = Header {
        name: raw.name.clone().unwrap_or_else(|| "heave mission".into()),
        description: raw.description.clone().unwrap_or_default(),
        faults: raw.faults.clone(),
        notes: vec![format!("dwell {min_dwell} s (the gains file certifies {} s)", certified.0)],
        tolerances: Tolerances::default(),
    };
    MissionFile::checked(header, mission)
}

/// Reads scenario `text`, its files from `files`.
pub fn parse(text: &str, files: Files<'_>) -> Result<HeaveScenario, FieldError> {
    build(from_toml(text)?, files)
}

impl Faults for HeaveVehicle {
    fn inject(m: &mut Mission<Self>, f: Fault) -> Result<(), FieldError> {
        match f {
            Fault::DropBackstepping => m.system.drop_backstepping = true,
            Fault::SkipFilterReset => m.planner.reset_on_switch = false,
            other => {
                return Err(FieldError::new(
                    "faults",
                    format!("{other}: the heave vehicle takes drop-backstepping and skip-filter-reset"),
                ))
            }
        }
        Ok(())
    }
}

impl Metrics for HeaveVehicle {}

impl OwnChecks for HeaveVehicle {}

impl Figures for HeaveVehicle {
    fn figures(dir: &Path, m: &Mission<Self>, trace: &Trace, robust: &RobustSeries) -> Result<Vec<String>, OutputError> {
        let c = Columns::new(m, trace);
        let panels = [
            Panel {
                title: "Depth, its filtered command".into(),
                y_label: "z (m)".into(),
                series: vec![
                    c.series("z", c.get("z"), Style::Actual),
                    c.series("z_c (filtered)", c.only_in("z_c", HeaveBehavior::Depth), Style::Filtered),
                ],
            },
            Panel {
                title: "Heave speed, its filtered command".into(),
                y_label: "w (m/s)".into(),
                series: vec![
                    c.series("w", c.get("w"), Style::Actual),
                    c.series("w_c (filtered)", c.get("w_c"), Style::Filtered),
                ],
            },
        ];
        draw(&dir.join("heave_states.png"), "Heave vehicle", "time (s)", &panels, &c.marks)?;
        draw(
            &dir.join("heave_lyapunov.png"),
            "Lyapunov functions",
            "time (s)",
            &lyapunov_panels(&c, trace, robust),
            &c.marks,
        )?;
        c.all_found("heave_states.png, heave_lyapunov.png")?;
        Ok(vec!["heave_states.png".into(), "heave_lyapunov.png".into()])
    }
}
