//! A REMUS 100 run's mission metrics: heading and depth errors per behavior against the
//! filtered commands, actuator saturation, the propeller's peak thrust (percent of its
//! thrust at the largest revolutions, at the same speed) and arrivals.

use super::closed_loop::{RemusLoop, RemusReadout, FILT};
use crate::outcome::metrics::{MissionMetrics, SETTLE};
use crate::outcome::ErrorStat;
use crate::outcome::Signal;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::ClosedLoop;

impl crate::outcome::judge::Metrics for RemusLoop {
    /// Tracking errors, saturation, the propeller's peak thrust, arrivals and the final
    /// depth.
    fn metrics(m: &Mission<Self>, trace: &Trace) -> Option<MissionMetrics> {
        let mut out = MissionMetrics {
            settle: SETTLE,
            peak_thrust_pct: vec![0.0],
            ..MissionMetrics::default()
        };
        let deg = 180.0 / std::f64::consts::PI;
        for a in &trace.activations {
            let mode = &m.planner.segments[a.segment].mode;
            let mut stats: [ErrorStat; 3] = Default::default();
            for k in a.row_start..a.row_end {
                let z = trace.state(k);
                let r = match trace.readout_at(k) {
                    Some(r) => RemusReadout::read(r),
                    None => RemusReadout::read(&m.system.readout(mode, trace.t[k], z)),
                };
                if k + 1 < a.row_end && r.saturated {
                    out.saturated_seconds += trace.t[k + 1] - trace.t[k];
                }
                out.peak_thrust_pct[0] = out.peak_thrust_pct[0].max(m.system.plant.thrust_percent(z).abs());
                if trace.t[k] - a.t_start < SETTLE {
                    continue;
                }
                let t = trace.t[k];
                stats[0].add(z[2] - z[FILT + 2], t);
                stats[1].add((z[4] - libm::asin(z[FILT + 4].clamp(-1.0, 1.0))) * deg, t);
                stats[2].add((z[5] - z[FILT]) * deg, t);
            }
            out.add_activation(
                &trace.behavior_names[a.behavior],
                &[Signal::Depth, Signal::Pitch, Signal::Yaw],
                &stats,
            );
        }
        Some(out.end_of_run(m, trace, 2, 3))
    }

    /// Every behavior: `nu_z` (depth, m) and `nu_psi` (heading, rad to degrees).
    fn mission_signals(&self, _b: Self::Behavior) -> Vec<(Signal, Vec<usize>, f64)> {
        vec![(Signal::Depth, vec![1], 1.0), (Signal::Yaw, vec![0], 180.0 / std::f64::consts::PI)]
    }
}

impl crate::vehicle::OwnChecks for RemusLoop {}
