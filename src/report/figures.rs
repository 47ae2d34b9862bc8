//! What every vehicle's figures are drawn from: a trace's named signals ([`Columns`]) and
//! the robust checks' `V~` against its bound ([`RobustSeries`]). The figures themselves are
//! the vehicles' own (`figures` in each vehicle's folder).

use super::plot::{draw, draw_plan, Panel, Series, Style};
use super::OutputError;
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::{Behavior, ClosedLoop};
use std::cell::RefCell;
use std::collections::BTreeSet;
use std::collections::HashMap;

/// Most points drawn per curve.
const MAX_POINTS: usize = 6000;

/// Every named signal (states, outputs, `V`) of a trace at a subset of its rows, with the
/// behavior active at each. A name the trace does not have is remembered, and the figures
/// that asked for it fail ([`Columns::all_found`]) instead of drawing a gap.
pub struct Columns<B> {
    /// Times.
    pub t: Vec<f64>,
    /// Active behavior of each row.
    behavior: Vec<B>,
    /// Signal name -> values.
    pub by_name: HashMap<String, Vec<f64>>,
    /// Switch times.
    pub marks: Vec<f64>,
    /// The trace rows sampled.
    pub rows: Vec<usize>,
    /// The names asked for that the trace does not have.
    unknown: RefCell<BTreeSet<String>>,
}

impl<B: Behavior> Columns<B> {
    /// Samples `trace` of mission `m` at no more than `MAX_POINTS` rows.
    pub fn new<S: ClosedLoop<Behavior = B>>(m: &Mission<S>, trace: &Trace) -> Self {
        let stride = trace.len().div_ceil(MAX_POINTS).max(1);
        let mut rows: Vec<usize> = (0..trace.len()).step_by(stride).collect();
        for a in &trace.activations {
            rows.push(a.row_start);
            rows.push(a.row_end - 1);
        }
        rows.sort_unstable();
        rows.dedup();
        let output_names = m.system.output_names();
        let mut by_name: HashMap<String, Vec<f64>> = HashMap::new();
        let mut behavior = Vec::with_capacity(rows.len());
        for &k in &rows {
            let mode = &m.planner.segments[trace.segment[k]].mode;
            behavior.push(m.system.behavior_of(mode));
            for (name, v) in trace.state_names.iter().zip(trace.state(k)) {
                by_name.entry(name.clone()).or_default().push(*v);
            }
            for (name, v) in output_names.iter().zip(m.system.outputs(mode, trace.t[k], trace.state(k))) {
                by_name.entry(name.clone()).or_default().push(v);
            }
            for (b, name) in trace.behavior_names.iter().enumerate() {
                by_name.entry(format!("V_{name}")).or_default().push(trace.v(k, b));
            }
        }
        Self {
            t: rows.iter().map(|&k| trace.t[k]).collect(),
            behavior,
            by_name,
            marks: trace.switches.iter().map(|s| s.t).collect(),
            rows,
            unknown: RefCell::new(BTreeSet::new()),
        }
    }

    /// Whether behavior `b` is active at drawn row `k`.
    pub fn is(&self, k: usize, b: B) -> bool {
        self.behavior[k] == b
    }

    /// Whether behavior `b` is active at any drawn row.
    pub fn ran(&self, b: B) -> bool {
        self.behavior.contains(&b)
    }

    /// The behavior active at drawn row `k`.
    pub fn behavior_at(&self, k: usize) -> B {
        self.behavior[k]
    }

    /// `values` with NaN where behavior `b` is active.
    pub fn except_in(&self, values: Vec<f64>, b: B) -> Vec<f64> {
        values
            .into_iter()
            .zip(&self.behavior)
            .map(|(v, &bb)| if bb == b { f64::NAN } else { v })
            .collect()
    }

    /// Signal `name` at drawn row `k` (NaN, and remembered, when the trace has no such signal).
    pub fn at(&self, name: &str, k: usize) -> f64 {
        match self.by_name.get(name) {
            Some(v) => v[k],
            None => {
                self.unknown.borrow_mut().insert(name.to_string());
                f64::NAN
            }
        }
    }

    /// `Ok` when every name asked for is a signal of the trace; else the error of the
    /// figures `files`, naming the signals.
    pub fn all_found(&self, files: &str) -> Result<(), OutputError> {
        let unknown = self.unknown.borrow();
        if unknown.is_empty() {
            return Ok(());
        }
        Err(OutputError::Draw {
            path: files.to_string(),
            reason: format!(
                "asks for {} the trace does not have",
                unknown.iter().map(|n| format!("\"{n}\"")).collect::<Vec<_>>().join(", ")
            ),
        })
    }

    /// `per_row` (one value per trace row) at the sampled rows.
    pub fn sample(&self, per_row: &[f64]) -> Vec<f64> {
        self.rows.iter().map(|&k| per_row.get(k).copied().unwrap_or(f64::NAN)).collect()
    }

