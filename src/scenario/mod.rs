//! Scenario files (TOML): a mission for one of the examples, read into a closed loop, a
//! planner and a simulation set-up, with every field checked.
//!
//! A bad file gives a [`ScenarioError`] naming the file, the field (as a dotted path, e.g.
//! `b1.k1`) and the reason; nothing panics.

use crate::fault::Fault;
use std::fmt;
use std::path::Path;

/// The paper's 60 s second-order mission (sec. 2.5).
pub const SECOND_ORDER_PAPER: &str = include_str!("../../scenarios/second_order_paper.toml");

/// The default scenario `cfbs demo` runs: the AUV's triangle in the pool (sec. 5.2.1).
pub const DEFAULT_SCENARIO: &str = include_str!("../../scenarios/auv_triangle.toml");

/// The AUV's B3 over the pool bottom (sec. 5.3.1): where the certificates' proofs through
/// the code find B3.
pub const AUV_SURFACE: &str = include_str!("../../scenarios/auv_surface.toml");

/// The BlueROV2 Heavy's lawn-mower survey: where the certificates' proofs through the code
/// find the BlueROV2's behaviors.
pub const BLUEROV2_SURVEY: &str = include_str!("../../scenarios/bluerov2_survey.toml");

/// The REMUS 100's lawn-mower survey: where the certificates' proofs through the code find
/// the REMUS 100's behaviors.
pub const REMUS100_SURVEY: &str = include_str!("../../scenarios/remus100_survey.toml");

/// Files the embedded scenarios refer to, by their path relative to `scenarios/`.
pub const EMBEDDED_FILES: [(&str, &str); 6] = [
    ("vehicles/cetus2.toml", include_str!("../../scenarios/vehicles/cetus2.toml")),
    ("gains/paper.toml", include_str!("../../scenarios/gains/paper.toml")),
    (
        "vehicles/bluerov2_heavy.toml",
        include_str!("../../scenarios/vehicles/bluerov2_heavy.toml"),
    ),
    ("gains/bluerov2.toml", include_str!("../../scenarios/gains/bluerov2.toml")),
    ("vehicles/remus100.toml", include_str!("../../scenarios/vehicles/remus100.toml")),
    ("gains/remus100.toml", include_str!("../../scenarios/gains/remus100.toml")),
];

/// The embedded files with `name` read as `text` instead: the files a built-in scenario
/// flies another gains file with ([`Files::Memory`] of them).
pub fn embedded_with(name: &str, text: &str) -> Vec<(String, String)> {
    EMBEDDED_FILES
        .iter()
        .map(|(n, t)| (n.to_string(), if *n == name { text.to_string() } else { t.to_string() }))
        .collect()
}

/// Where a scenario's referenced files (vehicle, gains) are read from.
#[derive(Clone, Copy, Debug)]
pub enum Files<'a> {
    /// A folder on disk (the scenario file's).
    Folder(&'a Path),
    /// The files embedded in the binary ([`EMBEDDED_FILES`]).
    Embedded,
    /// Files held in memory as `(name, text)` (a campaign's drawn missions).
    Memory(&'a [(String, String)]),
}

impl Files<'_> {
    /// The text of `name`.
    pub fn read(&self, name: &str) -> Result<String, FieldError> {
        match self {
            Files::Folder(dir) => {
                let p = dir.join(name);
                crate::input::read_text(&p).map_err(|e| FieldError::new(name, format!("cannot read {}: {e}", p.display())))
            }
            Files::Embedded => EMBEDDED_FILES
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, t)| t.to_string())
                .ok_or_else(|| FieldError::new(name, "no such embedded file")),
            Files::Memory(files) => files
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, t)| t.clone())
                .ok_or_else(|| FieldError::new(name, "no such file")),
        }
    }

    /// The bytes of `name` (a binary file: a mesh), at most `limit` of them.
    pub fn read_bytes(&self, name: &str, limit: u64) -> Result<Vec<u8>, FieldError> {
        let Files::Folder(dir) = self else {
            return self.read(name).map(String::into_bytes);
        };
        let p = dir.join(name);
        let err = |e: std::io::Error| FieldError::new(name, format!("cannot read {}: {e}", p.display()));
        let len = std::fs::metadata(&p).map_err(err)?.len();
        if len > limit {
            return Err(FieldError::new(
                name,
                format!("{} is {len} bytes, more than the {limit} allowed", p.display()),
            ));
        }
        crate::input::read_bytes(&p).map_err(err)
    }
}

/// A rejected scenario: which file, which field, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The file (or `<embedded>`).
    pub file: String,
    /// Dotted path of the field, or `line N` when only the position is known.
    pub field: String,
    /// What is wrong.
    pub reason: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}: {}", self.file, self.field, self.reason)
    }
}

impl std::error::Error for ScenarioError {}

pub use crate::kernel::FieldError;
pub use limits::{finite, nonnegative, positive};

