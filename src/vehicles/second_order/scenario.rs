//! The second-order example's scenario format (ch. 2). See `docs/SCENARIOS.md`.

use super::controller::second_order_gains;
use crate::derivations::second_order::{RawSoB1, RawSoB2};
use crate::fault::Fault;
use crate::planner::signal::Signal;
use crate::planner::{Guard, Planner, Segment, SegmentEnd, Supervision};
use crate::poly::Poly;
use crate::scenario::limits::{self, magnitude};
use crate::scenario::{finite, nonnegative, positive, FieldError, RawPlanner, DEFAULT_MAX_SWITCHES};
use crate::sim::Mission;
use crate::system::ClosedLoop;
use crate::vehicles::second_order::closed_loop::{SecondOrderLoop, SecondOrderMode};
use crate::vehicles::second_order::controller::SecondOrderController;
use crate::vehicles::second_order::plant::SecondOrderPlant;
use serde::Deserialize;

crate::vehicle::schema::scenario_schema! {
    /// The file's fields, as written.
    pub struct Raw {
        plant: RawPlant,
        #[serde(default)]
        model: Option<RawModel>,
        #[serde(default)]
        initial: RawInitial,
        b1: RawSoB1,
        b2: RawSoB2,
        #[serde(default)]
        planner: RawPlanner,
        segment: Vec<RawSegment>
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlant {
    f1: String,
    f2: String,
    #[serde(default)]
    model_error: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawModel {
    f1: String,
    f2: String,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    #[serde(default)]
    x1: f64,
    #[serde(default)]
    x2: f64,
    #[serde(default)]
    e: f64,
}

crate::vehicle::schema::segment_schema! {
    struct RawSegment {
        #[serde(default)]
        until: Option<RawGuard>,
        #[serde(default)]
        x1c: Option<Signal>,
        #[serde(default)]
        x2c: Option<Signal>,
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGuard {
    state: String,
    #[serde(default)]
    above: Option<f64>,
    #[serde(default)]
    below: Option<f64>,
}

/// A checked second-order scenario.
pub type SecondOrderScenario = crate::vehicle::MissionFile<SecondOrderLoop>;

impl crate::vehicle::Faults for SecondOrderLoop {
    fn inject(m: &mut Mission<Self>, f: Fault) -> Result<(), FieldError> {
        match f {
            Fault::DropBackstepping => m.system.controller.drop_backstepping = true,
            Fault::DropIntegral => m.system.controller.drop_integral = true,
            Fault::SkipFilterReset => m.planner.reset_on_switch = false,
            Fault::ZeroDwell => m.planner = zero_dwell(&m.planner)?,
            Fault::FlipRollSign => {
                return Err(FieldError::new(
                    "faults",
                    "flip-roll-sign applies to the AUV's thrust allocation only",
                ))
            }
            Fault::UnderestimatedDrag => return Err(FieldError::new("faults", "underestimated-drag applies to the AUV's model only")),
            Fault::NavIgnoreGyroBias | Fault::NavFlipDvlBeam => return Err(crate::fault::no_navigation_filter(f)),
        }
        Ok(())
    }
}

/// The `zero-dwell` mutant: a memoryless planner that runs the first B1 segment where
/// `x1 >= x1c_o(t)` and the first B2 segment elsewhere, with no dwell and no hysteresis.
fn zero_dwell(plan: &Planner<SecondOrderMode>) -> Result<Planner<SecondOrderMode>, FieldError> {
    let b1 = plan.segments.iter().enumerate().find_map(|(k, s)| match &s.mode {
        SecondOrderMode::B1 { x1c } => Some((k, x1c.clone())),
        SecondOrderMode::B2 { .. } => None,
    });
    let b2 = plan.segments.iter().position(|s| matches!(s.mode, SecondOrderMode::B2 { .. }));
    let (Some((high, x1c)), Some(low)) = (b1, b2) else {
        return Err(FieldError::new(
            "faults",
            "zero-dwell needs a mission with both a B1 and a B2 segment",
        ));
    };
    let guard = Guard::Threshold {
        state: 0,
        state_name: "x1".into(),
        threshold: x1c,
        rising: true,
    };
    Ok(plan.zero_dwell_mutant(guard, high, low))
}

/// The most terms a plant or model polynomial may have: the simulator evaluates it (and
/// the checks differentiate it) at every step, so its size bounds the run's work.
pub const MAX_PLANT_TERMS: usize = 200;

fn poly(field: &str, text: &str, vars: &[&str]) -> Result<Poly, FieldError> {
    let p = Poly::parse(text, vars).map_err(|e| FieldError::new(field, format!("\"{text}\": {e}")))?;
    if p.terms().len() > MAX_PLANT_TERMS {
        return Err(FieldError::new(
            field,
            format!("expands to {} terms; a plant model has at most {MAX_PLANT_TERMS}", p.terms().len()),
        ));
    }
    Ok(p)
}

/// Checks every field and builds the scenario.
pub fn build(raw: Raw) -> Result<SecondOrderScenario, FieldError> {
    debug_assert_eq!(raw.example, "second-order");
    let f1 = poly("plant.f1", &raw.plant.f1, &["x1"])?;
    let f2 = poly("plant.f2", &raw.plant.f2, &["x1", "x2"])?;
    let (m1, m2) = match &raw.model {
        Some(m) => (poly("model.f1", &m.f1, &["x1"])?, poly("model.f2", &m.f2, &["x1", "x2"])?),
        None => (f1.clone(), f2.clone()),
    };
    let model_error = magnitude("plant.model_error", raw.plant.model_error, limits::MAX_ABSTRACT, "(no unit)")?;
    let (b1, b2) = second_order_gains(&raw.b1, &raw.b2, "")?;
    let system = SecondOrderLoop {
        plant: SecondOrderPlant { f1, f2, model_error },
        controller: SecondOrderController {
            f1: m1,
            f2: m2,
            b1,
            b2,
            drop_backstepping: false,
            drop_integral: false,
        },
    };
    let names = system.state_names();
    let config = crate::scenario::sim_config(raw.dt, raw.t_end, raw.planner.max_switches.unwrap_or(DEFAULT_MAX_SWITCHES))?;
    let c = &system.controller;
    limits::step_resolves(config.dt, [&c.b1.x1c_filter, &c.b1.x2c_filter, &c.b2.x2c_filter].map(|x| x.wn()))?;
    let min_dwell = nonnegative(
        "planner.min_dwell",
        raw.planner
            .min_dwell
            .ok_or_else(|| FieldError::new("planner.min_dwell", "missing: a second-order mission states its dwell"))?,
    )?;
    let hysteresis = nonnegative("planner.hysteresis", raw.planner.hysteresis.unwrap_or(0.0))?;
    let zeno_window = positive("planner.zeno_window", raw.planner.zeno_window.unwrap_or(10.0))?;
    if raw.planner.arrival_radius.is_some() {
        return Err(FieldError::new(
            "planner.arrival_radius",
            "only AUV missions have waypoint arrival guards",
        ));
    }
    if min_dwell == 0.0 {
        return Err(FieldError::new(
            "planner.min_dwell",
            "must be > 0: without a minimum dwell Zeno switching is not excluded",
        ));
    }
    if raw.segment.is_empty() {
        return Err(FieldError::new("segment", "a mission needs at least one [[segment]]"));
    }
    let mut segments = Vec::new();
    for (k, s) in raw.segment.iter().enumerate() {
        segments.push(segment(s, &names).map_err(|e| e.within(&format!("segment[{k}]")))?);
    }
    let mut initial = vec![0.0; names.len()];
    initial[0] = magnitude("initial.x1", raw.initial.x1, limits::MAX_ABSTRACT, "(no unit)")?;
    initial[1] = magnitude("initial.x2", raw.initial.x2, limits::MAX_ABSTRACT, "(no unit)")?;
    initial[2] = magnitude("initial.e", raw.initial.e, limits::MAX_ABSTRACT, "(no unit)")?;
    let planner = Planner {
        segments,
        min_dwell,
        hysteresis,
        reset_on_switch: true,
        supervision: Supervision::Sequence,
    };
    let header = raw.header("second-order mission", Vec::new());
    let mission = Mission {
        system,
        planner,
        initial,
        config,
        required_dwell: min_dwell,
        zeno_window,
    };
    crate::vehicle::MissionFile::checked(header, mission)
}

fn segment(s: &RawSegment, names: &[String]) -> Result<Segment<SecondOrderMode>, FieldError> {
    let signal = |name: &str, sig: &Option<Signal>| -> Result<Signal, FieldError> {
        let sig = sig
            .clone()
            .ok_or_else(|| FieldError::new(name, format!("behavior {} needs the command {name}", s.behavior)))?;
        sig.validate().map_err(|e| e.within(name))?;
        limits::signal(name, &sig, 1.0, limits::MAX_ABSTRACT, "(no unit)")?;
        Ok(sig)
    };
    let mode = match s.behavior.as_str() {
        "B1" => {
            if s.x2c.is_some() {
                return Err(FieldError::new("x2c", "B1 computes x2c_o itself (2.6); give x1c"));
            }
            SecondOrderMode::B1 {
                x1c: signal("x1c", &s.x1c)?,
            }
        }
        "B2" => {
            if s.x1c.is_some() {
                return Err(FieldError::new("x1c", "B2 does not control x1; give x2c"));
            }
            SecondOrderMode::B2 {
                x2c: signal("x2c", &s.x2c)?,
            }
        }
        other => {
            return Err(FieldError::new(
                "behavior",
                format!("unknown behavior \"{other}\" (expected \"B1\" or \"B2\")"),
            ))
        }
    };
    let end = match (&s.duration, &s.until) {
        (Some(d), None) => SegmentEnd::Duration(positive("duration", *d)?),
        (None, Some(g)) => SegmentEnd::Guard(guard(g, names).map_err(|e| e.within("until"))?),
        (None, None) => return Err(FieldError::new("duration", "give a duration or an until guard")),
        (Some(_), Some(_)) => return Err(FieldError::new("until", "give a duration or an until guard, not both")),
    };
    Ok(Segment { mode, end })
}

fn guard(g: &RawGuard, names: &[String]) -> Result<Guard, FieldError> {
    let state = names.iter().position(|n| *n == g.state).ok_or_else(|| {
        FieldError::new(
            "state",
            format!("unknown state \"{}\" (expected one of {})", g.state, names.join(", ")),
        )
    })?;
    let (value, rising) = match (g.above, g.below) {
        (Some(v), None) => (finite("above", v)?, true),
        (None, Some(v)) => (finite("below", v)?, false),
        _ => return Err(FieldError::new("above", "give exactly one of above, below")),
    };
    Ok(Guard::Threshold {
        state,
        state_name: g.state.clone(),
        threshold: Signal::Constant { value },
        rising,
    })
}
