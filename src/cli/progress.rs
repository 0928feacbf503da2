//! Progress of a long batch on standard error (never standard output, which carries the
//! report): runs done of the total, the rate and the time left.
//!
//! On a terminal one line is redrawn (`\r`) at most twice a second. Otherwise (a log file, a
//! batch scheduler's output) a plain line is written every `AUVLAB_PROGRESS_SECS` seconds
//! (default 10, at least 0.5), and a last one at the end if the batch took that long.

use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Mode {
    /// Not at all.
    Off,
    /// One line redrawn in place.
    Terminal,
    /// A line every `every`.
    Lines {
        /// Time between lines.
        every: Duration,
    },
}

impl Mode {
    /// Terminal on a terminal; otherwise plain lines if `lines`, else nothing; `Off` if quiet.
    pub fn for_stderr(quiet: bool, lines: bool) -> Mode {
        if quiet {
            Mode::Off
        } else if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            Mode::Terminal
        } else if lines {
            let secs = std::env::var("AUVLAB_PROGRESS_SECS")
                .ok()
                .and_then(|s| s.trim().parse::<f64>().ok())
                .filter(|s| s.is_finite() && *s >= 0.0)
                .unwrap_or(10.0);
            Mode::Lines {
                every: Duration::from_secs_f64(secs),
            }
        } else {
            Mode::Off
        }
    }
}

/// Fewest seconds between two progress lines.
const MIN_GAP: Duration = Duration::from_millis(500);

/// The progress of one batch; `tick` may be called from any worker thread.
pub(super) struct Meter {
    label: String,
    /// Runs of the whole batch (or shard).
    total: usize,
    /// Runs already done before this process started (resumed).
    before: usize,
    mode: Mode,
    start: Instant,
    /// When a line was last written, if one was.
    last: Mutex<Option<Instant>>,
}

impl Meter {
    /// A meter for `total` runs of which `before` were done earlier.
    pub fn new(label: impl Into<String>, total: usize, before: usize, mode: Mode) -> Self {
        Meter {
            label: label.into(),
            total,
            before,
            mode,
            start: Instant::now(),
            last: Mutex::new(None),
        }
    }

    fn gap(&self) -> Duration {
        match self.mode {
            Mode::Lines { every } => every.max(MIN_GAP),
            _ => MIN_GAP,
        }
    }

    /// `done` runs have finished in this process.
    pub fn tick(&self, done: usize) {
        // The last run's line is `finish`'s.
        if self.mode == Mode::Off || self.before + done >= self.total {
            return;
        }
        let now = Instant::now();
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        let since = now.duration_since(last.unwrap_or(self.start));
        if since < self.gap() {
            return;
        }
        *last = Some(now);
        let line = self.line(done, now);
        if self.mode == Mode::Terminal {
            // \x1b[K clears what a longer earlier line left on the right.
            eprint!("\r{line}\x1b[K");
        } else {
            eprintln!("{line}");
        }
    }

    /// The batch has ended with `done` runs finished in this process.
    pub fn finish(&self, done: usize) {
        let now = Instant::now();
        let elapsed = now.duration_since(self.start);
        let line = format!(
            "{}: {}/{} runs in {}{}",
            self.label,
            self.before + done,
            self.total,
            duration(elapsed),
            rate(done, elapsed).map_or(String::new(), |r| format!(" ({r} runs/s)"))
        );
        match self.mode {
            Mode::Off => {}
            Mode::Terminal => eprintln!("\r{line}\x1b[K"),
            Mode::Lines { every } => {
                let printed = self.last.lock().map_or(true, |l| l.is_some());
                if printed || elapsed >= every {
                    eprintln!("{line}");
                }
            }
        }
    }

    fn line(&self, done: usize, now: Instant) -> String {
        let elapsed = now.duration_since(self.start);
        let all = self.before + done;
        let pct = if self.total == 0 {
            100.0
        } else {
            100.0 * all as f64 / self.total as f64
        };
        let mut s = format!("{}: {all}/{} runs ({pct:.1} %)", self.label, self.total);
        if let Some(r) = rate(done, elapsed) {
            let left = self.total.saturating_sub(all) as f64 * elapsed.as_secs_f64() / done as f64;
            s.push_str(&format!(
                ", {r} runs/s, {} left",
                duration(Duration::from_secs_f64(left))
            ));
        }
        s
    }
}

/// Runs per second, with about three significant digits; `None` before the first run.
fn rate(done: usize, elapsed: Duration) -> Option<String> {
    let secs = elapsed.as_secs_f64();
    if done == 0 || secs <= 0.0 {
        return None;
    }
    let r = done as f64 / secs;
    Some(if r >= 100.0 {
        format!("{r:.0}")
    } else if r >= 10.0 {
        format!("{r:.1}")
    } else {
        format!("{r:.2}")
    })
}

/// `2 h 05 min`, `3 min 12 s`, `12 s`, `0.4 s`.
fn duration(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 10.0 {
        return format!("{s:.1} s");
    }
    let s = s.round() as u64;
    match (s / 3600, (s % 3600) / 60, s % 60) {
        (0, 0, sec) => format!("{sec} s"),
        (0, min, sec) => format!("{min} min {sec:02} s"),
        (h, min, _) => format!("{h} h {min:02} min"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_says_done_of_total_rate_and_time_left() {
        let m = Meter::new("sweep", 100, 20, Mode::Off);
        let line = m.line(10, m.start + Duration::from_secs(5));
        assert_eq!(line, "sweep: 30/100 runs (30.0 %), 2.00 runs/s, 35 s left");
        assert_eq!(duration(Duration::from_secs(7325)), "2 h 02 min");
        assert_eq!(duration(Duration::from_secs(192)), "3 min 12 s");
        assert_eq!(m.line(0, m.start), "sweep: 20/100 runs (20.0 %)");
    }
}
