//! Physical sense of the gains files' numbers: a bound that refuses a number written in
//! another unit than the file reads (a rate in deg/s where rad/s is read).

use cfbs_kernel::gains::Filter;
use cfbs_kernel::FieldError;

/// The most an angular-rate command filter's magnitude limit may be (rad/s): one turn a
/// second, beyond any underwater vehicle's turn rate. A limit above it is a rate in deg/s
/// written where the file reads rad/s more often than a choice.
pub const MAX_TURN_RATE: f64 = std::f64::consts::TAU;

/// `f`, an angular-rate command filter on `field`, if its magnitude limit is at most
/// [`MAX_TURN_RATE`]; else an error on `field.limit` that says what the number looks like.
pub fn turn_rate(field: &str, f: Filter) -> Result<Filter, FieldError> {
    if let Some((_, max)) = &f.magnitude {
        let l = cfbs_kernel::rational::to_f64(max);
        if l > MAX_TURN_RATE {
            return Err(FieldError::new(
                format!("{field}.limit"),
                format!(
                    "{l} rad/s ({:.0} deg/s) is beyond one turn a second ({MAX_TURN_RATE:.4} rad/s): a rate limit is in rad/s, and {l} deg/s is {:.6} rad/s",
                    l.to_degrees(),
                    l.to_radians()
                ),
            ));
        }
    }
    Ok(f)
}
