//! Physical bounds on a mission file's numbers. A finite number can still be far outside
//! anything a vehicle meets (a current of 1e300 m/s, a start 1e300 m away): the errors, `V`
//! and the field then overflow to infinity or lose every digit, and a check over them says
//! nothing. Each bound below is generous for any underwater vehicle, and a file beyond one
//! gets an error naming the field, the bound and its unit.

use crate::kernel::FieldError;
use crate::planner::signal::Signal;

/// Positions, waypoints, standoffs and arrival radii (m): 100 km from the origin.
pub const MAX_DISTANCE: f64 = 1e5;
/// Depth commands (m): deeper than the deepest ocean.
pub const MAX_DEPTH: f64 = 1.1e4;
/// Vehicle speeds and speed commands (m/s).
pub const MAX_SPEED: f64 = 20.0;
/// Ocean currents, their constant part per axis and their random part (m/s): about
/// twice the strongest tidal streams.
pub const MAX_CURRENT: f64 = 10.0;
/// Angles: attitudes and attitude commands (deg).
pub const MAX_ANGLE_DEG: f64 = 360.0;
/// Angular rates (deg/s).
pub const MAX_RATE_DEG: f64 = 720.0;
/// The standard deviation of an attitude measurement's noise (deg): a compass or an
/// attitude sensor worse than this measures nothing the controller could use.
pub const MAX_ANGLE_NOISE_DEG: f64 = 30.0;
/// The standard deviation of a rate measurement's noise (deg/s).
pub const MAX_RATE_NOISE_DEG: f64 = 90.0;
/// The least thrust limit (% of full): below it the vehicle has nothing to steer with,
/// and a value such as `0.8` is a fraction written where a percentage is read.
pub const MIN_THRUST_PERCENT: f64 = 1.0;
/// Times: a run, a segment, a dwell, a window, a time constant (s): about 115 days.
pub const MAX_TIME: f64 = 1e7;
/// Angular frequencies of command signals (rad/s).
pub const MAX_OMEGA: f64 = 1e3;
/// Initial integral errors, in each integral's own unit.
pub const MAX_INTEGRAL_ERROR: f64 = 1e3;
/// The second-order example's initial state, model error and commands, which have no unit
/// (the paper's are of order 1): a million times that; beyond it `V` and the field's
/// polynomials lose the digits the checks compare.
pub const MAX_ABSTRACT: f64 = 1e6;
/// A vehicle file's masses, added masses included (kg): a large submarine is 1e7 kg.
pub const MAX_MASS: f64 = 1e8;
/// A vehicle file's forces: weight, buoyancy, full thrust (N).
pub const MAX_FORCE: f64 = 1e9;
/// A vehicle file's lengths: lever arms, thruster positions, centres of buoyancy (m).
pub const MAX_LENGTH: f64 = 1e3;
/// A vehicle file's moments of inertia, added inertia included (kg m^2): the largest mass
/// at the largest length.
pub const MAX_INERTIA: f64 = 1e12;
/// A vehicle file's drag coefficients, linear and quadratic, each in its own unit.
pub const MAX_DRAG: f64 = 1e12;
/// A vehicle file's displaced volume (m^3).
pub const MAX_VOLUME: f64 = 1e5;
/// A vehicle file's water density (kg/m^3): sea water is about 1025.
pub const MAX_DENSITY: f64 = 1e4;
/// A vehicle file's gravity (m/s^2): Earth's is 9.81.
pub const MAX_GRAVITY: f64 = 100.0;
/// A campaign's relative leg weights: only their ratios matter, and a bound keeps their
/// sum finite (two weights of 1e308 summed to infinity, and every draw was of the last
/// kind).
pub const MAX_WEIGHT: f64 = 1e6;
/// A model error's factor on the plant against the controller's model: within 10x
/// either way.
pub const MODEL_ERROR_FACTOR: (f64, f64) = (0.1, 10.0);

