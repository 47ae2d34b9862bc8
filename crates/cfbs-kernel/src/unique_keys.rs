//! A JSON document with a key twice in one object is refused: serde reads such an object
//! last-wins, so a reader of the file and the kernel could disagree about what was
//! certified (`"k_ne": "5", "k_ne": "0.2"` checks as 0.2). This pass walks the whole
//! document once, before it is read, and names the first repeated key and where it is.
//! A claim's `solver` notes, which the kernel never parses ([`crate::certificate::SolverNotes`]),
//! are skipped the way the reader skips them, so the walk reads exactly what the reader does.

use serde::de::{DeserializeSeed, Error, MapAccess, SeqAccess, Visitor};
use std::cell::RefCell;
use std::collections::HashSet;

/// What a walk over a document found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Walked {
    /// No key twice in one object.
    Clean,
    /// The first repeated key: the object's path and the key.
    Repeat(String, String),
    /// The walk could not finish (not JSON, or nested too deep), for this reason: the
    /// document must not be accepted unless the reader refuses it too.
    Unread(String),
}

/// Walks `bytes` (JSON) for a key repeated within one object.
pub fn walk(bytes: &[u8]) -> Walked {
    let found = RefCell::new(None);
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let result = Walk {
        path: String::new(),
        found: &found,
    }
    .deserialize(&mut de);
    match (found.into_inner(), result) {
        (Some((path, key)), _) => Walked::Repeat(path, key),
        (None, Ok(())) => Walked::Clean,
        (None, Err(e)) => Walked::Unread(e.to_string()),
    }
}

struct Walk<'a> {
    path: String,
    found: &'a RefCell<Option<(String, String)>>,
}

impl Walk<'_> {
    /// Whether this object is a claim (`claims[N]`), whose `solver` notes are not read.
    fn in_claim(&self) -> bool {
        self.path
            .strip_prefix("claims[")
            .and_then(|r| r.strip_suffix(']'))
            .is_some_and(|n| n.bytes().all(|b| b.is_ascii_digit()))
    }
}

impl<'de> DeserializeSeed<'de> for Walk<'_> {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Walk<'_> {
    type Value = ();

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E>(self, _: bool) -> Result<(), E> {
        Ok(())
    }
    fn visit_i64<E>(self, _: i64) -> Result<(), E> {
        Ok(())
    }
    fn visit_u64<E>(self, _: u64) -> Result<(), E> {
        Ok(())
    }
    fn visit_f64<E>(self, _: f64) -> Result<(), E> {
        Ok(())
    }
    fn visit_str<E>(self, _: &str) -> Result<(), E> {
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<(), A::Error> {
        let mut i = 0usize;
        while a
            .next_element_seed(Walk {
                path: format!("{}[{i}]", self.path),
                found: self.found,
            })?
            .is_some()
        {
            i += 1;
        }
        Ok(())
    }

    fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<(), A::Error> {
        let mut seen = HashSet::new();
        while let Some(key) = a.next_key::<String>()? {
            let path = if self.path.is_empty() {
                key.clone()
            } else {
                format!("{}.{key}", self.path)
            };
            if !seen.insert(key.clone()) {
                *self.found.borrow_mut() = Some((if self.path.is_empty() { "(file)".into() } else { self.path.clone() }, key));
                return Err(A::Error::custom("a repeated key"));
            }
            if key == "solver" && self.in_claim() {
                a.next_value::<serde::de::IgnoredAny>()?;
                continue;
            }
            a.next_value_seed(Walk { path, found: self.found })?;
        }
        Ok(())
    }
}
