//! BlueROV2 campaign files (`example = "bluerov2"`, docs/CAMPAIGNS.md): lawn-mower-like
//! missions drawn at random, station keeps and tracked 3-D legs, with gain factors, a
//! current and a model error. Mission `i` is drawn from `(seed, i)` alone (ChaCha8 on
//! stream `i`) and written as an ordinary BlueROV2 scenario file.

use super::claims::SYSTEM;
use super::closed_loop::RovLoop;
use super::scenario::{Raw as RawScenario, RawInitial, RawSegment, RovScenario};
use crate::campaign::common::{invalid_draw, leg_count, mission_rng, round9, scenario_file, uniform, within, Common, Range, Tables};
use crate::campaign::Generator;
use crate::fault::Fault;
use crate::scenario::{limits, nonnegative, FieldError, Files, RawPlanner, ScenarioError};
use crate::sim::Mission;
use rand::RngExt;
use serde::Deserialize;
use toml::{Table, Value};

/// `[legs]`: how many segments, which behavior, and the ranges of their values.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Legs {
    /// `[lo, hi]` segments after the first station keep.
    pub count: [u32; 2],
    /// Relative weight of a station keep.
    pub station: f64,
    /// Relative weight of a tracked leg.
    pub track: f64,
    /// North (m).
    pub x: Range,
    /// East (m).
    pub y: Range,
    /// Depth (m).
    pub z: Range,
    /// Speed along a leg (m/s).
    pub speed: Range,
    /// Station keeping time (s).
    pub hold: Range,
    /// Heading of a station keep (deg).
    #[serde(rename = "yaw_deg", alias = "yaw")]
    pub yaw: Range,
}

/// `[initial]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// North, east, depth (m) and heading (deg) of the start.
    pub x: Range,
    /// East (m).
    pub y: Range,
    /// Depth (m).
    pub z: Range,
    /// Heading (deg).
    #[serde(rename = "yaw_deg", alias = "yaw")]
    pub yaw: Range,
    /// Largest `|e_k|` of each integral error at the start.
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub integral_errors: [f64; 6],
}

crate::campaign::common::environment_schema! {
    /// `[environment]`: the probability of each departure and the range of its size (the
    /// model error is a factor on the plant's drag).
    pub struct Environment {}
}

type Raw = Tables<Legs, Initial, Environment>;

/// A checked BlueROV2 campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct RovCampaign {
    /// The settings every campaign file has.
    pub common: Common,
    /// Segment distributions.
    pub legs: Legs,
    /// Start distributions.
    pub initial: Initial,
    /// Departure distributions.
    pub environment: Environment,
}

/// A drawn segment.
#[derive(Clone, Debug, PartialEq)]
pub enum Leg {
    /// Hold `[x, y, z]` at heading `yaw` (deg) for `hold` s.
    Station {
        /// Position (m).
        at: [f64; 3],
        /// Heading (deg).
        yaw: f64,
        /// Time (s).
        hold: f64,
    },
    /// Track a leg to `to` at `speed`.
    Track {
        /// End (m).
        to: [f64; 3],
        /// Speed (m/s).
        speed: f64,
    },
}

/// One drawn mission.
#[derive(Clone, Debug, PartialEq)]
pub struct RovDraw {
    /// Its index.
    pub index: u64,
    /// Start `[x, y, z, yaw (deg)]`.
    pub start: [f64; 4],
    /// Integral errors at the start.
    pub integral_errors: [f64; 6],
    /// Factor on `k1`, `k2`.
    pub gain_scale: f64,
    /// The segments after the first station keep (which holds the start).
    pub legs: Vec<Leg>,
    /// A horizontal current (m/s), if any.
    pub current: Option<[f64; 2]>,
    /// The plant's drag factor, if any.
    pub model_error: Option<f64>,
}

