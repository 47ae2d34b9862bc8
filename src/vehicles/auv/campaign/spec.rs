//! A campaign file (TOML): how many AUV missions, the seed, and the distributions the
//! missions are drawn from ([`super::draw`]). Every field is checked; an error names it.

use crate::campaign::common::{leg_count, probability, within, Common, Range, Tables};
use crate::scenario::{limits, FieldError, Files};
use serde::Deserialize;

/// The `[legs]` table: what a mission's segments are drawn from.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Legs {
    /// Number of segments, inclusive range.
    pub count: [u32; 2],
    /// Relative weight of a B1 (3-D trajectory) leg.
    #[serde(default = "one")]
    pub b1: f64,
    /// Relative weight of a B2 (depth, attitude, speed hold) leg.
    #[serde(default = "one")]
    pub b2: f64,
    /// Relative weight of a B3 (surface following) leg; needs `[surface]`.
    #[serde(default)]
    pub b3: f64,
    /// B3 standoff from the surface (m).
    #[serde(default)]
    pub standoff: Option<Range>,
    /// Waypoint north (m).
    pub north: Range,
    /// Waypoint east (m).
    pub east: Range,
    /// Waypoint and hold depth (m).
    pub depth: Range,
    /// B1 leg speed (m/s).
    pub speed: Range,
    /// Roll and pitch commands (deg), each drawn from this.
    #[serde(rename = "attitude_deg", alias = "attitude")]
    pub attitude: Range,
    /// B2 heading command (deg).
    #[serde(rename = "yaw_deg", alias = "yaw")]
    pub yaw: Range,
    /// B2 hold duration (s).
    pub hold: Range,
}

fn one() -> f64 {
    1.0
}

/// The `[initial]` table: the vehicle's state at the start.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// North (m).
    pub north: Range,
    /// East (m).
    pub east: Range,
    /// Depth (m).
    pub depth: Range,
    /// Heading (deg).
    #[serde(rename = "yaw_deg", alias = "yaw")]
    pub yaw: Range,
    /// Integral errors `e_u, e_w, e_p, e_q, e_r`: each drawn from `[-x, x]`.
    #[serde(default)]
    #[serde(deserialize_with = "crate::scenario::exact::array")]
    pub integral_errors: [f64; 5],
}

crate::campaign::common::environment_schema! {
    /// The `[environment]` table: each departure is present with a probability.
    pub struct Environment {
        /// Gauss-Markov sigma of the current (m/s).
        #[serde(default)]
        pub current_sigma: f64,
        /// Gauss-Markov correlation time (s).
        #[serde(default)]
        pub current_tau: Option<f64>,
        /// Probability of measurement noise.
        #[serde(default)]
        pub noise: f64,
        /// Its standard deviations (as in a scenario's `[environment.noise]`).
        #[serde(default)]
        pub noise_levels: Option<NoiseLevels>,
        /// Thrust limit (% of full thrust).
        #[serde(default)]
        pub thrust_limit: Option<Range>,
    }
}

/// Noise standard deviations.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseLevels {
    /// Position (m).
    pub position: f64,
    /// Attitude (deg).
    #[serde(rename = "attitude_deg", alias = "attitude")]
    pub attitude: f64,
    /// Velocity (m/s).
    pub velocity: f64,
    /// Rates (deg/s).
    #[serde(rename = "rate_deg", alias = "rate")]
    pub rate: f64,
}

type Raw = Tables<Legs, Initial, Environment>;

/// A checked campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// The settings every campaign file has.
    pub common: Common,
    /// Leg distributions.
    pub legs: Legs,
    /// Start distributions.
    pub initial: Initial,
    /// Departure distributions.
    pub environment: Environment,
    /// The surface B3 legs follow: a scenario's `[surfaces.NAME]` table.
    pub surface: Option<toml::Table>,
}

impl Spec {
    /// Reads campaign `text`'s fields, its vehicle and gains from `files`, each checked
    /// (the draws are probed by [`Spec::parse`]).
    pub(super) fn fields(text: &str, files: Files<'_>) -> Result<Spec, FieldError> {
        let (common, raw): (Common, Raw) = Common::read(text, files, "auv")?;
        leg_count(raw.legs.count)?;
        for (f, w) in [("legs.b1", raw.legs.b1), ("legs.b2", raw.legs.b2), ("legs.b3", raw.legs.b3)] {
            limits::nonnegative_at_most(f, w, limits::MAX_WEIGHT, "(relative)")?;
        }
        if raw.legs.b1 + raw.legs.b2 + raw.legs.b3 <= 0.0 {
            return Err(FieldError::new("legs.b1", "legs.b1, legs.b2 and legs.b3 cannot all be 0"));
        }
        if raw.legs.b3 > 0.0 {
            if raw.surface.is_none() {
                return Err(FieldError::new("surface", "missing: B3 legs (legs.b3 > 0) follow a [surface]"));
            }
            let r = raw
                .legs
                .standoff
                .ok_or_else(|| FieldError::new("legs.standoff", "missing: B3 legs need a standoff range (m)"))?;
            within("legs.standoff", r, 0.0, 1000.0, "m")?;
            if r.lo <= 0.0 {
                return Err(FieldError::new("legs.standoff", "a standoff must be more than 0 m"));
            }
        }
        within("legs.depth", raw.legs.depth, 0.0, 1000.0, "m")?;
        within("legs.speed", raw.legs.speed, 0.0, 5.0, "m/s")?;
        within("legs.attitude_deg", raw.legs.attitude, -89.0, 89.0, "deg")?;
        within("legs.hold", raw.legs.hold, 0.0, 1e5, "s")?;
        if raw.legs.hold.lo <= 0.0 {
            return Err(FieldError::new("legs.hold", "holds must be longer than 0 s"));
        }
        within("initial.depth", raw.initial.depth, 0.0, 1000.0, "m")?;
        for (i, e) in raw.initial.integral_errors.iter().enumerate() {
            limits::nonnegative_at_most(
                &format!("initial.integral_errors[{i}]"),
                *e,
                limits::MAX_INTEGRAL_ERROR,
                "(its integral's unit)",
            )?;
        }
        let env = &raw.environment;
        env.check_departures(5.0)?;
        probability("environment.noise", env.noise)?;
        limits::nonnegative_at_most("environment.current_sigma", env.current_sigma, limits::MAX_CURRENT, "m/s")?;
        if let Some(t) = env.current_tau {
            crate::vehicles::auv::scenario::current_tau("environment.current_tau", t, common.dt)?;
        }
        if env.noise > 0.0 {
            let n = env
                .noise_levels
                .ok_or_else(|| FieldError::new("environment.noise_levels", "missing: noise has probability > 0"))?;
            for (f, x, max, unit) in [
                ("position", n.position, limits::MAX_DISTANCE, "m"),
                ("attitude_deg", n.attitude, limits::MAX_ANGLE_NOISE_DEG, "deg"),
                ("velocity", n.velocity, limits::MAX_SPEED, "m/s"),
                ("rate_deg", n.rate, limits::MAX_RATE_NOISE_DEG, "deg/s"),
            ] {
                limits::nonnegative_at_most(&format!("environment.noise_levels.{f}"), x, max, unit)?;
            }
        }
        if let Some(r) = env.thrust_limit {
            within("environment.thrust_limit", r, limits::MIN_THRUST_PERCENT, 100.0, "%")?;
        }
        Ok(Spec {
            common,
            legs: raw.legs,
            initial: raw.initial,
            environment: raw.environment,
            surface: raw.surface,
        })
    }
}
