//! What every scenario file has, whichever vehicle it is for: the [`Header`] a vehicle's
//! scenario keeps, and the macros that declare a vehicle's schema with the shared fields
//! (`scenario_schema!`) and its `[[segment]]` schema (`segment_schema!`).

use crate::fault::Fault;
use crate::outcome::Tolerances;

/// What every scenario file gives besides its mission.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Display name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The faults the file asks for.
    pub faults: Vec<Fault>,
    /// Notes the report starts with (where the dwell came from, say).
    pub notes: Vec<String>,
    /// What the mission needs (`[tolerances]`), for a vehicle with mission metrics.
    pub tolerances: Tolerances,
}

/// Declares a vehicle's scenario schema: the fields every scenario file has (`example`,
/// `name`, `description`, `t_end`, `dt`, `faults`), then the vehicle's own, every unknown
/// field refused. The vehicle's fields keep their attributes and visibility; a vehicle
/// whose campaign writes its drawn missions' files derives `serde::Serialize` on it too.
macro_rules! scenario_schema {
    ($(#[$meta:meta])* pub struct $name:ident { $($(#[$fmeta:meta])* $fvis:vis $field:ident : $ty:ty),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Debug, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            /// The vehicle (the registry reads it).
            pub example: String,
            /// Display name.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub name: Option<String>,
            /// Free text.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub description: Option<String>,
            /// Mission length (s).
            pub t_end: f64,
            /// Integration step (s).
            pub dt: f64,
            /// Faults to inject.
            #[serde(default, skip_serializing_if = "Vec::is_empty")]
            pub faults: Vec<$crate::fault::Fault>,
            $($(#[$fmeta])* $fvis $field: $ty),*
        }

        impl $name {
            /// The file's header: its name (or `default`), text and faults, and `notes`.
            pub fn header(&self, default: &str, notes: Vec<String>) -> $crate::vehicle::schema::Header {
                $crate::vehicle::schema::Header {
                    name: self.name.clone().unwrap_or_else(|| default.into()),
                    description: self.description.clone().unwrap_or_default(),
                    faults: self.faults.clone(),
                    notes,
                    tolerances: $crate::outcome::Tolerances::default(),
                }
            }
        }
    };
}
pub(crate) use scenario_schema;

/// Declares a vehicle's `[[segment]]` schema: the fields every segment has (`behavior`,
/// the name of the behavior it runs, and `duration`, how long it runs when a time ends
/// it), then the vehicle's own, every unknown field refused.
macro_rules! segment_schema {
    ($(#[$meta:meta])* $vis:vis struct $name:ident { $($(#[$fmeta:meta])* $fvis:vis $field:ident : $ty:ty),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Debug, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        $vis struct $name {
            /// The behavior it runs.
            $vis behavior: String,
            /// How long it runs (s), when a time ends it.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            $vis duration: Option<f64>,
            $($(#[$fmeta])* $fvis $field: $ty),*
        }
    };
}
pub(crate) use segment_schema;
