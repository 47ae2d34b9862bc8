//! Tables tagged by a `kind` key, read so that an error names the field inside the table.
//! serde's own tagged enums buffer the table and report an error on the table as a whole
//! (`surfaces.pool: invalid type: string "abc", expected f64` where the field was
//! `half_length`); [`body`] reads the rest of the table with its own path and hands the
//! path up inside the error ([`split`] takes it apart again in [`super::from_toml`]).

use serde::de::{DeserializeOwned, Error};

/// Brackets an inner field path at the start of an error message.
const MARK: char = '\u{1f}';

/// The tag of `table` (a string under `key`), removed from it.
pub fn take_tag<E: Error>(table: &mut toml::Table, key: &'static str, kinds: &'static [&'static str]) -> Result<String, E> {
    match table.remove(key) {
        Some(toml::Value::String(s)) => Ok(s),
        Some(other) => Err(E::custom(format!(
            "`{key}` must be a string (one of {}), got {}",
            kinds.join(", "),
            other.type_str()
        ))),
        None => Err(E::missing_field(key)),
    }
}

/// `T` from the rest of a tagged table; an error carries the path inside the table.
pub fn body<T: DeserializeOwned, E: Error>(table: toml::Table) -> Result<T, E> {
    serde_path_to_error::deserialize(super::strict::Strict(toml::Value::Table(table))).map_err(|e| {
        let path = e.path().to_string();
        let reason = e.into_inner().message().trim().to_string();
        if path == "." || path.is_empty() {
            E::custom(reason)
        } else {
            E::custom(format!("{MARK}{path}{MARK}{reason}"))
        }
    })
}

/// An error message's inner path and reason, when [`body`] put one there.
pub fn split(message: &str) -> Option<(&str, &str)> {
    let rest = message.strip_prefix(MARK)?;
    rest.split_once(MARK)
}
