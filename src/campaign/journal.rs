//! A campaign's journal: each mission's record, listing and step count, appended as the
//! mission completes, to a hidden file beside the output folder
//! ([`crate::report::staging::Staging::journal_path`]). A campaign killed part way (a
//! preempted cluster job) continues with `--resume` where it stopped and ends with the
//! summary and records of an uninterrupted run. The first line says which campaign, shard,
//! faults and cfbs version it is of; a last line cut off by the kill is dropped (its mission
//! runs again). The journal is removed once the output folder is written.

use super::error::CampaignError;
use super::generator::Case;
use super::shard::Shard;
use super::summary::MissionResult;
use crate::report::OutputError;
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What a journal is of: a resume continues only the same run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// The campaign's digest.
    pub digest: String,
    /// The probed faults.
    pub faults: Vec<String>,
    /// The shard.
    pub shard: Shard,
    /// Whether failures are shrunk.
    pub shrink: bool,
    /// The cfbs version.
    pub cfbs_version: String,
}

/// One completed mission.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    /// Its record.
    pub record: MissionResult,
    /// Its listing, if it is listed.
    pub case: Option<Case>,
    /// Integration steps it took.
    pub steps: u64,
}

/// An open journal.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
}

fn io(path: &Path, e: std::io::Error) -> CampaignError {
    CampaignError::Output(OutputError::io(path, e))
}

impl Journal {
    /// Opens the journal at `path` for `header`. With `resume`, returns the entries of the
    /// journal there (none when there is none; an error naming the field when it is of
    /// another run); without, starts an empty one.
    pub fn open(path: &Path, header: &Header, resume: bool) -> Result<(Journal, Vec<Entry>), CampaignError> {
        let mut entries = Vec::new();
        let mut keep = 0usize;
        if resume {
            match crate::input::read_bytes_unlinked(path) {
                Ok(bytes) => {
                    (entries, keep) = read(path, &bytes, header)?;
                }
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(io(path, e)),
            }
        }
        let mut file = File::options()
            .create(true)
            .write(true)
            .truncate(false)
            .open(path)
            .map_err(|e| io(path, e))?;
        if keep == 0 {
            file.set_len(0).map_err(|e| io(path, e))?;
            let mut line = serde_json::to_vec(header).map_err(|e| CampaignError::Output(OutputError::encode("journal", e)))?;
            line.push(b'\n');
            file.write_all(&line).map_err(|e| io(path, e))?;
        } else {
            // drop a last line the kill cut off
            file.set_len(keep as u64).map_err(|e| io(path, e))?;
        }
        use std::io::Seek;
        file.seek(std::io::SeekFrom::End(0)).map_err(|e| io(path, e))?;
        Ok((
            Journal {
                path: path.to_path_buf(),
                file: Mutex::new(file),
            },
            entries,
        ))
    }

    /// Appends one completed mission (one line, written whole).
    pub fn append(&self, e: &Entry) -> Result<(), CampaignError> {
        let mut line = serde_json::to_vec(e).map_err(|e| CampaignError::Output(OutputError::encode("journal", e)))?;
        line.push(b'\n');
        let mut f = self.file.lock().unwrap_or_else(|p| p.into_inner());
        f.write_all(&line).map_err(|e| io(&self.path, e))
    }
}

/// The entries of journal `bytes` and the length of its whole lines; the header must be
/// `header`.
fn read(path: &Path, bytes: &[u8], header: &Header) -> Result<(Vec<Entry>, usize), CampaignError> {
    let refuse = |why: String| CampaignError::Spec {
        file: path.display().to_string(),
        error: crate::scenario::FieldError::new("--resume", why),
    };
    let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let mut lines = bytes[..whole].split(|&b| b == b'\n').filter(|l| !l.is_empty());
    let Some(first) = lines.next() else {
        return Ok((Vec::new(), 0));
    };
    let theirs: Header = serde_json::from_slice(first).map_err(|e| refuse(format!("line 1 is not a journal's header: {e}")))?;
    if theirs != *header {
        return Err(refuse(format!(
            "the journal is of another run (digest {}, shard {}, faults {:?}, shrink {}, cfbs {}); run without --resume to start again",
            super::common::short(&theirs.digest),
            theirs.shard,
            theirs.faults,
            theirs.shrink,
            theirs.cfbs_version
        )));
    }
    let mut entries: Vec<Entry> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for (k, line) in lines.enumerate() {
        let e: Entry = serde_json::from_slice(line).map_err(|e| refuse(format!("line {}: {e}", k + 2)))?;
        if !header.shard.includes(e.record.index) || !seen.insert(e.record.index) {
            return Err(refuse(format!(
                "line {}: mission {} is not one this run has left to do",
                k + 2,
                e.record.index
            )));
        }
        entries.push(e);
    }
    Ok((entries, whole))
}
