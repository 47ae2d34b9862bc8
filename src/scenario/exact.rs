//! Fixed-length arrays read strictly: serde reads `[f64; N]` from the first `N` entries and
//! would drop the rest in silence (`attitude = [0.0, 0.0, -90.0, 5.0]` read as three
//! angles). Each field of a fixed length in a file a user writes reads through one of these,
//! so an extra or a missing entry is an error naming the field and both lengths.

use serde::de::Error;
use serde::{Deserialize, Deserializer};

fn exactly<E: Error, const N: usize>(v: Vec<f64>) -> Result<[f64; N], E> {
    let n = v.len();
    v.try_into()
        .map_err(|_| E::invalid_length(n, &format!("exactly {N} numbers").as_str()))
}

/// `[f64; N]`, exactly `N` entries.
pub fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    exactly(Vec::<f64>::deserialize(d)?)
}

/// `Option<[f64; N]>`, exactly `N` entries when given (the field needs `#[serde(default)]`).
pub fn option<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
    Option::<Vec<f64>>::deserialize(d)?.map(exactly).transpose()
}

/// `Vec<[f64; N]>`, each row exactly `N` entries.
pub fn rows<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Vec<[f64; N]>, D::Error> {
    Vec::<Vec<f64>>::deserialize(d)?.into_iter().map(exactly).collect()
}

/// `[[f64; N]; M]`, exactly `M` rows of exactly `N` entries.
pub fn matrix<'de, D: Deserializer<'de>, const M: usize, const N: usize>(d: D) -> Result<[[f64; N]; M], D::Error> {
    let rows: Vec<[f64; N]> = rows(d)?;
    let m = rows.len();
    rows.try_into()
        .map_err(|_| D::Error::invalid_length(m, &format!("exactly {M} rows").as_str()))
}
