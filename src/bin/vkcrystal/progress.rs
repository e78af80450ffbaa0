//! [`Progress`]: how long work (batches, turntables, figures, sweeps, long renders) reports
//! itself on stderr.

use std::time::{Duration, Instant};

/// Progress of long work on stderr: a bar (done, rate, time left) on a terminal, one plain
/// line a second otherwise (CI logs stay readable).
pub struct Progress {
    label: &'static str,
    unit: &'static str,
    bar: Option<indicatif::ProgressBar>,
    started: Instant,
    last_line: Option<Instant>,
    /// A render's bar: none until this long after the start, and none off a terminal.
    delay: Option<Duration>,
}

impl Progress {
    pub fn new(label: &'static str, unit: &'static str, total: u64) -> Self {
        use std::io::IsTerminal;
        Self {
            label,
            unit,
            bar: std::io::stderr()
                .is_terminal()
                .then(|| bar(label, unit, total)),
            started: Instant::now(),
            last_line: None,
            delay: None,
        }
    }

    /// A bar on a terminal that shows itself only once the work has taken `delay` (a render:
    /// most are done before a bar would help); nothing off a terminal.
    pub fn on_terminal_after(label: &'static str, unit: &'static str, delay: Duration) -> Self {
        Self {
            label,
            unit,
            bar: None,
            started: Instant::now(),
            last_line: None,
            delay: Some(delay),
        }
    }

    pub fn set(&mut self, done: u64, total: u64) {
        if let Some(delay) = self.delay {
            use std::io::IsTerminal;
            if self.bar.is_none() {
                if done == total
                    || self.started.elapsed() < delay
                    || !std::io::stderr().is_terminal()
                {
                    return;
                }
                // The early pieces may be background alone: a rate would mislead, so the bar
                // shows the share done and the time taken.
                let bar = indicatif::ProgressBar::new(total);
                bar.set_style(
                    indicatif::ProgressStyle::with_template(&format!(
                        "{} {{bar:30}} {{percent:>3}}% of {{len}} {}, {{elapsed}}",
                        self.label, self.unit
                    ))
                    .expect("a valid template"),
                );
                self.bar = Some(bar);
            }
        }
        if let Some(bar) = &self.bar {
            bar.set_length(total);
            bar.set_position(done);
            if done == total {
                bar.finish_and_clear();
            }
            return;
        }
        if done != total
            && self
                .last_line
                .is_some_and(|t| t.elapsed().as_secs_f64() < 1.0)
        {
            return;
        }
        self.last_line = Some(Instant::now());
        let rate = done as f64 / self.started.elapsed().as_secs_f64().max(1e-9);
        eprintln!(
            "vkcrystal {}: {done}/{total} {}, {rate:.1}/s, {:.0} s left",
            self.label,
            self.unit,
            (total - done) as f64 / rate.max(1e-9)
        );
    }
}

/// The terminal's bar: done, rate, time left.
fn bar(label: &str, unit: &str, total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{label} {{bar:30}} {{pos}}/{{len}} {unit}, {{per_sec}}, {{eta}} left"
        ))
        .expect("a valid template"),
    );
    bar
}

impl Drop for Progress {
    /// An interrupted bar is cleared before the error is printed.
    fn drop(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
