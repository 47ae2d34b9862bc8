//! `trace.csv`: one row per output instant, with every state, the closed loop's outputs
//! (commands, control) and `V` of every behavior. Units are documented in
//! `docs/TRACE.md`.

use super::table::TraceTable;
use super::{write_atomic, OutputError};
use crate::sim::trace::Trace;
use crate::sim::Mission;
use crate::system::ClosedLoop;
use std::path::Path;

/// Default time between output rows (s): 100 Hz, plus the rows on both sides of every
/// switch (`cfbs run --trace-period` sets another).
pub const OUTPUT_PERIOD: f64 = 0.01;

/// The rows written: the first at or after each multiple of `period`, and the first and
/// last row of every activation.
pub fn output_rows(trace: &Trace, period: f64) -> Vec<usize> {
    let mut keep = vec![false; trace.len()];
    for a in &trace.activations {
        keep[a.row_start] = true;
        keep[a.row_end - 1] = true;
    }
    // a row within a millionth of a period before a multiple counts as on it (time is a
    // sum of steps and carries rounding)
    let slack = 1e-6;
    let mut next = 0.0;
    for (k, &t) in trace.t.iter().enumerate() {
        if t / period >= next - slack {
            keep[k] = true;
            next = (t / period + slack).floor() + 1.0;
        }
    }
    (0..trace.len()).filter(|&k| keep[k]).collect()
}

/// The rows of `trace` of mission `m` at `period` ([`output_rows`]), by column.
pub fn trace_table<S: ClosedLoop>(m: &Mission<S>, trace: &Trace, period: f64) -> TraceTable {
    let mut names = vec!["t".to_string(), "segment".into()];
    names.extend(trace.state_names.iter().cloned());
    names.extend(m.system.output_names());
    names.extend(trace.behavior_names.iter().map(|b| format!("V_{b}")));
    let rows = output_rows(trace, period);
    let mut columns = vec![Vec::with_capacity(rows.len()); names.len()];
    let mut behavior = Vec::with_capacity(rows.len());
    for k in rows {
        let seg = trace.segment[k];
        let mode = &m.planner.segments[seg].mode;
        behavior.push(trace.behavior_names[crate::system::Behavior::index(m.system.behavior_of(mode))].clone());
        let outputs = m.system.outputs(mode, trace.t[k], trace.state(k));
        let values = [trace.t[k], seg as f64]
            .into_iter()
            .chain(trace.state(k).iter().copied())
            .chain(outputs)
            .chain((0..trace.behavior_names.len()).map(|b| trace.v(k, b)));
        for (column, v) in columns.iter_mut().zip(values) {
            column.push(v);
        }
    }
    TraceTable { behavior, names, columns }
}

/// The CSV text of `trace` of mission `m`, a row every `period` seconds.
pub fn trace_csv<S: ClosedLoop>(m: &Mission<S>, trace: &Trace, period: f64) -> Result<Vec<u8>, OutputError> {
    let table = trace_table(m, trace, period);
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![table.names[0].clone(), "behavior".into()];
    header.extend(table.names[1..].iter().cloned());
    w.write_record(&header).map_err(|e| OutputError::encode("trace.csv", e))?;
    for (k, behavior) in table.behavior.iter().enumerate() {
        let cell = |c: &Vec<f64>| format!("{}", c[k]);
        let mut rec = vec![cell(&table.columns[0]), behavior.clone()];
        rec.extend(table.columns[1..].iter().map(cell));
        w.write_record(&rec).map_err(|e| OutputError::encode("trace.csv", e))?;
    }
    w.into_inner().map_err(|e| OutputError::encode("trace.csv", e))
}

/// Writes `trace.csv` into `path` atomically.
pub fn write_trace<S: ClosedLoop>(path: &Path, m: &Mission<S>, trace: &Trace, period: f64) -> Result<(), OutputError> {
    let bytes = trace_csv(m, trace, period)?;
    write_atomic(path, &bytes).map_err(|e| OutputError::io(path, e))
}
