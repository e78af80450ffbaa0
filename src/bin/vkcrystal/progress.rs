//! [`Progress`]: how long work (batches, turntables, figures, sweeps) reports itself on stderr.

use std::time::Instant;

/// Progress of long work on stderr: a bar (done, rate, time left) on a terminal, one plain
/// line a second otherwise (CI logs stay readable).
pub struct Progress {
    label: &'static str,
    unit: &'static str,
    bar: Option<indicatif::ProgressBar>,
    started: Instant,
    last_line: Option<Instant>,
}

impl Progress {
    pub fn new(label: &'static str, unit: &'static str, total: u64) -> Self {
        use std::io::IsTerminal;
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{label} {{bar:30}} {{pos}}/{{len}} {unit}, {{per_sec}}, {{eta}} left"
                ))
                .expect("a valid template"),
            );
            bar
        });
        Self {
            label,
            unit,
            bar,
            started: Instant::now(),
            last_line: None,
        }
    }

    pub fn set(&mut self, done: u64, total: u64) {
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
