//! One mission of a campaign, drawn from `(seed, index)` alone: ChaCha8 seeded with the
//! campaign's seed, on stream `index`, read in a fixed order. A draw becomes an ordinary
//! scenario file (with its vehicle and scaled gains beside it), so that `cfbs run`
//! reproduces any mission of a campaign.

use super::spec::Spec;
use crate::campaign::common::{invalid_draw, mission_rng, round9, scenario_file, uniform, Range};
use crate::fault::Fault;
use crate::scenario::{self, FieldError, Files, RawPlanner, ScenarioError};
use crate::vehicles::auv::scenario::{Raw, RawCurrent, RawEnvironment, RawInitial, RawNoise, RawSegment, Value as RawValue};
use crate::vehicles::auv::surface::Surface;
use rand::RngExt;
use std::collections::BTreeMap;
use std::path::Path;
use toml::{Table, Value};

/// A drawn segment.
#[derive(Clone, Debug, PartialEq)]
pub enum Leg {
    /// B1 to a waypoint `(north, east, depth)` at a speed, with roll and pitch commands (deg).
    B1 {
        /// Waypoint (m).
        to: [f64; 3],
        /// Speed (m/s).
        speed: f64,
        /// Roll and pitch (deg).
        attitude: [f64; 2],
    },
    /// B2: for `hold` s, hold a depth and attitude.
    B2 {
        /// Duration (s).
        hold: f64,
        /// Depth (m).
        depth: f64,
        /// Roll, pitch, yaw (deg).
        attitude: [f64; 3],
    },
    /// B3: follow the campaign's surface at a standoff to a waypoint `(north, east)`.
    B3 {
        /// Waypoint (m).
        to: [f64; 2],
        /// Speed (m/s).
        speed: f64,
        /// Standoff (m).
        standoff: f64,
    },
}

/// One drawn mission.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw {
    /// Its index in the campaign.
    pub index: u64,
    /// Start north, east, depth (m) and heading (deg).
    pub start: [f64; 4],
    /// Initial integral errors.
    pub integral_errors: [f64; 5],
    /// Factor on the feedback gains.
    pub gain_scale: f64,
    /// The segments.
    pub legs: Vec<Leg>,
    /// Constant current north, east (m/s), if any.
    pub current: Option<[f64; 2]>,
    /// Whether the measurements are noisy.
    pub noise: bool,
    /// Plant drag and buoyancy factor against the model, if any.
    pub model_error: Option<f64>,
    /// Thrust limit (%).
    pub thrust_limit: f64,
}

impl Draw {
    /// Mission `index` of `spec`.
    pub fn new(spec: &Spec, index: u64) -> Draw {
        let mut rng = mission_rng(spec.common.seed, index);
        let l = &spec.legs;
        let i = &spec.initial;
        let start = [
            uniform(&mut rng, i.north),
            uniform(&mut rng, i.east),
            uniform(&mut rng, i.depth),
            uniform(&mut rng, i.yaw),
        ];
        let mut integral_errors = [0.0; 5];
        for (e, x) in integral_errors.iter_mut().zip(i.integral_errors) {
            *e = uniform(&mut rng, Range { lo: -x, hi: x });
        }
        let gain_scale = spec.common.gain_scales[rng.random_range(0..spec.common.gain_scales.len())];
        let count = rng.random_range(l.count[0]..=l.count[1]);
        let legs = (0..count)
            .map(|_| {
                let pick = rng.random::<f64>() * (l.b1 + l.b2 + l.b3);
                if pick >= l.b1 + l.b2 {
                    Leg::B3 {
                        to: [uniform(&mut rng, l.north), uniform(&mut rng, l.east)],
                        speed: uniform(&mut rng, l.speed),
                        standoff: l.standoff.map_or(1.0, |r| uniform(&mut rng, r)),
                    }
                } else if pick < l.b1 {
                    Leg::B1 {
                        to: [uniform(&mut rng, l.north), uniform(&mut rng, l.east), uniform(&mut rng, l.depth)],
                        speed: uniform(&mut rng, l.speed),
                        attitude: [uniform(&mut rng, l.attitude), uniform(&mut rng, l.attitude)],
                    }
                } else {
                    Leg::B2 {
                        depth: uniform(&mut rng, l.depth),
                        attitude: [
                            uniform(&mut rng, l.attitude),
                            uniform(&mut rng, l.attitude),
                            uniform(&mut rng, l.yaw),
                        ],
                        hold: uniform(&mut rng, l.hold),
                    }
                }
            })
            .collect();
        let e = &spec.environment;
        // each departure's draws are made whether or not it occurs, so that changing one
        // probability does not shift the others' values
        let current_on = rng.random::<f64>() < e.current;
        let speed = e.current_speed.map_or(0.0, |r| uniform(&mut rng, r));
        let heading = uniform(&mut rng, Range { lo: 0.0, hi: 360.0 }).to_radians();
        let current = current_on.then(|| [speed * libm::cos(heading), speed * libm::sin(heading)]);
        let noise = rng.random::<f64>() < e.noise;
        let model_on = rng.random::<f64>() < e.model_error;
        let factor = e.model_error_factor.map_or(1.0, |r| uniform(&mut rng, r));
        let model_error = model_on.then_some(factor);
        let thrust_limit = e.thrust_limit.map_or(100.0, |r| uniform(&mut rng, r));
        Draw {
            index,
            start,
            integral_errors,
            gain_scale,
            legs,
            current,
            noise,
            model_error,
            thrust_limit,
        }
        .rounded()
    }

