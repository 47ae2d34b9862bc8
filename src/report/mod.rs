//! Writing a run's results: `trace.csv`, `report.json`, `report.md`, `report.html` and PNG figures, each
//! written to a temporary file and renamed into place, so that no output is half-written.

pub mod csv;
pub mod envelope;
pub mod figures;
pub mod html;
pub mod plot;
pub mod staging;
pub mod table;

use crate::checks::CheckResult;
use crate::sim::trace::Switch;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Simulation figures of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimStats {
    /// Accepted integration steps (all runs of the scenario).
    pub steps: usize,
    /// Wall-clock seconds spent simulating.
    pub seconds: f64,
    /// `steps / seconds`.
    pub steps_per_second: f64,
}

/// A run's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RunVerdict {
    /// Every check was judged, and passed.
    Passed,
    /// A check failed.
    Failed,
    /// No check failed, but at least one was not applicable (outside the theorem's
    /// assumptions) and no robust check judged the run in its place: the run is not
    /// verified. Never "passed".
    NotVerified,
}

/// Whether a check is not applicable and nothing judged its claim instead.
fn unjudged(c: &CheckResult) -> bool {
    c.status == crate::checks::Status::OutsideAssumptions && c.covered_by.is_none()
}

/// `name -> counterpart` for each covered check, without repeats.
fn covered_pairs(checks: &[CheckResult]) -> String {
    let mut pairs: Vec<String> = Vec::new();
    for c in checks {
        if let Some(by) = c.covered_by {
            let p = format!("{} by {by}", c.name);
            if !pairs.contains(&p) {
                pairs.push(p);
            }
        }
    }
    pairs.join(", ")
}

impl RunVerdict {
    /// The verdict of a set of checks: failed if one failed; not verified if one was not
    /// applicable without a robust counterpart that was judged; else passed.
    pub fn of(checks: &[CheckResult]) -> Self {
        if checks.iter().any(|c| c.fails()) {
            RunVerdict::Failed
        } else if checks.iter().any(unjudged) {
            RunVerdict::NotVerified
        } else {
            RunVerdict::Passed
        }
    }

    /// The process exit code of `cfbs run`: 0 passed, 1 failed, 3 not verified (2 is bad input).
    pub fn exit_code(self) -> u8 {
        match self {
            RunVerdict::Passed => 0,
            RunVerdict::Failed => 1,
            RunVerdict::NotVerified => 3,
        }
    }

    /// The headline.
    pub fn headline(self, checks: &[CheckResult]) -> String {
        let na = checks.iter().filter(|c| unjudged(c)).count();
        let covered = checks.iter().filter(|c| c.covered_by.is_some()).count();
        match self {
            RunVerdict::Passed if covered == 0 => "all checks passed".into(),
            RunVerdict::Passed => format!(
                "passed: {covered} of {} checks do not apply to this run (outside their assumptions) and each was judged by its counterpart ({}); every check that applies passed",
                checks.len(),
                covered_pairs(checks)
            ),
            RunVerdict::Failed => format!(
                "A CHECK FAILED ({} of {})",
                checks.iter().filter(|c| c.fails()).count(),
                checks.len()
            ),
            RunVerdict::NotVerified => {
                let mut names: Vec<String> = checks.iter().filter(|c| unjudged(c)).map(|c| c.name.to_string()).collect();
                names.dedup();
                format!(
                    "NOT VERIFIED: no check failed, but {na} of {} checks could not conclude (outside the theorem's assumptions, or a guarantee too wide for the mission's tolerances: {})",
                    checks.len(),
                    names.join(", ")
                )
            }
        }
    }
}

/// What `report.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunReport {
    /// cfbs version that made it.
    pub cfbs_version: &'static str,
    /// Scenario name.
    pub scenario: String,
    /// Scenario file.
    pub file: String,
    /// Faults injected.
    pub faults: Vec<String>,
    /// Whether no check failed. `true` also when some checks were not applicable: a test
    /// that means "verified" asserts `verdict == RunVerdict::Passed`.
    pub passed: bool,
    /// Passed, failed or not verified.
    pub verdict: RunVerdict,
    /// Every check.
    pub checks: Vec<CheckResult>,
    /// Transitions between behaviors (the first activation is not one).
    pub switches: Vec<Switch>,
    /// Notes on how the checks were evaluated.
    pub notes: Vec<String>,
    /// Simulation figures.
    pub simulation: SimStats,
    /// Files written besides `report.json`.
    pub files: Vec<String>,
    /// Mission figures (AUV: tracking errors per behavior, saturation, arrivals).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mission: Option<crate::outcome::metrics::MissionMetrics>,
    /// The trace's rows, when the run was asked to keep them
    /// ([`crate::run::RunOptions::table`]); never in `report.json`.
    #[serde(skip)]
    pub table: Option<table::TraceTable>,
}

