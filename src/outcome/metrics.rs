//! What `report.json`'s `mission` holds for a marine vehicle's run: tracking errors per
//! behavior, thruster saturation, arrivals and surface standoff. Each vehicle computes it
//! from its own trace (`metrics` in its folder).

use crate::outcome::ErrorStat;
use serde::Serialize;
use std::collections::BTreeMap;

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

/// What `report.json`'s `mission` holds.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MissionMetrics {
    /// Per behavior: tracking errors against the filtered commands (state minus filtered
    /// command; SI units, angles in degrees) after the first `settle` seconds of each activation.
    pub tracking: BTreeMap<String, BTreeMap<crate::outcome::Signal, ErrorStat>>,
    /// Seconds after each activation start left out of `tracking`.
    pub settle: f64,
    /// Seconds during which at least one thruster was at its limit.
    pub saturated_seconds: f64,
    /// Seconds during which the controller clipped or held a command of its own (the AUV:
    /// B1/B3's yaw equation (4.21) clipped or Assumption 1's horizontal-speed bound holding
    /// the heading, the trace's `yaw_fallback` column).
    pub yaw_fallback_seconds: f64,
    /// Largest |thrust| of each thruster, percent of full thrust.
    pub peak_thrust_pct: Vec<f64>,
    /// Arrivals at B1/B3 waypoints.
    pub arrivals: Vec<Arrival>,
    /// Depth at the end (m).
    pub final_depth: f64,
    /// Surface following: largest |standoff - commanded standoff| per activation, after
    /// `settle` s.
    pub standoff_errors: Vec<f64>,
    /// The attitude and depth extremes and the unreached waypoints the outcome rules read.
    pub excursions: crate::outcome::Excursions,
    /// Each signal the mission holds a behavior to: measured worst, certified bound, tolerance.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub guarantees: Vec<crate::outcome::GuaranteeRow>,
    /// Each certified behavior's envelope rate beside the best its vertices allow.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub rates: Vec<crate::outcome::RateRow>,
}
/// Seconds after an activation start excluded from the tracking statistics.
pub const SETTLE: f64 = 10.0;

impl MissionMetrics {
    /// Merges one activation's tracking errors `stats` (of `signals`, in order) into
    /// `behavior`'s; a signal without samples is left out, and a behavior none of whose
    /// signals has one gets no entry.
    pub fn add_activation(&mut self, behavior: &str, signals: &[crate::outcome::Signal], stats: &[ErrorStat]) {
        if stats.iter().all(|s| s.samples == 0) {
            return;
        }
        let entry = self.tracking.entry(behavior.to_string()).or_default();
        for (name, s) in signals.iter().zip(stats) {
            if s.samples > 0 {
                entry.entry(*name).or_default().merge(s);
            }
        }
    }

    /// The run's end: the tracking statistics finished, the arrivals, the final depth and
    /// the excursions of `trace`, a run of `m` whose vehicle has its depth at state entry
    /// `depth` and its roll and pitch at `roll` and `roll + 1`.
    pub fn end_of_run<S: crate::system::ClosedLoop>(
        mut self,
        m: &crate::sim::Mission<S>,
        trace: &crate::sim::trace::Trace,
        depth: usize,
        roll: usize,
    ) -> Self {
        for stats in self.tracking.values_mut() {
            stats.values_mut().for_each(ErrorStat::finish);
        }
        self.arrivals = arrivals(m, trace);
        self.final_depth = trace.state(trace.len() - 1)[depth];
        self.excursions = crate::outcome::Excursions::of(m, trace, depth, roll);
        self
    }

    /// A Markdown section.
    pub fn markdown(&self) -> String {
        let mut s = format!("\n## Mission\n\nTracking errors against the filtered commands, after the first {} s of each activation:\n\n| behavior | signal | max | RMS |\n|---|---|---|---|\n", self.settle);
        for (b, stats) in &self.tracking {
            for (n, e) in stats {
                s += &format!("| {b} | {n} | {:.4} | {:.4} |\n", e.max, e.rms);
            }
        }
        s += &format!(
            "\nThruster saturation: {:.2} s. Peak thrust (% of full): {}.  \nFinal depth: {:.3} m.\n",
            self.saturated_seconds,
            self.peak_thrust_pct
                .iter()
                .map(|p| format!("{p:.1}"))
                .collect::<Vec<_>>()
                .join(", "),
            self.final_depth
        );
        if self.yaw_fallback_seconds > 0.0 {
            s += &format!(
                "\nCommands the controller clipped or held of its own (the AUV: yaw equation (4.21) clipped, or Assumption 1 holding the heading): {:.2} s.\n",
                self.yaw_fallback_seconds
            );
        }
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
        if !self.guarantees.is_empty() {
            s += "\nWhat the mission needs, what the run did and what is certified (compensated errors, after the settle time; the bound only under a departure from the theorem's assumptions):\n\n| behavior | signal | measured worst | certified bound | bound / measured | tolerance |\n|---|---|---|---|---|---|\n";
            for r in &self.guarantees {
                let (b, ratio) = match r.bound {
                    Some(b) => (format!("{b:.4}"), format!("{:.1}", b / r.measured)),
                    None => ("-".into(), "-".into()),
                };
                s += &format!(
                    "| {} | {} | {:.4} | {b} | {ratio} | {} |\n",
                    r.behavior, r.signal, r.measured, r.tolerance
                );
            }
        }
        if !self.rates.is_empty() {
            s += "\nCertified envelope rates beside the best rate the envelope's vertices allow for the same P~ (the decay rate of the error-rate claim, and the dissipation inequality's, which trades part of it for its gain):\n\n| behavior | decay alpha | vertex best | ratio | dissipation alpha | vertex best | ratio |\n|---|---|---|---|---|---|---|\n";
            let cells = |alpha: f64, best: Option<f64>| match best {
                Some(v) => format!("{alpha:.6} | {v:.6} | {:.3}", alpha / v),
                None => format!("{alpha:.6} | - | -"),
            };
            for r in &self.rates {
                let decay = r.decay.map_or("- | - | -".to_string(), |(a, b)| cells(a, b));
                s += &format!("| {} | {decay} | {} |\n", r.behavior, cells(r.certified, r.vertex_best));
            }
        }
        if !self.standoff_errors.is_empty() {
            s += &format!("\nB3 standoff errors (max per leg, m): {:?}\n", self.standoff_errors);
        }
        s
    }
}

/// The arrivals of a run at the waypoints of its arrival-guarded segments: for each such
/// activation that ended, the time it ended and the distance left.
pub fn arrivals<S: crate::system::ClosedLoop>(m: &crate::sim::Mission<S>, trace: &crate::sim::trace::Trace) -> Vec<Arrival> {
    trace
        .activations
        .iter()
        .zip(trace.activations.iter().skip(1))
        .filter_map(|(a, next)| match m.planner.guard(a.segment) {
            Some(g @ crate::planner::Guard::Arrival { radius, .. }) => Some(Arrival {
                segment: a.segment,
                t: next.t_start,
                distance: radius - g.value(next.t_start, trace.state(next.row_start)),
            }),
            _ => None,
        })
        .collect()
}