    /// Every value rounded as a file writes it ([`round9`]).
    fn rounded(mut self) -> Draw {
        let r = |xs: &mut [f64]| xs.iter_mut().for_each(|x| *x = round9(*x));
        r(&mut self.start);
        r(&mut self.integral_errors);
        for leg in &mut self.legs {
            match leg {
                Leg::B1 { to, speed, attitude } => {
                    r(to);
                    r(attitude);
                    *speed = round9(*speed);
                }
                Leg::B2 { depth, attitude, hold } => {
                    r(attitude);
                    *depth = round9(*depth);
                    *hold = round9(*hold);
                }
                Leg::B3 { to, speed, standoff } => {
                    r(to);
                    *speed = round9(*speed);
                    *standoff = round9(*standoff);
                }
            }
        }
        if let Some(c) = &mut self.current {
            r(c);
        }
        self.model_error = self.model_error.map(round9);
        self.thrust_limit = round9(self.thrust_limit);
        self
    }

    /// The mission with `faults` as its scenario file's schema (its vehicle is
    /// `vehicle.toml`, its gains `gains.toml` beside it).
    pub fn raw(&self, spec: &Spec, faults: &[Fault]) -> Result<Raw, FieldError> {
        let planner: RawPlanner = scenario::from_table(spec.common.planner.clone(), "planner")?;
        let e = &spec.environment;
        let seed = self.index % (1 << 62);
        let environment = RawEnvironment {
            current: self.current.map(|[n, east]| RawCurrent {
                constant: [n, east, 0.0],
                tau: e.current_tau,
                sigma: if e.current_tau.is_some() { e.current_sigma } else { 0.0 },
                period: 0.1,
                seed,
            }),
            noise: e.noise_levels.filter(|_| self.noise).map(|n| RawNoise {
                position: n.position,
                attitude: n.attitude,
                velocity: n.velocity,
                rate: n.rate,
                period: 0.1,
                seed: seed + 1,
            }),
            model_error: self.model_error,
        };
        let numbers = |xs: &[f64]| Some(xs.iter().map(|&x| RawValue::Number(x)).collect());
        let segment = self
            .legs
            .iter()
            .map(|leg| {
                let mut s = RawSegment {
                    behavior: String::new(),
                    duration: None,
                    to: None,
                    speed: None,
                    depth: None,
                    attitude: None,
                    reverse: false,
                    standoff: None,
                    surface: None,
                    sensing: None,
                };
                match leg {
                    Leg::B1 { to, speed, attitude } => {
                        s.behavior = "B1".into();
                        (s.to, s.speed, s.attitude) = (Some(to.to_vec()), Some(RawValue::Number(*speed)), numbers(attitude));
                    }
                    Leg::B2 { depth, attitude, hold } => {
                        s.behavior = "B2".into();
                        (s.duration, s.depth, s.attitude) = (Some(*hold), Some(RawValue::Number(*depth)), numbers(attitude));
                    }
                    Leg::B3 { to, speed, standoff } => {
                        s.behavior = "B3".into();
                        (s.to, s.speed) = (Some(to.to_vec()), Some(RawValue::Number(*speed)));
                        (s.standoff, s.surface) = (Some(*standoff), Some(SURFACE.into()));
                    }
                }
                s
            })
            .collect();
        let mut surfaces = BTreeMap::new();
        if let (Some(surface), true) = (&spec.surface, self.legs.iter().any(|l| matches!(l, Leg::B3 { .. }))) {
            let s: Surface = scenario::from_table(surface.clone(), &format!("surfaces.{SURFACE}"))?;
            surfaces.insert(SURFACE.to_string(), s);
        }
        Ok(Raw {
            example: "auv".into(),
            name: Some(format!("{} mission {}", spec.common.name, self.index)),
            description: None,
            t_end: spec.common.t_end,
            dt: spec.common.dt,
            faults: faults.to_vec(),
            vehicle: "vehicle.toml".into(),
            gains: "gains.toml".into(),
            thrust_limit: self.thrust_limit,
            initial: RawInitial {
                position: [self.start[0], self.start[1], self.start[2]],
                attitude: [0.0, 0.0, self.start[3]],
                velocity: [0.0; 3],
                rates: [0.0; 3],
                integral_errors: self.integral_errors,
            },
            planner,
            environment,
            surfaces,
            navigation: None,
            tolerances: spec.common.tolerances.clone(),
            segment,
        })
    }

