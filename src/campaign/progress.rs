//! Progress of a campaign on stderr: a bar with rate and ETA (indicatif) on a terminal,
//! plain lines (every 5 % or 10 s) otherwise, nothing when off; or each finished mission
//! told to a caller's function (a notebook's progress bar).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A caller's function told `(missions done, missions in all)` after each mission.
pub type Report = Arc<dyn Fn(u64, u64) + Send + Sync>;

/// How progress is shown.
#[derive(Clone)]
pub enum Mode {
    /// A bar on a terminal, lines otherwise.
    Auto,
    /// Nothing (library use, tests).
    Off,
    /// Each finished mission told to a function (from the thread that ran it).
    Report(Report),
}

impl std::fmt::Debug for Mode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Mode::Auto => "Auto",
            Mode::Off => "Off",
            Mode::Report(_) => "Report",
        })
    }
}

/// A campaign's progress.
pub struct Progress {
    bar: Option<ProgressBar>,
    lines: bool,
    report: Option<Report>,
    total: u64,
    done: AtomicU64,
    start: Instant,
    last: Mutex<(Instant, u64)>,
}

impl Progress {
    /// Progress over `total` missions.
    pub fn new(mode: Mode, total: u64) -> Progress {
        let tty = std::io::stderr().is_terminal();
        let auto = matches!(mode, Mode::Auto);
        let bar = (auto && tty).then(|| {
            let b = ProgressBar::new(total);
            let style = ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} missions, {per_sec}, ETA {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            b.set_style(style.progress_chars("=> "));
            b
        });
        let now = Instant::now();
        Progress {
            bar,
            lines: auto && !tty,
            report: match mode {
                Mode::Report(f) => Some(f),
                _ => None,
            },
            total,
            done: AtomicU64::new(0),
            start: now,
            last: Mutex::new((now, 0)),
        }
    }

    /// One mission finished.
    pub fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(b) = &self.bar {
            b.inc(1);
        }
        if let Some(f) = &self.report {
            f(done, self.total);
        }
        if !self.lines {
            return;
        }
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        let step = (self.total / 20).max(1);
        if done == self.total || done >= last.1 + step || last.0.elapsed() >= Duration::from_secs(10) {
            let secs = self.start.elapsed().as_secs_f64();
            let rate = done as f64 / secs.max(1e-9);
            let eta = (self.total - done) as f64 / rate.max(1e-9);
            eprintln!(
                "campaign: {done}/{} missions, {rate:.1} missions/s, {secs:.0} s elapsed, ETA {eta:.0} s",
                self.total
            );
            *last = (Instant::now(), done);
        }
    }

    /// The campaign ended.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish();
        }
    }
}
