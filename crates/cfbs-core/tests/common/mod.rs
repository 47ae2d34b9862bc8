//! A toy hybrid system defined outside the crate, through the public traits only, small
//! enough that every figure a check reports can be computed by hand.
//!
//! State `z = [x, f, r]`: a plant `x`, a filtered command `f` (a "command filter" state
//! that the reset sets to the behavior's target) and its rate `r` (which `V` does not
//! depend on). Behavior `b` (0 or 1) has `V_b = w_b/2 (x - f)^2` with `w = [1, 2]`, and the
//! field `x' = -k (x - f) + bias`, `f' = 0`, `r' = 0`, so that `V_b' = -w_b k (x - f)^2 =
//! -W_b` exactly when `bias = 0`.

#![allow(dead_code)]

use cfbs_core::planner::{Guard, Planner, Segment, SegmentEnd, Supervision};
use cfbs_core::real::Real;
use cfbs_core::sim::{Mission, SimConfig};
use cfbs_core::system::ClosedLoop;

/// A behavior and its target.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    pub behavior: usize,
    pub target: f64,
}

/// The toy loop and its knobs for planted faults.
#[derive(Clone, Debug)]
pub struct Toy {
    /// Gain `k` of the field.
    pub k: f64,
    /// Gain the decrease `W` claims (differs from `k` in a planted fault).
    pub k_claimed: f64,
    /// Constant added to `x'` (0 for the theorem's model).
    pub bias: f64,
    /// `|x - f|` beyond which the "actuator saturates" (outside the assumptions).
    pub saturation: f64,
    /// Departures from the theorem's model the run reports.
    pub departures: Vec<String>,
    /// Whether the reset also sets the filter rate to 0 (Theorem 2's reset as specified).
    pub reset_rates: bool,
}

pub const WEIGHTS: [f64; 2] = [1.0, 2.0];

impl Toy {
    pub fn new(k: f64) -> Self {
        Self {
            k,
            k_claimed: k,
            bias: 0.0,
            saturation: f64::INFINITY,
            departures: Vec::new(),
            reset_rates: true,
        }
    }
}

impl ClosedLoop for Toy {
    type Mode = Mode;

    fn state_names(&self) -> Vec<String> {
        vec!["x".into(), "f".into(), "r".into()]
    }

    fn behavior_names(&self) -> Vec<String> {
        vec!["B1".into(), "B2".into()]
    }

    fn behavior_of(&self, mode: &Mode) -> usize {
        mode.behavior
    }

    fn field<T: Real>(&self, _mode: &Mode, _t: f64, z: &[T], dz: &mut [T]) {
        dz[0] = -(z[0] - z[1]) * T::c(self.k) + T::c(self.bias);
        dz[1] = T::zero();
        dz[2] = T::zero();
    }

    fn reset(&self, mode: &Mode, _t: f64, z: &mut [f64]) {
        z[1] = mode.target;
        if self.reset_rates {
            z[2] = 0.0;
        }
    }

    fn lyapunov<T: Real>(&self, behavior: usize, z: &[T]) -> T {
        let e = z[0] - z[1];
        e * e * T::c(0.5 * WEIGHTS[behavior])
    }

    fn decrease<T: Real>(&self, behavior: usize, z: &[T]) -> T {
        let e = z[0] - z[1];
        e * e * T::c(WEIGHTS[behavior] * self.k_claimed)
    }

    fn outputs(&self, _mode: &Mode, _t: f64, _z: &[f64]) -> Vec<(String, f64)> {
        Vec::new()
    }

    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }

    fn outside_assumptions_at(&self, _mode: &Mode, _t: f64, z: &[f64]) -> Option<String> {
        ((z[0] - z[1]).abs() > self.saturation).then(|| "the actuator saturates".to_string())
    }

    fn perturbation_scale(&self) -> Vec<f64> {
        vec![0.1, 0.0, 0.0]
    }

    fn departures(&self) -> Vec<String> {
        self.departures.clone()
    }
}

/// A sequence mission of `(behavior, target, duration)` segments from `x0`.
pub fn mission(sys: Toy, segments: &[(usize, f64, f64)], x0: f64, dwell: f64) -> Mission<Toy> {
    let t_end = segments.iter().map(|s| s.2.max(dwell)).sum::<f64>();
    Mission {
        system: sys,
        planner: Planner {
            segments: segments
                .iter()
                .map(|&(behavior, target, d)| Segment {
                    mode: Mode { behavior, target },
                    end: SegmentEnd::Duration(d),
                })
                .collect(),
            min_dwell: dwell,
            hysteresis: 0.0,
            reset_on_switch: true,
            supervision: Supervision::Sequence,
        },
        initial: vec![x0, 0.0, 0.0],
        config: SimConfig {
            dt: 0.01,
            t_end,
            max_switches: 1000,
        },
        required_dwell: dwell,
        zeno_window: 10.0,
    }
}

/// A guard on `x` crossing `level` (rising or falling).
pub fn crossing(level: f64, rising: bool) -> SegmentEnd {
    SegmentEnd::Guard(Guard::Threshold {
        state: 0,
        state_name: "x".into(),
        threshold: cfbs_core::planner::signal::Signal::Constant { value: level },
        rising,
    })
}
