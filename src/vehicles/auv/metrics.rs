//! An AUV run's mission metrics: tracking errors per behavior, thruster saturation,
//! arrivals and surface standoff.

use crate::outcome::metrics::{MissionMetrics, SETTLE};
use crate::outcome::ErrorStat;
use crate::outcome::Signal;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::ClosedLoop;
use crate::vehicles::auv::closed_loop::{AuvLoop, AuvMode, AuvReadout};
use crate::vehicles::auv::controller::AuvBehavior;

/// The tracking signals, in the order they are collected.
const SIGNALS: [Signal; 5] = [Signal::Depth, Signal::Roll, Signal::Pitch, Signal::Yaw, Signal::Horizontal];

impl crate::outcome::judge::Metrics for AuvLoop {
    /// Tracking errors, saturation, peak thrusts, arrivals and the final depth of run `trace`.
    fn metrics(m: &Mission<Self>, trace: &Trace) -> Option<MissionMetrics> {
        let mut out = MissionMetrics {
            settle: SETTLE,
            peak_thrust_pct: vec![0.0; 5],
            ..MissionMetrics::default()
        };
        let deg = 180.0 / std::f64::consts::PI;
        let params = &m.system.plant.params;
        for a in &trace.activations {
            let mode = &m.planner.segments[a.segment].mode;
            let b = trace.behavior_names[a.behavior].clone();
            let mut stand_err: f64 = 0.0;
            let mut stats: [ErrorStat; 5] = Default::default();
            for k in a.row_start..a.row_end {
                let z = trace.state(k);
                // the readout the step from this row recorded, else a fresh evaluation
                let r = match trace.readout_at(k) {
                    Some(r) => AuvReadout::read(r),
                    None => AuvReadout::read(&m.system.readout(mode, trace.t[k], z)),
                };
                if k + 1 < a.row_end {
                    let dt = trace.t[k + 1] - trace.t[k];
                    if r.saturated {
                        out.saturated_seconds += dt;
                    }
                    if r.yaw_fallback {
                        out.yaw_fallback_seconds += dt;
                    }
                }
                for i in 0..5 {
                    let pct = 100.0 * r.applied[i] / params.full_thrust(i);
                    out.peak_thrust_pct[i] = out.peak_thrust_pct[i].max(pct.abs());
                }
                if trace.t[k] - a.t_start < SETTLE {
                    continue;
                }
                let t = trace.t[k];
                stats[0].add(z[2] - z[16], t);
                stats[1].add((z[3] - z[18]) * deg, t);
                stats[2].add((z[4] - z[20]) * deg, t);
                stats[3].add((z[5] - z[22]) * deg, t);
                if !matches!(mode, AuvMode::B2 { .. }) {
                    stats[4].add(libm::hypot(z[0] - z[12], z[1] - z[14]), t);
                }
                if let AuvMode::B3 { follow, .. } = mode {
                    stand_err = stand_err.max((AuvLoop::standoff(mode, z) - follow.standoff).abs());
                }
            }
            out.add_activation(&b, &SIGNALS, &stats);
            if matches!(mode, AuvMode::B3 { .. }) {
                out.standoff_errors.push(stand_err);
            }
        }
        Some(out.end_of_run(m, trace, 2, 3))
    }

    /// B1/B3 are held to their path: `nu_n, nu_e` (horizontal) and `nu_d` (depth; B3's
    /// altitude error), not to the heading and attitude their guidance computes; B2 to its
    /// depth and attitude: `nu_d`, `nu_phi`, `nu_theta`, `nu_psi` (rad, to degrees)
    /// ([`crate::derivations::auv::structure::trajectory`], [`crate::derivations::auv::structure::depth`]).
    fn mission_signals(&self, b: AuvBehavior) -> Vec<(Signal, Vec<usize>, f64)> {
        let deg = 180.0 / std::f64::consts::PI;
        match b {
            AuvBehavior::B2 => vec![
                (Signal::Depth, vec![0], 1.0),
                (Signal::Roll, vec![1], deg),
                (Signal::Pitch, vec![2], deg),
                (Signal::Yaw, vec![3], deg),
            ],
            _ => vec![(Signal::Horizontal, vec![0, 1], 1.0), (Signal::Depth, vec![2], 1.0)],
        }
    }
}

/// With navigation in the loop: `navigation_consistency` and `bias_convergence`.
impl crate::vehicle::OwnChecks for AuvLoop {
    fn own_checks(m: &Mission<Self>, trace: &Trace) -> Vec<crate::checks::CheckResult> {
        use crate::navigation::Navigated;
        match m.system.navigation() {
            Some(n) => crate::navigation::consistency::checks(trace, m.system.navigation_block(), n),
            None => Vec::new(),
        }
    }
}
