//! Figures in JSON: a number, or the strings `"NaN"`, `"inf"` and `"-inf"` (JSON has no
//! such numbers), so that a record reads back bit for bit (`missions.jsonl`, `summary.json`).

use super::margin::Margin;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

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

/// A check's `(figure, time)` (each a figure as above).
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

/// A mission's margins (each a figure as above).
pub mod margins {
    use super::*;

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
