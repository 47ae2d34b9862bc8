//! The AUV's gains table `[auv]` (ch. 4-5): the gains every behavior shares, overrides
//! `[auv.b1]`..`[auv.b3]`, the command filters `[auv.filters]` and the planner
//! `[auv.planner] min_dwell, hysteresis`. Every gain and filter parameter must be > 0, the
//! hysteresis >= 0.

use cfbs_kernel::gains::{dwell, filter, positive, positive_all, Dwell, Filter, Num, RawFilter, RawPlanner};
use cfbs_kernel::rational::Q;
use cfbs_kernel::FieldError;
use serde::Deserialize;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAuvFilters {
    ne: RawFilter,
    d: RawFilter,
    a: RawFilter,
    att: [RawFilter; 3],
    vel: [RawFilter; 2],
    rate: [RawFilter; 3],
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOverride {
    k_ne: Option<Num>,
    k_d: Option<Num>,
    k_a: Option<Num>,
    k_att: Option<[Num; 3]>,
    k_vel: Option<[Num; 2]>,
    k_rate: Option<[Num; 3]>,
    ki: Option<[Num; 5]>,
    p2: Option<[Num; 5]>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAuv {
    k_ne: Num,
    k_d: Num,
    k_a: Num,
    k_att: [Num; 3],
    k_vel: [Num; 2],
    k_rate: [Num; 3],
    ki: [Num; 5],
    p2: [Num; 5],
    filters: RawAuvFilters,
    #[serde(default)]
    b1: Option<RawOverride>,
    #[serde(default)]
    b2: Option<RawOverride>,
    #[serde(default)]
    b3: Option<RawOverride>,
    #[serde(default)]
    planner: Option<RawPlanner>,
}

/// One AUV behavior's gains (ch. 4-5): outer loops, inner loops, integral gains and the
/// Lyapunov weights `p2` of the inner loops (order u, w, p, q, r). Exact (`Q`) for the
/// certificates; the simulator's controller uses the same type over `f64`.
#[derive(Clone, Debug, PartialEq)]
pub struct AuvLoopGains<T = Q> {
    /// `Kn = Ke` (north and east position).
    pub k_ne: T,
    /// `Kd` (depth).
    pub k_d: T,
    /// `Ka` (altitude, B3).
    pub k_a: T,
    /// `K_phi, K_theta, K_psi`.
    pub k_att: [T; 3],
    /// `Ku, Kw`.
    pub k_vel: [T; 2],
    /// `Kp, Kq, Kr`.
    pub k_rate: [T; 3],
    /// `Kiu, Kiw, Kip, Kiq, Kir`.
    pub ki: [T; 5],
    /// `p2u, p2w, p2p, p2q, p2r` (not given in the dissertation; chosen).
    pub p2: [T; 5],
}

impl<T> AuvLoopGains<T> {
    /// The same gains with `f` applied to each (e.g. exact to `f64`).
    pub fn map<U>(&self, f: impl Fn(&T) -> U) -> AuvLoopGains<U> {
        AuvLoopGains {
            k_ne: f(&self.k_ne),
            k_d: f(&self.k_d),
            k_a: f(&self.k_a),
            k_att: self.k_att.each_ref().map(&f),
            k_vel: self.k_vel.each_ref().map(&f),
            k_rate: self.k_rate.each_ref().map(&f),
            ki: self.ki.each_ref().map(&f),
            p2: self.p2.each_ref().map(&f),
        }
    }
}

/// The AUV's command filters.
#[derive(Clone, Debug, PartialEq)]
pub struct AuvFilters {
    /// North/east position commands.
    pub ne: Filter,
    /// Depth command.
    pub d: Filter,
    /// Altitude command.
    pub a: Filter,
    /// Attitude commands.
    pub att: [Filter; 3],
    /// Surge and heave velocity commands.
    pub vel: [Filter; 2],
    /// Body-rate commands.
    pub rate: [Filter; 3],
}

/// The AUV's gain set.
#[derive(Clone, Debug, PartialEq)]
pub struct AuvGains {
    /// B1, B2, B3.
    pub behaviors: [AuvLoopGains; 3],
    /// Command filters.
    pub filters: AuvFilters,
    /// `[auv.planner]`, if given.
    pub dwell: Option<Dwell>,
}

pub(crate) fn read(raw: &RawAuv) -> Result<AuvGains, FieldError> {
    let behavior = |b: usize, o: &Option<RawOverride>| -> Result<AuvLoopGains, FieldError> {
        let o = o.clone().unwrap_or_default();
        let f = |name: &str, overridden: bool| {
            if overridden {
                format!("auv.b{}.{name}", b + 1)
            } else {
                format!("auv.{name}")
            }
        };
        Ok(AuvLoopGains {
            k_ne: positive(&f("k_ne", o.k_ne.is_some()), o.k_ne.as_ref().unwrap_or(&raw.k_ne))?,
            k_d: positive(&f("k_d", o.k_d.is_some()), o.k_d.as_ref().unwrap_or(&raw.k_d))?,
            k_a: positive(&f("k_a", o.k_a.is_some()), o.k_a.as_ref().unwrap_or(&raw.k_a))?,
            k_att: positive_all(&f("k_att", o.k_att.is_some()), o.k_att.as_ref().unwrap_or(&raw.k_att))?,
            k_vel: positive_all(&f("k_vel", o.k_vel.is_some()), o.k_vel.as_ref().unwrap_or(&raw.k_vel))?,
            k_rate: positive_all(&f("k_rate", o.k_rate.is_some()), o.k_rate.as_ref().unwrap_or(&raw.k_rate))?,
            ki: positive_all(&f("ki", o.ki.is_some()), o.ki.as_ref().unwrap_or(&raw.ki))?,
            p2: positive_all(&f("p2", o.p2.is_some()), o.p2.as_ref().unwrap_or(&raw.p2))?,
        })
    };
    let fl = &raw.filters;
    let arr = |name: &str, fs: &[RawFilter]| -> Result<Vec<Filter>, FieldError> {
        fs.iter()
            .enumerate()
            .map(|(k, x)| filter(&format!("auv.filters.{name}[{k}]"), x))
            .collect()
    };
    let (att, vel, rate) = (arr("att", &fl.att)?, arr("vel", &fl.vel)?, arr("rate", &fl.rate)?);
    let rate = (rate.into_iter().enumerate())
        .map(|(k, f)| crate::units::turn_rate(&format!("auv.filters.rate[{k}]"), f))
        .collect::<Result<Vec<_>, _>>()?;
    let three = |v: Vec<Filter>| -> [Filter; 3] { v.try_into().unwrap_or_else(|_| unreachable!("3 filters")) };
    let two = |v: Vec<Filter>| -> [Filter; 2] { v.try_into().unwrap_or_else(|_| unreachable!("2 filters")) };
    Ok(AuvGains {
        behaviors: [behavior(0, &raw.b1)?, behavior(1, &raw.b2)?, behavior(2, &raw.b3)?],
        filters: AuvFilters {
            ne: filter("auv.filters.ne", &fl.ne)?,
            d: filter("auv.filters.d", &fl.d)?,
            a: filter("auv.filters.a", &fl.a)?,
            att: three(att),
            vel: two(vel),
            rate: three(rate),
        },
        dwell: dwell("auv.planner", &raw.planner)?,
    })
}
