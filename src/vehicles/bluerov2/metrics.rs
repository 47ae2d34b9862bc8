//! A BlueROV2 run's mission metrics: tracking errors per behavior against the filtered
//! commands, thruster saturation (thrusts asked beyond the limits), peak thrusts (percent of the limit on their side) and arrivals.

use super::closed_loop::{RovLoop, RovReadout, POSE_FILT};
use crate::outcome::metrics::{MissionMetrics, SETTLE};
use crate::outcome::ErrorStat;
use crate::outcome::Signal;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::ClosedLoop;

/// The tracking signals, in the order they are collected.
const SIGNALS: [Signal; 5] = [Signal::Horizontal, Signal::Depth, Signal::Roll, Signal::Pitch, Signal::Yaw];

impl crate::outcome::judge::Metrics for RovLoop {
    /// Tracking errors, saturation, peak thrusts, arrivals and the final depth of run `trace`.
    fn metrics(m: &Mission<Self>, trace: &Trace) -> Option<MissionMetrics> {
        let mut out = MissionMetrics {
            settle: SETTLE,
            peak_thrust_pct: vec![0.0; 8],
            ..MissionMetrics::default()
        };
        let deg = 180.0 / std::f64::consts::PI;
        let c = |z: &[f64], k: usize| z[POSE_FILT + 2 * k];
        for a in &trace.activations {
            let mode = &m.planner.segments[a.segment].mode;
            let mut stats: [ErrorStat; 5] = Default::default();
            for k in a.row_start..a.row_end {
                let z = trace.state(k);
                // the readout the step from this row recorded, else a fresh evaluation
                let r = match trace.readout_at(k) {
                    Some(r) => RovReadout::read(r),
                    None => RovReadout::read(&m.system.readout(mode, trace.t[k], z)),
                };
                if k + 1 < a.row_end && r.limited {
                    out.saturated_seconds += trace.t[k + 1] - trace.t[k];
                }
                for i in 0..8 {
                    out.peak_thrust_pct[i] = out.peak_thrust_pct[i].max(m.system.plant.params.propulsion.percent(r.applied[i]).abs());
                }
                if trace.t[k] - a.t_start < SETTLE {
                    continue;
                }
                let t = trace.t[k];
                stats[0].add(libm::hypot(z[0] - c(z, 0), z[1] - c(z, 1)), t);
                stats[1].add(z[2] - c(z, 2), t);
                for i in 0..3 {
                    stats[2 + i].add((z[3 + i] - c(z, 3 + i)) * deg, t);
                }
            }
            out.add_activation(&trace.behavior_names[a.behavior], &SIGNALS, &stats);
        }
        Some(out.end_of_run(m, trace, 2, 3))
    }

    /// Every behavior: `nu_x, nu_y` (horizontal), `nu_z` (depth), `nu_phi`, `nu_theta`,
    /// `nu_psi` (rad, to degrees), the first six coordinates of its structure.
    fn mission_signals(&self, _b: Self::Behavior) -> Vec<(Signal, Vec<usize>, f64)> {
        let deg = 180.0 / std::f64::consts::PI;
        vec![
            (Signal::Horizontal, vec![0, 1], 1.0),
            (Signal::Depth, vec![2], 1.0),
            (Signal::Roll, vec![3], deg),
            (Signal::Pitch, vec![4], deg),
            (Signal::Yaw, vec![5], deg),
        ]
    }
}

impl crate::vehicle::OwnChecks for RovLoop {}
