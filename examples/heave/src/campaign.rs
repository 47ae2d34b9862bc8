//! The heave vehicle's campaign generator (`cfbs campaign`): mission `i` drawn from
//! `(seed, i)` alone: a start depth, a number of segments each holding a depth or a speed
//! for a drawn time, a vertical current and a drag model error, every range checked.

use crate::closed_loop::HeaveVehicle;
use crate::scenario::{build, Raw, RawBehavior, RawSegment};
use cfbs::campaign::common::{leg_count, mission_rng, round9, scenario_file, uniform, within, Common, Range};
use cfbs::campaign::Generator;
use cfbs::fault::Fault;
use cfbs::scenario::{FieldError, Files, ScenarioError};
use cfbs::sim::Mission;
use rand::RngExt;
use serde::Deserialize;

/// What a campaign file's own fields draw from.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawDraws {
    /// How many segments, `[min, max]`.
    pub segments: [u32; 2],
    /// Chance that a segment holds a speed rather than a depth.
    #[serde(default)]
    pub speed_share: f64,
    /// Depth targets (m).
    pub depth: [f64; 2],
    /// Speed targets (m/s).
    #[serde(default = "no_speed")]
    pub speed: [f64; 2],
    /// Segment durations (s).
    pub duration: [f64; 2],
    /// Start depths (m).
    pub initial_depth: [f64; 2],
    /// Vertical currents (m/s).
    #[serde(default = "zero_range")]
    pub current: [f64; 2],
    /// The controller's drag over the plant's.
    #[serde(default = "one_range")]
    pub model_drag_factor: [f64; 2],
}

fn no_speed() -> [f64; 2] {
    [0.0, 0.0]
}
fn zero_range() -> [f64; 2] {
    [0.0, 0.0]
}
fn one_range() -> [f64; 2] {
    [1.0, 1.0]
}

/// A heave campaign file.
#[derive(Clone, Debug)]
pub struct HeaveCampaign {
    /// The settings every campaign file has.
    pub common: Common,
    /// Its own.
    pub draws: Draws,
}

/// The checked ranges.
#[derive(Clone, Debug, PartialEq)]
pub struct Draws {
    segments: [u32; 2],
    speed_share: f64,
    depth: Range,
    speed: Range,
    duration: Range,
    initial_depth: Range,
    current: Range,
    model_drag_factor: Range,
}

/// One drawn mission.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw {
    index: u64,
    initial_depth: f64,
    current: f64,
    model_drag_factor: f64,
    segments: Vec<RawSegment>,
}

fn range(field: &str, r: [f64; 2], lo: f64, hi: f64, unit: &str) -> Result<Range, FieldError> {
    let r = Range::try_from(r).map_err(|e| FieldError::new(field, e.to_string()))?;
    within(field, r, lo, hi, unit)
}

impl HeaveCampaign {
    /// Reads campaign `text`, its vehicle and gains files from `files`; mission 0 is built
    /// to show that every mission is (they differ only in values the ranges keep valid).
    pub fn parse(text: &str, files: Files<'_>) -> Result<HeaveCampaign, FieldError> {
        let (common, raw): (Common, RawDraws) = Common::read(text, files, "heave")?;
        if common.gain_scales != [1.0] {
            return Err(FieldError::new("gain_scales", "the heave generator flies the gains file as it is"));
        }
        let c = HeaveCampaign {
            draws: Draws {
                segments: leg_count(raw.segments).map_err(|e| FieldError::new("segments", e.reason))?,
                speed_share: cfbs::campaign::common::probability("speed_share", raw.speed_share)?,
                depth: range("depth", raw.depth, -1e3, 1e3, "m")?,
                speed: range("speed", raw.speed, -5.0, 5.0, "m/s")?,
                duration: range("duration", raw.duration, 0.1, 1e4, "s")?,
                initial_depth: range("initial_depth", raw.initial_depth, -1e3, 1e3, "m")?,
                current: range("current", raw.current, -10.0, 10.0, "m/s")?,
                model_drag_factor: range("model_drag_factor", raw.model_drag_factor, 0.1, 10.0, "")?,
            },
            common,
        };
        c.mission(&c.draw(0), &c.common.faults)
            .map_err(|e| cfbs::campaign::common::invalid_draw(0, e))?;
        Ok(c)
    }

    fn raw(&self, d: &Draw, faults: &[Fault]) -> Raw {
        Raw {
            example: "heave".into(),
            name: Some(format!("{} mission {}", self.common.name, d.index)),
            description: None,
            t_end: self.common.t_end,
            dt: self.common.dt,
            faults: faults.to_vec(),
            vehicle: "vehicle.toml".into(),
            gains: "gains.toml".into(),
            initial_depth: d.initial_depth,
            current: d.current,
            model_drag_factor: d.model_drag_factor,
            planner: None,
            segment: d.segments.clone(),
        }
    }

    fn mission(&self, d: &Draw, faults: &[Fault]) -> Result<Mission<HeaveVehicle>, ScenarioError> {
        let files = self.files(d)?;
        let at = |e: FieldError| ScenarioError {
            file: format!("mission-{}.toml", d.index),
            field: e.field,
            reason: e.reason,
        };
        let s = build(self.raw(d, faults), Files::Memory(&files)).map_err(at)?;
        s.with_faults(faults).map_err(at)
    }
}

impl Generator for HeaveCampaign {
    type Draw = Draw;
    type Loop = HeaveVehicle;

    fn common(&self) -> &Common {
        &self.common
    }

    fn draw(&self, index: u64) -> Draw {
        let mut rng = mission_rng(self.common.seed, index);
        let w = &self.draws;
        let n = rng.random_range(w.segments[0]..=w.segments[1]);
        let mut segments = Vec::new();
        for _ in 0..n {
            let speed = rng.random::<f64>() < w.speed_share;
            let target = round9(uniform(&mut rng, if speed { w.speed } else { w.depth }));
            segments.push(RawSegment {
                behavior: if speed { RawBehavior::Speed } else { RawBehavior::Depth },
                target,
                duration: round9(uniform(&mut rng, w.duration)),
            });
        }
        Draw {
            index,
            initial_depth: round9(uniform(&mut rng, w.initial_depth)),
            current: round9(uniform(&mut rng, w.current)),
            model_drag_factor: round9(uniform(&mut rng, w.model_drag_factor)),
            segments,
        }
    }

    fn index(draw: &Draw) -> u64 {
        draw.index
    }

    fn build(&self, draw: &Draw, faults: &[Fault]) -> Result<Mission<HeaveVehicle>, ScenarioError> {
        self.mission(draw, faults)
    }

    fn simpler(&self, draw: &Draw) -> Vec<Draw> {
        let mut out = Vec::new();
        if draw.current != 0.0 {
            out.push(Draw {
                current: 0.0,
                ..draw.clone()
            });
        }
        if draw.model_drag_factor != 1.0 {
            out.push(Draw {
                model_drag_factor: 1.0,
                ..draw.clone()
            });
        }
        for k in (0..draw.segments.len()).rev().filter(|_| draw.segments.len() > 1) {
            let mut d = draw.clone();
            d.segments.remove(k);
            out.push(d);
        }
        out
    }

    fn scenario_text(&self, draw: &Draw, faults: &[Fault], header: &str) -> String {
        scenario_file(header, Ok(self.raw(draw, faults)))
    }

    fn files(&self, _draw: &Draw) -> Result<Vec<(String, String)>, ScenarioError> {
        Ok(vec![
            ("vehicle.toml".to_string(), self.common.vehicle.clone()),
            ("gains.toml".to_string(), self.common.gains.clone()),
        ])
    }
}