    /// The scenario file with `faults` ([`Draw::raw`]), each line of `header` as a comment
    /// on top.
    pub fn scenario_text(&self, spec: &Spec, faults: &[Fault], header: &str) -> String {
        scenario_file(header, self.raw(spec, faults))
    }

    /// The gains file: the campaign's, with every feedback gain `k_*` (in `[auv]` and its
    /// per-behavior tables) times the draw's factor.
    pub fn gains_text(&self, spec: &Spec) -> Result<String, ScenarioError> {
        if self.gain_scale == 1.0 {
            return Ok(spec.common.gains.clone());
        }
        let err = |reason: String| ScenarioError {
            file: "gains.toml".into(),
            field: "auv".into(),
            reason,
        };
        let mut t: Table = spec
            .common
            .gains
            .parse()
            .map_err(|e: toml::de::Error| err(e.message().to_string()))?;
        let auv = t
            .get_mut("auv")
            .and_then(Value::as_table_mut)
            .ok_or_else(|| err("no [auv] table".into()))?;
        scale_gains(auv, self.gain_scale);
        for b in ["b1", "b2", "b3"] {
            if let Some(sub) = auv.get_mut(b).and_then(Value::as_table_mut) {
                scale_gains(sub, self.gain_scale);
            }
        }
        Ok(toml::to_string(&t).expect("a parsed table serializes"))
    }

    /// The files the scenario reads, by name.
    pub fn files(&self, spec: &Spec) -> Result<Vec<(String, String)>, ScenarioError> {
        Ok(vec![
            ("vehicle.toml".to_string(), spec.common.vehicle.clone()),
            ("gains.toml".to_string(), self.gains_text(spec)?),
        ])
    }

    /// The mission with `faults`, as a parsed scenario.
    pub fn scenario(&self, spec: &Spec, faults: &[Fault]) -> Result<crate::vehicles::auv::scenario::AuvScenario, ScenarioError> {
        let files = self.files(spec)?;
        let file = format!("mission-{}.toml", self.index);
        let at = |e: scenario::FieldError| ScenarioError {
            file: file.clone(),
            field: e.field,
            reason: e.reason,
        };
        crate::vehicles::auv::scenario::build(self.raw(spec, faults).map_err(at)?, Files::Memory(&files)).map_err(at)
    }

    /// This mission with its first leg replaced by a B3 leg (to check the surface table).
    pub fn with_b3_leg(mut self, spec: &Spec) -> Draw {
        let l = &spec.legs;
        let leg = Leg::B3 {
            to: [l.north.lo, l.east.lo],
            speed: l.speed.hi,
            standoff: l.standoff.map_or(1.0, |r| r.lo),
        };
        match self.legs.first_mut() {
            Some(first) => *first = leg,
            None => self.legs.push(leg),
        }
        self
    }