pub mod exact;
pub mod limits;
pub mod strict;
pub mod tagged;

/// The `[planner]` table of a mission file.
#[derive(Clone, Debug, Default, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlanner {
    /// Required minimum time between switches (s); AUV missions default to the gains
    /// file's certified `[auv.planner]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_dwell: Option<f64>,
    /// Guard hysteresis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hysteresis: Option<f64>,
    /// Arrival tolerance of waypoint guards (AUV missions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arrival_radius: Option<f64>,
    /// Window of the Zeno count (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zeno_window: Option<f64>,
    /// The run stops after this many switches.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_switches: Option<usize>,
}

/// The dwell a scenario flies: its `[planner]`'s `min_dwell` and `hysteresis` where it sets
/// them, else the certified `[<table>.planner]` of its gains file `gains`, with a line for
/// the report that says which (a dwell other than the certified one is flown, and the
/// certificate's zeno claim does not cover the run).
#[derive(Clone, Debug, PartialEq)]
pub struct FlownDwell {
    /// Minimum time between switches (s).
    pub min_dwell: f64,
    /// Guard hysteresis.
    pub hysteresis: f64,
    /// Where they come from, in words.
    pub source: String,
}

impl FlownDwell {
    /// The dwell `planner` flies against the `certified` one of `table` in `gains`.
    pub fn of(planner: &RawPlanner, certified: Option<&crate::kernel::gains::Dwell>, table: &str, gains: &str) -> Result<Self, FieldError> {
        let certified = certified.map(crate::gains::DwellSpec::from);
        let min_dwell = match (planner.min_dwell, certified) {
            (Some(x), _) => limits::positive_at_most("planner.min_dwell", x, limits::MAX_TIME, "s")?,
            (None, Some(c)) => c.min_dwell,
            (None, None) => {
                return Err(FieldError::new(
                    "planner.min_dwell",
                    format!("missing, and the gains file {gains} has no [{table}.planner] min_dwell"),
                ))
            }
        };
        let hysteresis = match (planner.hysteresis, certified) {
            (Some(h), _) => limits::nonnegative_at_most("planner.hysteresis", h, limits::MAX_DISTANCE, "m")?,
            (None, Some(c)) => c.hysteresis,
            (None, None) => 0.0,
        };
        let source = match certified {
            Some(c) if c.min_dwell == min_dwell && c.hysteresis == hysteresis => {
                format!("planner dwell {min_dwell} s, hysteresis {hysteresis}: the certified [{table}.planner] of {gains}")
            }
            Some(c) => format!(
                "planner dwell {min_dwell} s, hysteresis {hysteresis} from the scenario's [planner]: NOT the certified [{table}.planner] of {gains} (min_dwell {} s, hysteresis {}), so the certificate's zeno claim does not cover this run",
                c.min_dwell, c.hysteresis
            ),
            None => format!("planner dwell {min_dwell} s from the scenario's [planner]; {gains} certifies no dwell"),
        };
        Ok(FlownDwell {
            min_dwell,
            hysteresis,
            source,
        })
    }
}

impl RawPlanner {
    /// The arrival radius (m), `default` if absent: positive, within
    /// [`limits::MAX_DISTANCE`].
    pub fn arrival_radius_or(&self, default: f64) -> Result<f64, FieldError> {
        let r = self.arrival_radius.unwrap_or(default);
        limits::positive_at_most("planner.arrival_radius", r, limits::MAX_DISTANCE, "m")
    }

    /// The Zeno count's window (s), `default` if absent: positive, within
    /// [`limits::MAX_TIME`].
    pub fn zeno_window_or(&self, default: f64) -> Result<f64, FieldError> {
        let w = self.zeno_window.unwrap_or(default);
        limits::positive_at_most("planner.zeno_window", w, limits::MAX_TIME, "s")
    }
}

/// Default of `planner.max_switches`.
pub const DEFAULT_MAX_SWITCHES: usize = 10_000;

/// Applies the faults named in the file and on the command line (each once).
pub fn merge_faults(file_faults: &[Fault], extra: &[Fault]) -> Vec<Fault> {
    let mut all = file_faults.to_vec();
    for f in extra {
        if !all.contains(f) {
            all.push(*f);
        }
    }
    all
}

/// Turns a TOML error into a field error: the dotted key at the error's position when it
/// can be found, else its line.
/// The longest field path an error message quotes.
const MAX_PATH: usize = 200;

/// The 1-based line of byte `at` in `text` (`\n`, `\r\n` and a lone `\r` each end a line).
fn line_of(text: &str, at: usize) -> usize {
    let head = &text.as_bytes()[..at.min(text.len())];
    1 + head
        .iter()
        .enumerate()
        .filter(|&(i, &c)| c == b'\n' || c == b'\r' && head.get(i + 1) != Some(&b'\n'))
        .count()
}

