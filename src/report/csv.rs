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

/// The numeric columns of `trace` of mission `m`, in `trace.csv`'s order without
/// `behavior`: `t`, `segment`, the states, the outputs, `V` of every behavior.
fn column_names<S: ClosedLoop>(m: &Mission<S>, trace: &Trace) -> Vec<String> {
    let mut names = vec!["t".to_string(), "segment".into()];
    names.extend(trace.state_names.iter().cloned());
    names.extend(m.system.output_names());
    names.extend(trace.behavior_names.iter().map(|b| format!("V_{b}")));
    names
}

/// Trace row `k`: the active behavior's name and the numeric columns' values.
fn row<'a, S: ClosedLoop>(m: &Mission<S>, trace: &'a Trace, k: usize) -> (&'a str, Vec<f64>) {
    let seg = trace.segment[k];
    let mode = &m.planner.segments[seg].mode;
    let behavior = &trace.behavior_names[crate::system::Behavior::index(m.system.behavior_of(mode))];
    let mut values = vec![trace.t[k], seg as f64];
    values.extend_from_slice(trace.state(k));
    values.extend(m.system.outputs(mode, trace.t[k], trace.state(k)));
    values.extend((0..trace.behavior_names.len()).map(|b| trace.v(k, b)));
    (behavior, values)
}

/// The rows of `trace` of mission `m` at `period` ([`output_rows`]), by column.
pub fn trace_table<S: ClosedLoop>(m: &Mission<S>, trace: &Trace, period: f64) -> TraceTable {
    let names = column_names(m, trace);
    let rows = output_rows(trace, period);
    let mut columns = vec![Vec::with_capacity(rows.len()); names.len()];
    let mut behavior = Vec::with_capacity(rows.len());
    for k in rows {
        let (b, values) = row(m, trace, k);
        behavior.push(b.to_string());
        for (column, v) in columns.iter_mut().zip(values) {
            column.push(v);
        }
    }
    TraceTable { behavior, names, columns }
}

/// The CSV text of numeric columns `names` and `rows` (each the active behavior and the
/// values): `t`, then `behavior`, then the rest.
fn csv_of<'a>(names: &[String], rows: impl Iterator<Item = (&'a str, Vec<f64>)>) -> Result<Vec<u8>, OutputError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![names[0].as_str(), "behavior"];
    header.extend(names[1..].iter().map(String::as_str));
    w.write_record(&header).map_err(|e| OutputError::encode("trace.csv", e))?;
    for (behavior, values) in rows {
        let mut rec = vec![format!("{}", values[0]), behavior.to_string()];
        rec.extend(values[1..].iter().map(|v| format!("{v}")));
        w.write_record(&rec).map_err(|e| OutputError::encode("trace.csv", e))?;
    }
    w.into_inner().map_err(|e| OutputError::encode("trace.csv", e))
}

/// The CSV text of `trace` of mission `m`, a row every `period` seconds, written row by
/// row (no table of the whole trace is held beside it).
pub fn trace_csv<S: ClosedLoop>(m: &Mission<S>, trace: &Trace, period: f64) -> Result<Vec<u8>, OutputError> {
    let names = column_names(m, trace);
    csv_of(&names, output_rows(trace, period).into_iter().map(|k| row(m, trace, k)))
}

/// The CSV text of a table [`trace_table`] made: the same text as [`trace_csv`] of its
/// trace and period, without evaluating the outputs again.
fn table_csv(table: &TraceTable) -> Result<Vec<u8>, OutputError> {
    let rows = (table.behavior.iter().enumerate()).map(|(k, b)| (b.as_str(), table.columns.iter().map(|c| c[k]).collect()));
    csv_of(&table.names, rows)
}

/// Writes `trace.csv` into `path` atomically: from `table` when the run keeps one, else
/// from `trace` of mission `m` at `period`.
pub fn write_trace<S: ClosedLoop>(
    path: &Path,
    m: &Mission<S>,
    trace: &Trace,
    period: f64,
    table: Option<&TraceTable>,
) -> Result<(), OutputError> {
    let bytes = match table {
        Some(t) => table_csv(t)?,
        None => trace_csv(m, trace, period)?,
    };
    write_atomic(path, &bytes).map_err(|e| OutputError::io(path, e))
}