/// A depth (m, positive down, 0 at the surface) whose lowest value is `lowest`: at or below
/// the water surface, else an error on `field`. An underwater vehicle cannot be commanded
/// to or started at a place above the water (a depth written with the wrong sign).
pub fn below_surface(field: &str, lowest: f64) -> Result<(), FieldError> {
    if lowest < 0.0 {
        return Err(FieldError::new(
            field,
            format!(
                "{} m is above the water surface (a depth is positive down, 0 at the surface)",
                show(lowest)
            ),
        ));
    }
    Ok(())
}

/// A thrust limit (% of full thrust) within [`MIN_THRUST_PERCENT`, 100], else an error on
/// `field` that says which side it left and what it looks like.
pub fn thrust_percent(field: &str, x: f64) -> Result<f64, FieldError> {
    let x = positive(field, x)?;
    if x > 100.0 {
        return Err(FieldError::new(field, format!("{} % is above full thrust", show(x))));
    }
    if x < MIN_THRUST_PERCENT {
        return Err(FieldError::new(
            field,
            format!(
                "{} % of full thrust leaves the vehicle nothing to steer with: it is a percentage (80 for 80 %), not a fraction",
                show(x)
            ),
        ));
    }
    Ok(x)
}

/// How far a vehicle's buoyancy may be from its weight, and its weight from its mass
/// times standard gravity: a factor of 2 either way. Underwater vehicles are trimmed near
/// neutral; beyond it, a number is in another unit (a mass in g, a weight in kgf).
pub const WEIGHT_FACTOR: (f64, f64) = (0.5, 2.0);

/// Refuses `value` on `field` unless `value / reference` lies within [`WEIGHT_FACTOR`];
/// the error names `reference` as `what` and ends with `hint`.
pub fn near_weight(field: &str, value: f64, reference: f64, what: &str, hint: &str) -> Result<(), FieldError> {
    let ratio = value / reference;
    if !(ratio >= WEIGHT_FACTOR.0 && ratio <= WEIGHT_FACTOR.1) {
        return Err(FieldError::new(
            field,
            format!(
                "{} is {ratio:.3} times {what} ({}): a vehicle is trimmed within a factor of {} of it ({hint})",
                show(value),
                show(reference),
                WEIGHT_FACTOR.1
            ),
        ));
    }
    Ok(())
}

/// Standard gravity (m/s^2), the reference of a vehicle file's weight.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The most `dt wn` a run may take for its fastest command filter of natural frequency
/// `wn`: at least `2 pi` steps per filter period. RK4 is stable to `dt wn = 2.79`, but long
/// before that it no longer resolves the filter; a step beyond this is a unit written
/// wrong (`dt = 10` meant in ms) more often than a choice.
pub const MAX_STEP_PER_FILTER: f64 = 1.0;

/// Refuses a step `dt` (s) that does not resolve the fastest of the filters' natural
/// frequencies `wn` (rad/s): `dt wn <= ` [`MAX_STEP_PER_FILTER`], with the field `dt`.
pub fn step_resolves(dt: f64, wn: impl IntoIterator<Item = f64>) -> Result<(), FieldError> {
    let fastest = wn.into_iter().fold(0.0f64, f64::max);
    if dt * fastest > MAX_STEP_PER_FILTER {
        // the longest step allowed, to three significant digits, rounded down
        let longest = MAX_STEP_PER_FILTER / fastest;
        let scale = libm::pow(10.0, 2.0 - libm::floor(libm::log10(longest)));
        let longest = libm::floor(longest * scale) / scale;
        return Err(FieldError::new(
            "dt",
            format!(
                "{} s does not resolve the fastest command filter (wn = {} rad/s): give dt <= {} s (dt wn <= {MAX_STEP_PER_FILTER}; a time in ms?)",
                show(dt),
                show(fastest),
                show(longest)
            ),
        ));
    }
    Ok(())
}

/// `x` if finite with `|x| <= max` (in `unit`), else an error on `field`.
pub fn magnitude(field: &str, x: f64, max: f64, unit: &str) -> Result<f64, FieldError> {
    if !x.is_finite() {
        return Err(FieldError::new(field, format!("must be a finite number, got {x}")));
    }
    if x.abs() > max {
        return Err(FieldError::new(
            field,
            format!("{} {unit} is beyond the physical bound |value| <= {} {unit}", show(x), show(max)),
        ));
    }
    Ok(x)
}