impl RovCampaign {
    /// Parses campaign `text`, reading its vehicle and gains from `files`, every field
    /// checked; mission 0 is built as a scenario before anything runs.
    pub fn parse(text: &str, files: Files<'_>) -> Result<Self, FieldError> {
        let (common, raw): (Common, Raw) = Common::read(text, files, "bluerov2")?;
        leg_count(raw.legs.count)?;
        if raw.surface.is_some() {
            return Err(FieldError::new(
                "surface",
                "a BlueROV2 campaign follows no surface (its behaviors are station keeping and tracking)",
            ));
        }
        limits::nonnegative_at_most("legs.station", raw.legs.station, limits::MAX_WEIGHT, "(relative)")?;
        limits::nonnegative_at_most("legs.track", raw.legs.track, limits::MAX_WEIGHT, "(relative)")?;
        if raw.legs.station + raw.legs.track <= 0.0 {
            return Err(FieldError::new("legs.station", "legs.station and legs.track cannot both be 0"));
        }
        within("legs.z", raw.legs.z, 0.0, 1000.0, "m")?;
        within("initial.z", raw.initial.z, 0.0, 1000.0, "m")?;
        within("legs.speed", raw.legs.speed, 1e-3, 2.0, "m/s")?;
        within("legs.hold", raw.legs.hold, 0.0, 1e5, "s")?;
        for (k, e) in raw.initial.integral_errors.iter().enumerate() {
            nonnegative(&format!("initial.integral_errors[{k}]"), *e)?;
        }
        raw.environment.check_departures(2.0)?;
        let campaign = RovCampaign {
            common,
            legs: raw.legs,
            initial: raw.initial,
            environment: raw.environment,
        };
        // the draws differ only in values the ranges above keep valid: if mission 0 is a
        // scenario, every mission is
        let first = campaign.draw(0);
        campaign.scenario(&first, &campaign.common.faults).map_err(|e| invalid_draw(0, e))?;
        Ok(campaign)
    }

    /// The gains file, with every `k1` and `k2` of both behaviors times the draw's factor.
    fn gains_text(&self, d: &RovDraw) -> Result<String, ScenarioError> {
        if d.gain_scale == 1.0 {
            return Ok(self.common.gains.clone());
        }
        let err = |reason: String| ScenarioError {
            file: "gains.toml".into(),
            field: SYSTEM.into(),
            reason,
        };
        let mut t: Table = self
            .common
            .gains
            .parse()
            .map_err(|e: toml::de::Error| err(e.message().to_string()))?;
        let rov = t
            .get_mut(SYSTEM)
            .and_then(Value::as_table_mut)
            .ok_or_else(|| err(format!("no [{SYSTEM}] table")))?;
        for b in ["station", "track"] {
            for k in ["k1", "k2"] {
                if let Some(Value::Array(a)) = rov.get_mut(b).and_then(Value::as_table_mut).and_then(|t| t.get_mut(k)) {
                    for x in a.iter_mut() {
                        if let Some(v) = x.as_float().or_else(|| x.as_integer().map(|i| i as f64)) {
                            *x = Value::Float(round9(v * d.gain_scale));
                        }
                    }
                }
            }
        }
        Ok(toml::to_string(&t).expect("a parsed table serializes"))
    }

    /// The mission with `faults`, as a parsed scenario: its scenario file's schema, built
    /// by the vehicle's own builder.
    fn scenario(&self, d: &RovDraw, faults: &[Fault]) -> Result<RovScenario, ScenarioError> {
        let files = self.files(d)?;
        let at = |e: FieldError| ScenarioError {
            file: format!("mission-{}.toml", d.index),
            field: e.field,
            reason: e.reason,
        };
        super::scenario::build(self.raw(d, faults).map_err(at)?, Files::Memory(&files)).map_err(at)
    }

    /// Draw `d` with `faults` as a scenario file's schema.
    fn raw(&self, d: &RovDraw, faults: &[Fault]) -> Result<RawScenario, FieldError> {
        let planner: RawPlanner = crate::scenario::from_table(self.common.planner.clone(), "planner")?;
        let start = [d.start[0], d.start[1], d.start[2], 0.0, 0.0, d.start[3]];
        let station = |pose: [f64; 6], hold: f64| RawSegment {
            behavior: "station".into(),
            duration: Some(hold),
            pose: Some(pose),
            to: None,
            speed: None,
            heading: None,
        };
        let mut segment = vec![station(start, self.legs.hold.hi.max(1.0))];
        segment.extend(d.legs.iter().map(|leg| match leg {
            Leg::Station { at, yaw, hold } => station([at[0], at[1], at[2], 0.0, 0.0, *yaw], hold.max(1.0)),
            Leg::Track { to, speed } => RawSegment {
                behavior: "track".into(),
                duration: None,
                pose: None,
                to: Some(*to),
                speed: Some(*speed),
                heading: None,
            },
        }));
        Ok(RawScenario {
            example: "bluerov2".into(),
            name: Some(format!("{} mission {}", self.common.name, d.index)),
            description: None,
            t_end: self.common.t_end,
            dt: self.common.dt,
            faults: faults.to_vec(),
            vehicle: "vehicle.toml".into(),
            gains: "gains.toml".into(),
            initial: RawInitial {
                pose: Some(start),
                velocity: None,
                integral_errors: Some(d.integral_errors),
            },
            current: d.current.map(|c| [c[0], c[1], 0.0]),
            model_error: d.model_error,
            planner,
            tolerances: self.common.tolerances.clone(),
            segment,
        })
    }
}

