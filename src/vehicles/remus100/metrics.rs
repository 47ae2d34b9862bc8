//! A REMUS 100 run's mission metrics: heading and depth errors per behavior against the
//! filtered commands, actuator saturation, the propeller's peak revolutions (percent of
//! its largest) and arrivals.

use super::closed_loop::{RemusLoop, RemusReadout, ACT, FILT};
use crate::outcome::metrics::{arrivals, MissionMetrics, SETTLE};
use crate::outcome::ErrorStat;
use crate::outcome::{Excursions, Signal};
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::ClosedLoop;

impl crate::outcome::judge::Metrics for RemusLoop {
    /// Tracking errors, saturation, the propeller's peak, arrivals and the final depth.
    fn metrics(m: &Mission<Self>, trace: &Trace) -> Option<MissionMetrics> {
        let mut out = MissionMetrics {
            settle: SETTLE,
            peak_thrust_pct: vec![0.0],
            ..MissionMetrics::default()
        };
        let deg = 180.0 / std::f64::consts::PI;
        let rpm = m.system.plant.params.propeller.max_rpm;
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
                out.peak_thrust_pct[0] = out.peak_thrust_pct[0].max(100.0 * z[ACT + 2].abs() / rpm);
                if trace.t[k] - a.t_start < SETTLE {
                    continue;
                }
                let t = trace.t[k];
                stats[0].add(z[2] - z[FILT + 2], t);
                stats[1].add((z[4] - libm::asin(z[FILT + 4].clamp(-1.0, 1.0))) * deg, t);
                stats[2].add((z[5] - z[FILT]) * deg, t);
            }
            let entry = out.tracking.entry(trace.behavior_names[a.behavior].clone()).or_default();
            for (name, s) in [Signal::Depth, Signal::Pitch, Signal::Yaw].iter().zip(&stats) {
                if s.samples > 0 {
                    entry.entry(*name).or_default().merge(s);
                }
            }
        }
        out.tracking.retain(|_, s| !s.is_empty());
        for stats in out.tracking.values_mut() {
            stats.values_mut().for_each(ErrorStat::finish);
        }
        out.arrivals = arrivals(m, trace);
        out.final_depth = trace.state(trace.len() - 1)[2];
        out.excursions = Excursions::of(m, trace, 2, 3);
        Some(out)
    }

    /// Every behavior: `nu_z` (depth, m) and `nu_psi` (heading, rad to degrees).
    fn mission_signals(&self, _b: Self::Behavior) -> Vec<(Signal, Vec<usize>, f64)> {
        vec![(Signal::Depth, vec![1], 1.0), (Signal::Yaw, vec![0], 180.0 / std::f64::consts::PI)]
    }
}

impl crate::vehicle::OwnChecks for RemusLoop {}