/// A command signal, in the file's `unit` times `scale`, whose values stay within `max`
/// (in `unit`) and whose frequency and step time are physical ([`MAX_OMEGA`],
/// [`MAX_TIME`]); else an error on `field` or its `omega` or `time`.
pub fn signal(field: &str, s: &Signal, scale: f64, max: f64, unit: &str) -> Result<(), FieldError> {
    magnitude(field, s.peak() / scale, max, unit)?;
    match *s {
        Signal::Sine { omega, .. } => magnitude(&format!("{field}.omega"), omega, MAX_OMEGA, "rad/s")?,
        Signal::Step { time, .. } => magnitude(&format!("{field}.time"), time, MAX_TIME, "s")?,
        Signal::Constant { .. } => 0.0,
    };
    Ok(())
}

/// `x` if finite, `> 0` and at most `max` (in `unit`), else an error on `field`.
pub fn positive_at_most(field: &str, x: f64, max: f64, unit: &str) -> Result<f64, FieldError> {
    positive(field, x)?;
    magnitude(field, x, max, unit)
}

/// `x` if finite, `>= 0` and at most `max` (in `unit`), else an error on `field`.
pub fn nonnegative_at_most(field: &str, x: f64, max: f64, unit: &str) -> Result<f64, FieldError> {
    nonnegative(field, x)?;
    magnitude(field, x, max, unit)
}

/// `x` if finite and within `[lo, hi]`, else an error on `field`.
pub fn between(field: &str, x: f64, (lo, hi): (f64, f64), unit: &str) -> Result<f64, FieldError> {
    if !(x >= lo && x <= hi) {
        return Err(FieldError::new(
            field,
            format!("must lie within [{lo}, {hi}] {unit}, got {}", show(x)),
        ));
    }
    Ok(x)
}

/// `x` for a message: plain between 1e-4 and 1e7, else in exponent form (a file's 1e300
/// is not printed as 301 digits).
pub fn show(x: f64) -> String {
    if x == 0.0 || (1e-4..1e7).contains(&x.abs()) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `x` if finite and > 0, else an error on `field`.
pub fn positive(field: &str, x: f64) -> Result<f64, FieldError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(FieldError::new(field, format!("must be a finite number > 0, got {x}")))
    }
}

/// `x` if finite and >= 0, else an error on `field`.
pub fn nonnegative(field: &str, x: f64) -> Result<f64, FieldError> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(FieldError::new(field, format!("must be a finite number >= 0, got {x}")))
    }
}

/// `x` if finite, else an error on `field`.
pub fn finite(field: &str, x: f64) -> Result<f64, FieldError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(FieldError::new(field, format!("must be a finite number, got {x}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_name_the_field_and_let_the_bound_itself_through() {
        assert_eq!(magnitude("a", -MAX_SPEED, MAX_SPEED, "m/s"), Ok(-MAX_SPEED));
        let e = magnitude("initial.velocity[0]", 1e300, MAX_SPEED, "m/s").unwrap_err();
        assert_eq!(e.field, "initial.velocity[0]");
        assert!(e.reason.contains("1e300 m/s") && e.reason.contains("<= 20 m/s"), "{}", e.reason);
        assert!(magnitude("a", f64::NAN, 1.0, "m").unwrap_err().reason.contains("finite"));
        assert!(positive_at_most("a", 0.0, 1.0, "s").is_err());
        assert!(positive_at_most("a", 2.0, 1.0, "s").is_err());
        assert_eq!(nonnegative_at_most("a", 0.0, 1.0, "s"), Ok(0.0));
        assert!(nonnegative_at_most("a", -1.0, 1.0, "s").is_err());
        assert!(between("f", 0.05, MODEL_ERROR_FACTOR, "").is_err());
        assert!(between("f", f64::NAN, MODEL_ERROR_FACTOR, "").is_err());
        assert_eq!(between("f", 10.0, MODEL_ERROR_FACTOR, ""), Ok(10.0));
    }
}
