//! `missions.jsonl`: every mission's result, one JSON line each in mission order, so that a
//! campaign folder's `summary.json` follows from its missions and a merge can rebuild it
//! (and audit a mission by simulating it again: missions are deterministic to the bit).
//! `shard.json` holds the file's SHA-256. Figures that are not finite numbers are written
//! as the strings `"NaN"`, `"inf"` and `"-inf"` (JSON has no such numbers), so a record
//! reads back bit for bit.

use super::summary::MissionResult;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The file's name in a campaign folder.
pub const FILE: &str = "missions.jsonl";

/// The records as the file's bytes (one line each, in the order given).
pub fn encode(records: &[MissionResult]) -> Result<Vec<u8>, serde_json::Error> {
    let mut out = Vec::new();
    for r in records {
        serde_json::to_writer(&mut out, r)?;
        out.push(b'\n');
    }
    Ok(out)
}

/// The records of a file's bytes; `Err` names the line (1-based) and the reason.
pub fn decode(bytes: &[u8]) -> Result<Vec<MissionResult>, (usize, String)> {
    let text = std::str::from_utf8(bytes).map_err(|e| (0, format!("not UTF-8: {e}")))?;
    if !text.is_empty() && !text.ends_with('\n') {
        return Err((text.lines().count(), "the last line is cut off (no newline)".into()));
    }
    text.lines()
        .enumerate()
        .map(|(i, line)| {
            let mut de = serde_json::Deserializer::from_str(line);
            serde_path_to_error::deserialize(&mut de).map_err(|e| (i + 1, format!("field {}: {}", e.path(), e.inner())))
        })
        .collect()
}

/// SHA-256 (hex) of the file's bytes.
pub fn sha256(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// A figure: a number, or `"NaN"`, `"inf"`, `"-inf"`.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum Figure {
    Number(f64),
    Word(String),
}

fn to_figure(x: f64) -> Figure {
    match x {
        x if x.is_finite() => Figure::Number(x),
        x if x.is_nan() => Figure::Word("NaN".into()),
        x if x > 0.0 => Figure::Word("inf".into()),
        _ => Figure::Word("-inf".into()),
    }
}

fn from_figure<E: serde::de::Error>(f: Figure) -> Result<f64, E> {
    match f {
        Figure::Number(x) => Ok(x),
        Figure::Word(w) => match w.as_str() {
            "NaN" => Ok(f64::NAN),
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            _ => Err(E::custom(format!("{w:?} is not a figure (a number, \"NaN\", \"inf\" or \"-inf\")"))),
        },
    }
}

/// A check's `(figure, time)` ([`Figure`] each).
pub mod figure_at {
    use super::*;

    /// Writes the pair.
    pub fn serialize<S: Serializer>(x: &Option<(f64, Option<f64>)>, s: S) -> Result<S::Ok, S::Error> {
        x.map(|(v, t)| (to_figure(v), t.map(to_figure))).serialize(s)
    }

    /// Reads the pair.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<(f64, Option<f64>)>, D::Error> {
        Option::<(Figure, Option<Figure>)>::deserialize(d)?
            .map(|(v, t)| Ok((from_figure(v)?, t.map(from_figure).transpose()?)))
            .transpose()
    }
}

/// A mission's margins ([`Figure`] each).
pub mod margins {
    use super::*;
    use crate::campaign::margin::Margin;

    /// Writes the margins.
    pub fn serialize<S: Serializer>(x: &[(Margin, f64)], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(x.iter().map(|(m, v)| (m, to_figure(*v))))
    }

    /// Reads the margins.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(Margin, f64)>, D::Error> {
        Vec::<(Margin, Figure)>::deserialize(d)?
            .into_iter()
            .map(|(m, v)| Ok((m, from_figure(v)?)))
            .collect()
    }
}