    /// Signal `name` at the drawn rows times `k` (a unit change).
    pub fn scaled(&self, name: &str, k: f64) -> Vec<f64> {
        self.get(name).into_iter().map(|v| v * k).collect()
    }

    /// The values of `name` (NaN, and remembered, when the trace has no such signal).
    pub fn get(&self, name: &str) -> Vec<f64> {
        match self.by_name.get(name) {
            Some(v) => v.clone(),
            None => {
                self.unknown.borrow_mut().insert(name.to_string());
                vec![f64::NAN; self.t.len()]
            }
        }
    }

    /// The values of `name` where behavior `b` is active, NaN elsewhere.
    pub fn only_in(&self, name: &str, b: B) -> Vec<f64> {
        self.get(name)
            .into_iter()
            .zip(&self.behavior)
            .map(|(v, &bb)| if bb == b { v } else { f64::NAN })
            .collect()
    }

    /// A curve of these values against time.
    pub fn series(&self, label: &str, y: Vec<f64>, style: Style) -> Series {
        Series {
            label: label.to_string(),
            x: self.t.clone(),
            y,
            style,
        }
    }
}

/// `V~` of the active behavior and its certified ISS bound at every trace row
/// ([`crate::checks::robust::series`]).
pub struct RobustSeries {
    /// `V~`.
    pub v: Vec<f64>,
    /// The bound `B` with `iss_trace`'s allowance: the limit the check holds `V~` to.
    pub bound: Vec<f64>,
}

/// The two horizontal lines `+limit` and `-limit` across a panel.
pub fn limits<B: Behavior>(c: &Columns<B>, label: &str, limit: f64) -> [Series; 2] {
    let line = |v: f64| vec![v; c.t.len()];
    [
        c.series(&format!("+{label}"), line(limit), Style::Limit),
        c.series(&format!("-{label}"), line(-limit), Style::Limit),
    ]
}

/// `log10 x`, NaN for `x <= 0` (a gap in the curve, not a line to minus infinity).
pub fn log10_or_gap(x: f64) -> f64 {
    if x > 0.0 {
        libm::log10(x)
    } else {
        f64::NAN
    }
}

/// The two Lyapunov panels every structured vehicle draws: `V` of the active behavior, and
/// `V~` against its certified ISS bound (both `log10`).
pub fn lyapunov_panels<B: Behavior>(c: &Columns<B>, trace: &Trace, robust: &RobustSeries) -> [Panel; 2] {
    let active_v: Vec<f64> = (0..c.t.len())
        .map(|k| c.at(&format!("V_{}", trace.behavior_names[c.behavior[k].index()]), k))
        .collect();
    let log = |v: &[f64]| -> Vec<f64> { c.sample(v).into_iter().map(log10_or_gap).collect() };
    // one curve per behavior that ran, in its own colour: the panel says which is active
    let by_behavior = |label: &str, v: &[f64]| -> Vec<Series> {
        B::ALL
            .iter()
            .filter(|&&b| c.ran(b))
            .map(|&b| {
                let only = (0..c.t.len()).map(|k| if c.is(k, b) { v[k] } else { f64::NAN }).collect();
                c.series(&format!("{label} ({})", b.name()), only, Style::Other(b.index()))
            })
            .collect()
    };
    let v_log: Vec<f64> = active_v.into_iter().map(log10_or_gap).collect();
    let mut tilde = by_behavior("V~", &log(&robust.v));
    tilde.push(c.series("certified bound B(t) + the check's allowance", log(&robust.bound), Style::Filtered));
    [
        Panel {
            title: "Lyapunov function of the active behavior (log10), coloured by behavior".into(),
            y_label: "log10 V".into(),
            series: by_behavior("V", &v_log),
        },
        Panel {
            title: "V~ of the active behavior (less any saturation response) and its ISS bound (log10)".into(),
            y_label: "log10 V~".into(),
            series: tilde,
        },
    ]
}

/// Draws the plan view `(file, title, x label, panel)` and each `(file, title, panels)`
/// against time, with the switch marks, into `dir`; returns the file names.
pub fn draw_all<B: Behavior>(
    dir: &std::path::Path,
    c: &Columns<B>,
    plan: (&str, &str, &str, Panel),
    figures: &[(&str, &str, &[Panel])],
) -> Result<Vec<String>, OutputError> {
    let (name, title, x_label, panel) = plan;
    draw_plan(&dir.join(name), title, x_label, &panel)?;
    let mut files = vec![name.to_string()];
    for (name, title, panels) in figures {
        draw(&dir.join(name), title, "time (s)", panels, &c.marks)?;
        files.push(name.to_string());
    }
    c.all_found(&files.join(", "))?;
    Ok(files)
}