/// Why an output could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The file system refused.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error("{path}: cannot draw the figure: {reason}")]
    Draw {
        /// The figure's file.
        path: String,
        /// The plotting library's reason.
        reason: String,
    },
    /// Data could not be encoded.
    #[error("cannot encode {what}: {reason}")]
    Encode {
        /// What (e.g. `trace.csv`).
        what: &'static str,
        /// The encoder's reason.
        reason: String,
    },
    /// The destination is not a place a file may be written.
    #[error("{path}: {reason}")]
    Destination {
        /// The destination.
        path: String,
        /// Why.
        reason: String,
    },
}

impl OutputError {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        OutputError::Io {
            path: path.display().to_string(),
            source,
        }
    }

    /// An encoder's error on `what`.
    pub fn encode(what: &'static str, e: impl std::fmt::Display) -> Self {
        OutputError::Encode {
            what,
            reason: e.to_string(),
        }
    }
}

/// Checks, before any work, that `path` can take a file written by [`write_atomic`]: its
/// folder exists, and `path` is missing or a regular file (not a folder, a symlink or a
/// device, which a rename would replace).
pub fn check_destination(path: &Path) -> Result<(), OutputError> {
    let refuse = |reason: String| OutputError::Destination {
        path: path.display().to_string(),
        reason,
    };
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(refuse(format!("the folder {} does not exist", dir.display())));
    }
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(OutputError::io(path, e)),
        Ok(m) if m.file_type().is_file() => Ok(()),
        Ok(m) => Err(refuse(format!(
            "is a {}, not a regular file; refusing to replace it",
            if m.is_dir() {
                "folder"
            } else if m.file_type().is_symlink() {
                "symbolic link"
            } else {
                "special file"
            }
        ))),
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let mut tmp = tempfile::NamedTempFile::new_in(dir)?;
    tmp.write_all(bytes)?;
    tmp.flush()?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file().set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

impl RunReport {
    /// The Markdown report.
    pub fn markdown(&self) -> String {
        let mut s = format!("# cfbs report: {}\n\n", self.scenario);
        s += &format!("Scenario file: `{}`  \ncfbs {}\n\n", self.file, self.cfbs_version);
        if !self.faults.is_empty() {
            s += &format!("**Faults injected:** {}\n\n", self.faults.join(", "));
        }
        s += &format!("**Verdict: {}**\n\n", self.verdict.headline(&self.checks));
        s += "| check | behavior | result | details |\n|---|---|---|---|\n";
        for c in &self.checks {
            s += &format!(
                "| {} | {} | {} | {} |\n",
                c.name,
                c.behavior.as_deref().unwrap_or("-"),
                match c.status {
                    crate::checks::Status::Passed => "passed",
                    crate::checks::Status::Failed => "**FAILED**",
                    crate::checks::Status::OutsideAssumptions if c.covered_by.is_some() =>
                        "outside assumptions (judged by its robust counterpart)",
                    crate::checks::Status::OutsideAssumptions => "outside assumptions",
                },
                c.summary.replace('|', "\\|")
            );
        }
        if !self.switches.is_empty() {
            s += "\n## Switches\n\n| t (s) | from | to | V at start |\n|---|---|---|---|\n";
            for w in &self.switches {
                s += &format!("| {:.9} | {} | {} | {:.6e} |\n", w.t, w.from, w.to, w.v_at_start);
            }
        }
        if let Some(m) = &self.mission {
            s += &m.markdown();
        }
        if !self.notes.is_empty() {
            s += "\n## Notes\n\n";
            for n in &self.notes {
                s += &format!("- {n}\n");
            }
        }
        s += &format!(
            "\n## Simulation\n\n{} RK4 steps in {:.3} s ({:.0} steps/s).\n",
            self.simulation.steps, self.simulation.seconds, self.simulation.steps_per_second
        );
        let pngs: Vec<&String> = self.files.iter().filter(|f| f.ends_with(".png")).collect();
        if !pngs.is_empty() {
            s += "\n## Figures\n\n";
            for f in pngs {
                s += &format!("![{f}]({f})\n\n");
            }
        }
        s
    }
}