    /// Simpler missions than this one, simplest change first: one segment fewer, a
    /// departure fewer, values rounded or zeroed. The shrinker keeps the first that still
    /// fails the same way. The gains are the controller under test, not the mission: every
    /// simpler mission keeps them, so the shrunk file flies the folder's `gains.toml`.
    pub fn simpler(&self) -> Vec<Draw> {
        let mut out = Vec::new();
        if self.legs.len() > 1 {
            for i in (0..self.legs.len()).rev() {
                let mut d = self.clone();
                d.legs.remove(i);
                out.push(d);
            }
        }
        let mut push = |change: &dyn Fn(&mut Draw)| {
            let mut d = self.clone();
            change(&mut d);
            if d != *self {
                out.push(d);
            }
        };
        push(&|d| d.current = None);
        push(&|d| d.noise = false);
        push(&|d| d.model_error = None);
        push(&|d| d.thrust_limit = 100.0);
        push(&|d| d.start = [0.0, 0.0, d.start[2].round(), 0.0]);
        push(&|d| d.integral_errors = d.integral_errors.map(|e| (e * 100.0).round() / 100.0));
        for i in 0..self.legs.len() {
            push(&|d| match &mut d.legs[i] {
                Leg::B1 { attitude, .. } => *attitude = [0.0, 0.0],
                Leg::B2 { attitude, .. } => *attitude = [0.0, 0.0, attitude[2].round()],
                Leg::B3 { standoff, .. } => *standoff = standoff.round().max(1.0),
            });
            push(&|d| match &mut d.legs[i] {
                Leg::B1 { to, speed, .. } => {
                    *to = to.map(f64::round);
                    *speed = (*speed * 10.0).round().max(1.0) / 10.0;
                }
                Leg::B2 { depth, hold, .. } => {
                    *depth = depth.round();
                    *hold = hold.round().max(1.0);
                }
                Leg::B3 { to, speed, .. } => {
                    *to = to.map(f64::round);
                    *speed = (*speed * 10.0).round().max(1.0) / 10.0;
                }
            });
        }
        push(&|d| d.current = d.current.map(|c| c.map(|x| (x * 100.0).round() / 100.0)));
        push(&|d| d.model_error = d.model_error.map(|m| (m * 10.0).round() / 10.0));
        push(&|d| d.thrust_limit = d.thrust_limit.round());
        out
    }
}

/// The name the campaign's surface has in its missions' files.
const SURFACE: &str = "surface";

fn scale_gains(t: &mut Table, factor: f64) {
    for (k, v) in t.iter_mut() {
        if !k.starts_with("k_") {
            continue;
        }
        match v {
            Value::Float(x) => *x *= factor,
            Value::Integer(i) => *v = Value::Float(*i as f64 * factor),
            Value::Array(a) => {
                for x in a.iter_mut() {
                    match x {
                        Value::Float(y) => *y *= factor,
                        Value::Integer(i) => *x = Value::Float(*i as f64 * factor),
                        _ => {}
                    }
                }
            }
            _ => {}
        }
    }
}

impl Spec {
    /// Reads the campaign at `path` (its vehicle and gains relative to its folder).
    pub fn load(path: &Path) -> Result<Spec, FieldError> {
        let text = crate::input::read_text(path)
            .map_err(|e| FieldError::new("(file)", format!("cannot read the campaign {}: {e}", path.display())))?;
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        Spec::parse(&text, Files::Folder(dir))
    }

    /// Parses campaign `text`, reading its vehicle and gains from `files`.
    pub fn parse(text: &str, files: Files<'_>) -> Result<Spec, FieldError> {
        let spec = Spec::fields(text, files)?;
        // every mission of the campaign parses as a scenario if the first does: the draws
        // differ only in values the ranges above keep valid
        let probe = |d: Draw| {
            d.scenario(&spec, &spec.common.faults)
                .map(|_| ())
                .map_err(|e| invalid_draw(d.index, e))
        };
        probe(Draw::new(&spec, 0))?;
        if spec.legs.b3 > 0.0 {
            // the surface table, through a mission with a B3 leg whatever mission 0 drew
            probe(Draw::new(&spec, 0).with_b3_leg(&spec))?;
        }
        Ok(spec)
    }
}

impl crate::campaign::Generator for Spec {
    type Draw = Draw;
    type Loop = crate::vehicles::auv::closed_loop::AuvLoop;

    fn common(&self) -> &crate::campaign::common::Common {
        &self.common
    }

    fn draw(&self, index: u64) -> Draw {
        Draw::new(self, index)
    }

    fn index(draw: &Draw) -> u64 {
        draw.index
    }

    fn build(&self, draw: &Draw, faults: &[Fault]) -> Result<crate::sim::Mission<Self::Loop>, ScenarioError> {
        let s = draw.scenario(self, faults)?;
        s.with_faults(faults).map_err(|e| ScenarioError {
            file: format!("mission-{}.toml", draw.index),
            field: e.field,
            reason: e.reason,
        })
    }

    fn simpler(&self, draw: &Draw) -> Vec<Draw> {
        draw.simpler()
    }

    fn scenario_text(&self, draw: &Draw, faults: &[Fault], header: &str) -> String {
        draw.scenario_text(self, faults, header)
    }

    fn files(&self, draw: &Draw) -> Result<Vec<(String, String)>, ScenarioError> {
        draw.files(self)
    }
}
