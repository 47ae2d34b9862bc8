//! Progress of a campaign on stderr: a bar with rate and ETA (indicatif) on a terminal,
//! plain lines (every 5 % or 10 s) otherwise, nothing when off.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// A bar on a terminal, lines otherwise.
    Auto,
    /// Nothing (library use, tests).
    Off,
}

/// A campaign's progress.
pub struct Progress {
    bar: Option<ProgressBar>,
    lines: bool,
    total: u64,
    done: AtomicU64,
    start: Instant,
    last: Mutex<(Instant, u64)>,
}

impl Progress {
    /// Progress over `total` missions.
    pub fn new(mode: Mode, total: u64) -> Progress {
        let tty = std::io::stderr().is_terminal();
        let bar = (mode == Mode::Auto && tty).then(|| {
            let b = ProgressBar::new(total);
            let style = ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} missions, {per_sec}, ETA {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            b.set_style(style.progress_chars("=> "));
            b
        });
        let now = Instant::now();
        Progress {
            bar,
            lines: mode == Mode::Auto && !tty,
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
