//! A run's trace rows in memory, by column: what `trace.csv` is written from and what a
//! caller that reads a run in memory (the Python package) gets.

/// The rows `trace.csv` holds, by column: the behavior active at each row, then every
/// numeric column (`t`, `segment`, the states, the outputs, `V` of every behavior).
#[derive(Clone, Debug, PartialEq)]
pub struct TraceTable {
    /// The active behavior's name at each row.
    pub behavior: Vec<String>,
    /// The numeric columns' names, in `trace.csv`'s order (without `behavior`).
    pub names: Vec<String>,
    /// Each numeric column's values, one per row.
    pub columns: Vec<Vec<f64>>,
}
