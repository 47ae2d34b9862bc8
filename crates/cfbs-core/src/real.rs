//! The scalar type every model is generic over.
//!
//! The simulator runs the closed loop in `f64`; the checks run the *same* code in
//! forward-mode dual numbers ([`num_dual::Dual64`]) to get exact directional derivatives
//! (for example dV/dt along the closed-loop vector field). Both satisfy [`Real`].

use nalgebra::RealField;

/// A real scalar: `f64` or a dual number over it.
pub trait Real: RealField + Copy {
    /// Converts an `f64` constant (a gain, a parameter) into this scalar type.
    fn c(x: f64) -> Self;
    /// The `f64` value (the real part of a dual number).
    fn value(self) -> f64;
}

impl Real for f64 {
    #[inline]
    fn c(x: f64) -> Self {
        x
    }
    #[inline]
    fn value(self) -> f64 {
        self
    }
}

impl Real for num_dual::Dual64 {
    #[inline]
    fn c(x: f64) -> Self {
        num_dual::Dual64::from_re(x)
    }
    #[inline]
    fn value(self) -> f64 {
        self.re
    }
}

/// A hyper-dual number: the checks use it for the mixed second derivatives that measure
/// how rounding of the state moves the identity `V' = -W`.
impl Real for num_dual::HyperDual64 {
    #[inline]
    fn c(x: f64) -> Self {
        num_dual::HyperDual64::from_re(x)
    }
    #[inline]
    fn value(self) -> f64 {
        self.re
    }
}

/// `x` clipped to `[lo, hi]`, written with comparisons on the real part so that a dual
/// number's derivative is that of the active branch (0 when clipped).
#[inline]
pub fn clip<T: Real>(x: T, lo: f64, hi: f64) -> T {
    if x.value() > hi {
        T::c(hi)
    } else if x.value() < lo {
        T::c(lo)
    } else {
        x
    }
}