/// ` at `TEXT`` for the text a parse error points at (a duplicate key, say), when it is
/// short and on one line; else nothing.
fn quote(text: &str, span: std::ops::Range<usize>) -> String {
    match text.get(span) {
        Some(t) if !t.trim().is_empty() && t.len() <= 60 && !t.contains(['\n', '\r']) => format!(" at `{}`", t.trim()),
        _ => String::new(),
    }
}

/// Deserializes a TOML file's text into `T`, every struct from a table ([`strict`]); an
/// error names the field's full path (from the deserializer, not from the text) and the line.
pub fn from_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, FieldError> {
    let at_line = |span: Option<std::ops::Range<usize>>| span.map(|s| format!(" (line {})", line_of(text, s.start))).unwrap_or_default();
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let quoted = e.span().map(|s| quote(text, s)).unwrap_or_default();
        FieldError::new(
            "(file)",
            format!("{}{quoted}{}", e.message().trim().replace('\n', " "), at_line(e.span())),
        )
    })?;
    serde_path_to_error::deserialize(strict::Strict(de)).map_err(|e| {
        let mut path = e.path().to_string();
        if path == "." || path == "?" {
            path = "(file)".into();
        }
        if path.len() > MAX_PATH {
            let cut = (0..=MAX_PATH).rev().find(|&i| path.is_char_boundary(i)).unwrap_or(0);
            path = format!("{}...", &path[..cut]);
        }
        let inner = e.into_inner();
        let message = inner.message().trim().replace('\n', " ");
        let (path, message) = match tagged::split(&message) {
            Some((field, reason)) if path == "(file)" => (field.to_string(), reason.to_string()),
            Some((field, reason)) => (format!("{path}.{field}"), reason.to_string()),
            None => (path, message.clone()),
        };
        FieldError::new(path, format!("{message}{}", at_line(inner.span())))
    })
}

/// Deserializes a parsed table (a campaign file's `[planner]`, say) into `T` as
/// [`from_toml`] reads a file's, every struct from a table; an error names the field's
/// path under `field`.
pub fn from_table<T: serde::de::DeserializeOwned>(table: toml::Table, field: &str) -> Result<T, FieldError> {
    serde_path_to_error::deserialize(strict::Strict(toml::Value::Table(table))).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let message = inner.message().trim().replace('\n', " ");
        let at = |p: &str| {
            if p == "." || p == "?" || p.is_empty() {
                field.to_string()
            } else {
                format!("{field}.{p}")
            }
        };
        match tagged::split(&message) {
            Some((inner_path, reason)) => FieldError::new(format!("{}.{inner_path}", at(&path)), reason),
            None => FieldError::new(at(&path), message.clone()),
        }
    })
}

/// Reads the TOML file `name` (a vehicle file, say) from `files` into `T`; an error is on
/// `field` and names the file and the path inside it ([`in_file`]).
pub fn read_toml<T: serde::de::DeserializeOwned>(files: Files<'_>, name: &str, field: &str) -> Result<T, FieldError> {
    let text = files.read(name).map_err(|e| FieldError::new(field, e.to_string()))?;
    from_toml(&text).map_err(|e| in_file(field, name, e))
}

/// An error `e` inside the file `name` that the scenario's `field` refers to: on the path
/// `field.PATH` inside the file, naming the file (`vehicle.m: in "v.toml": ...`) or, for an
/// error of the whole file, on `field`, saying it is not the file `field` needs.
pub fn in_file(field: &str, name: &str, e: FieldError) -> FieldError {
    if e.field == "(file)" {
        FieldError::new(field, format!("\"{name}\" is not a readable {field} file: {}", e.reason))
    } else {
        FieldError::new(format!("{field}.{}", e.field), format!("in \"{name}\": {}", e.reason))
    }
}

/// The most integration steps (`t_end / dt`) a run may take: the trace keeps every step,
/// so a run is bounded before it starts (2,000,000 steps of the AUV's 49 states are about
/// 0.8 GB of trace).
pub const MAX_STEPS: f64 = 2e6;

/// The simulator's settings, checked: `dt` and `t_end` finite and positive, `t_end` at most
/// [`limits::MAX_TIME`], `dt <= t_end`,
/// and at most [`MAX_STEPS`] steps.
pub fn sim_config(dt: f64, t_end: f64, max_switches: usize) -> Result<crate::sim::SimConfig, FieldError> {
    let dt = positive("dt", dt)?;
    let t_end = limits::positive_at_most("t_end", t_end, limits::MAX_TIME, "s")?;
    if dt > t_end {
        return Err(FieldError::new("dt", format!("{dt} s is longer than the run (t_end = {t_end} s)")));
    }
    let steps = t_end / dt;
    if steps > MAX_STEPS {
        return Err(FieldError::new(
            "t_end",
            format!("t_end / dt = {steps:.3e} steps; a run takes at most {MAX_STEPS:.0e} (raise dt or shorten t_end)"),
        ));
    }
    Ok(crate::sim::SimConfig { dt, t_end, max_switches })
}