impl Generator for RovCampaign {
    type Draw = RovDraw;
    type Loop = RovLoop;

    fn common(&self) -> &Common {
        &self.common
    }

    fn draw(&self, index: u64) -> RovDraw {
        let mut rng = mission_rng(self.common.seed, index);
        let (l, i) = (&self.legs, &self.initial);
        let start = [
            uniform(&mut rng, i.x),
            uniform(&mut rng, i.y),
            uniform(&mut rng, i.z),
            uniform(&mut rng, i.yaw),
        ];
        let integral_errors = i.integral_errors.map(|x| uniform(&mut rng, Range { lo: -x, hi: x }));
        let gain_scale = self.common.gain_scales[rng.random_range(0..self.common.gain_scales.len())];
        let count = rng.random_range(l.count[0]..=l.count[1]);
        let legs = (0..count)
            .map(|_| {
                let station = rng.random::<f64>() * (l.station + l.track) < l.station;
                let at = [uniform(&mut rng, l.x), uniform(&mut rng, l.y), uniform(&mut rng, l.z)];
                let (speed, hold, yaw) = (uniform(&mut rng, l.speed), uniform(&mut rng, l.hold), uniform(&mut rng, l.yaw));
                if station {
                    Leg::Station { at, yaw, hold }
                } else {
                    Leg::Track { to: at, speed }
                }
            })
            .collect();
        let e = &self.environment;
        // each departure's draws are made whether or not it occurs
        let current_on = rng.random::<f64>() < e.current;
        let speed = e.current_speed.map_or(0.0, |r| uniform(&mut rng, r));
        let heading = uniform(&mut rng, Range { lo: 0.0, hi: 360.0 }).to_radians();
        let model_on = rng.random::<f64>() < e.model_error;
        let factor = e.model_error_factor.map_or(1.0, |r| uniform(&mut rng, r));
        let r = |xs: &mut [f64]| xs.iter_mut().for_each(|x| *x = round9(*x));
        let mut d = RovDraw {
            index,
            start,
            integral_errors,
            gain_scale,
            legs,
            current: current_on.then(|| [speed * libm::cos(heading), speed * libm::sin(heading)]),
            model_error: model_on.then_some(round9(factor)),
        };
        r(&mut d.start);
        r(&mut d.integral_errors);
        for leg in &mut d.legs {
            match leg {
                Leg::Station { at, yaw, hold } => {
                    r(at);
                    *yaw = round9(*yaw);
                    *hold = round9(*hold);
                }
                Leg::Track { to, speed } => {
                    r(to);
                    *speed = round9(*speed);
                }
            }
        }
        if let Some(c) = &mut d.current {
            r(c);
        }
        d
    }

    fn index(draw: &RovDraw) -> u64 {
        draw.index
    }

    fn build(&self, draw: &RovDraw, faults: &[Fault]) -> Result<Mission<RovLoop>, ScenarioError> {
        self.scenario(draw, faults)?.with_faults(faults).map_err(|e| ScenarioError {
            file: format!("mission-{}.toml", draw.index),
            field: e.field,
            reason: e.reason,
        })
    }

    /// One segment fewer (from the end), no current, no model error, the integral errors at
    /// 0; never other gains (the controller under test: the shrunk file flies the folder's
    /// `gains.toml`).
    fn simpler(&self, d: &RovDraw) -> Vec<RovDraw> {
        let mut out = Vec::new();
        for k in (0..d.legs.len()).rev() {
            if d.legs.len() > 1 {
                let mut s = d.clone();
                s.legs.remove(k);
                out.push(s);
            }
        }
        if d.current.is_some() {
            out.push(RovDraw {
                current: None,
                ..d.clone()
            });
        }
        if d.model_error.is_some() {
            out.push(RovDraw {
                model_error: None,
                ..d.clone()
            });
        }
        if d.integral_errors != [0.0; 6] {
            out.push(RovDraw {
                integral_errors: [0.0; 6],
                ..d.clone()
            });
        }
        out
    }

    fn scenario_text(&self, d: &RovDraw, faults: &[Fault], header: &str) -> String {
        scenario_file(header, self.raw(d, faults))
    }

    fn files(&self, d: &RovDraw) -> Result<Vec<(String, String)>, ScenarioError> {
        Ok(vec![
            ("vehicle.toml".to_string(), self.common.vehicle.clone()),
            ("gains.toml".to_string(), self.gains_text(d)?),
        ])
    }
}
