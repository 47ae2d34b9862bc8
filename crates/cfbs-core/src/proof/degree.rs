//! Degree bounds of a rational function's numerator and denominator, carried beside each
//! value so that the Schwartz-Zippel bound of a test is known: a numerator of total degree
//! at most `n` that is not the zero polynomial vanishes at a uniformly random point of
//! `F_p^k` with probability at most `n / p`.

/// Upper bounds on the total degrees of a numerator and a denominator (in every
/// indeterminate of the evaluation: the state's entries and the fresh ones of
/// [`super::exact`]), saturating at `u32::MAX`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Degree {
    /// Of the numerator.
    pub num: u32,
    /// Of the denominator.
    pub den: u32,
}

impl Degree {
    /// A constant.
    pub const CONSTANT: Degree = Degree { num: 0, den: 0 };
    /// An indeterminate.
    pub const INDETERMINATE: Degree = Degree { num: 1, den: 0 };

    /// Of `a/b + c/d = (a d + c b) / (b d)`.
    #[inline]
    pub fn plus(self, o: Degree) -> Degree {
        if self.den == 0 && o.den == 0 {
            return Degree {
                num: self.num.max(o.num),
                den: 0,
            };
        }
        Degree {
            num: self.num.saturating_add(o.den).max(o.num.saturating_add(self.den)),
            den: self.den.saturating_add(o.den),
        }
    }

    /// Of a product.
    #[inline]
    pub fn times(self, o: Degree) -> Degree {
        Degree {
            num: self.num.saturating_add(o.num),
            den: self.den.saturating_add(o.den),
        }
    }

    /// Of a quotient.
    #[inline]
    pub fn over(self, o: Degree) -> Degree {
        Degree {
            num: self.num.saturating_add(o.den),
            den: self.den.saturating_add(o.num),
        }
    }
}
