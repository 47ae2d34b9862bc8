//! Mission figures of an AUV run: tracking errors per behavior, thruster saturation,
//! arrivals and surface standoff.

use crate::planner::Guard;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::auv::{AuvLoop, AuvMode};
use crate::system::ClosedLoop;
use serde::Serialize;
use std::collections::BTreeMap;

/// Largest and RMS absolute value of an error signal.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ErrorStat {
    /// Largest absolute value.
    pub max: f64,
    /// Root mean square.
    pub rms: f64,
    /// Rows counted.
    pub samples: usize,
}

impl ErrorStat {
    fn add(&mut self, x: f64) {
        self.max = self.max.max(x.abs());
        self.rms += x * x;
        self.samples += 1;
    }
    /// Adds another's rows (before [`ErrorStat::finish`]).
    fn merge(&mut self, o: &ErrorStat) {
        self.max = self.max.max(o.max);
        self.rms += o.rms;
        self.samples += o.samples;
    }
    fn finish(&mut self) {
        if self.samples > 0 {
            self.rms = (self.rms / self.samples as f64).sqrt();
        }
    }
}

/// An arrival at a waypoint: the segment, the time and the distance left.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Arrival {
    /// Planner segment that ended.
    pub segment: usize,
    /// Time (s).
    pub t: f64,
    /// Distance to its waypoint then (m).
    pub distance: f64,
}

/// What `report.json`'s `mission` holds for an AUV run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MissionMetrics {
    /// Per behavior: tracking errors against the filtered commands (state minus filtered
    /// command; SI units, angles in degrees) after the first `settle` seconds of each activation.
    pub tracking: BTreeMap<String, BTreeMap<String, ErrorStat>>,
    /// Seconds after each activation start left out of `tracking`.
    pub settle: f64,
    /// Seconds during which at least one thruster was at its limit.
    pub saturated_seconds: f64,
    /// Seconds during which B1/B3's yaw equation (4.21) was clipped or Assumption 1's
    /// horizontal-speed bound held the heading (the trace's `yaw_fallback` column).
    pub yaw_fallback_seconds: f64,
    /// Largest |thrust| of each thruster, percent of full thrust.
    pub peak_thrust_pct: [f64; 5],
    /// Arrivals at B1/B3 waypoints.
    pub arrivals: Vec<Arrival>,
    /// Depth at the end (m).
    pub final_depth: f64,
    /// B3: largest |standoff - commanded standoff| per B3 activation, after `settle` s.
    pub standoff_errors: Vec<f64>,
}

/// The tracking signals, in the order they are collected.
const SIGNALS: [&str; 5] = ["depth_m", "roll_deg", "pitch_deg", "yaw_deg", "horizontal_m"];

/// Seconds after an activation start excluded from the tracking statistics.
pub const SETTLE: f64 = 10.0;

/// The figures of AUV run `trace` of mission `m`.
pub fn auv(m: &Mission<AuvLoop>, trace: &Trace) -> MissionMetrics {
    let mut out = MissionMetrics {
        settle: SETTLE,
        ..MissionMetrics::default()
    };
    let deg = 180.0 / std::f64::consts::PI;
    let names = m.system.output_names();
    let col = |n: &str| names.iter().position(|x| x == n).expect("output exists");
    let (sat, pct0, stand, fallback) = (col("saturated"), col("T0_pct"), col("standoff"), col("yaw_fallback"));
    for a in &trace.activations {
        let mode = &m.planner.segments[a.segment].mode;
        let b = trace.behavior_names[a.behavior].clone();
        let mut stand_err: f64 = 0.0;
        let mut stats: [ErrorStat; 5] = Default::default();
        for k in a.row_start..a.row_end {
            let z = trace.state(k);
            let o = m.system.outputs(mode, trace.t[k], z);
            if k + 1 < a.row_end {
                let dt = trace.t[k + 1] - trace.t[k];
                if o[sat] > 0.0 {
                    out.saturated_seconds += dt;
                }
                if o[fallback] > 0.0 {
                    out.yaw_fallback_seconds += dt;
                }
            }
            for i in 0..5 {
                out.peak_thrust_pct[i] = out.peak_thrust_pct[i].max(o[pct0 + i].abs());
            }
            if trace.t[k] - a.t_start < SETTLE {
                continue;
            }
            stats[0].add(z[2] - z[16]);
            stats[1].add((z[3] - z[18]) * deg);
            stats[2].add((z[4] - z[20]) * deg);
            stats[3].add((z[5] - z[22]) * deg);
            if !matches!(mode, AuvMode::B2 { .. }) {
                stats[4].add((z[0] - z[12]).hypot(z[1] - z[14]));
            }
            if let AuvMode::B3 { standoff, .. } = mode {
                stand_err = stand_err.max((o[stand] - standoff).abs());
            }
        }
        if stats[0].samples > 0 {
            let entry = out.tracking.entry(b).or_default();
            for (name, s) in SIGNALS.iter().zip(&stats) {
                if s.samples > 0 {
                    entry.entry(name.to_string()).or_default().merge(s);
                }
            }
        }
        if matches!(mode, AuvMode::B3 { .. }) {
            out.standoff_errors.push(stand_err);
        }
    }
    for stats in out.tracking.values_mut() {
        stats.values_mut().for_each(ErrorStat::finish);
    }
    for (a, next) in trace.activations.iter().zip(trace.activations.iter().skip(1)) {
        if let Some(g @ Guard::Arrival { radius, .. }) = m.planner.guard(a.segment) {
            out.arrivals.push(Arrival {
                segment: a.segment,
                t: next.t_start,
                distance: radius - g.value(next.t_start, trace.state(next.row_start)),
            });
        }
    }
    out.final_depth = trace.state(trace.len() - 1)[2];
    out
}

impl MissionMetrics {
    /// A Markdown section.
    pub fn markdown(&self) -> String {
        let mut s = format!("\n## Mission\n\nTracking errors against the filtered commands, after the first {} s of each activation:\n\n| behavior | signal | max | RMS |\n|---|---|---|---|\n", self.settle);
        for (b, stats) in &self.tracking {
            for (n, e) in stats {
                s += &format!("| {b} | {n} | {:.4} | {:.4} |\n", e.max, e.rms);
            }
        }
        s += &format!(
            "\nThruster saturation: {:.2} s. Yaw command clipped or held (4.21, Assumption 1): {:.2} s. Peak thrust (% of full): {}.  \nFinal depth: {:.3} m.\n",
            self.saturated_seconds,
            self.yaw_fallback_seconds,
            self.peak_thrust_pct
                .iter()
                .map(|p| format!("{p:.1}"))
                .collect::<Vec<_>>()
                .join(", "),
            self.final_depth
        );
        if !self.arrivals.is_empty() {
            s += "\nArrivals: ";
            s += &self
                .arrivals
                .iter()
                .map(|a| format!("segment {} at t = {:.2} s, {:.3} m", a.segment, a.t, a.distance))
                .collect::<Vec<_>>()
                .join("; ");
            s += "\n";
        }
        if !self.standoff_errors.is_empty() {
            s += &format!("\nB3 standoff errors (max per leg, m): {:?}\n", self.standoff_errors);
        }
        s
    }
}
