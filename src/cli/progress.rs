//! Progress on long work: an `indicatif` bar on stderr when it is a terminal, nothing
//! when it is piped or redirected (indicatif hides itself there), so scripts and logs
//! get only the result lines.

use indicatif::{ProgressBar, ProgressStyle};

/// A few named steps of one long job (a large render), shown as a bar with the current
/// step's name.
pub struct Steps {
    bar: ProgressBar,
    names: Vec<&'static str>,
}

impl Steps {
    /// A bar over `names` when `show` (the job is long enough to want one), else a
    /// hidden one; `println` still prints through either.
    pub fn new(show: bool, names: &[&'static str]) -> Steps {
        Steps::with_len(show, names, names.len() as u64)
    }

    /// A bar of `len` steps whose names are `names`, the last one naming every step
    /// from it on (the frames of a turntable).
    pub fn with_len(show: bool, names: &[&'static str], len: u64) -> Steps {
        let bar = if show {
            ProgressBar::new(len)
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg:20} {bar:30} {pos}/{len} {elapsed}")
                .expect("a valid progress template"),
        );
        bar.enable_steady_tick(std::time::Duration::from_millis(120));
        bar.set_message(names.first().copied().unwrap_or(""));
        Steps {
            bar,
            names: names.to_vec(),
        }
    }

    /// The current step is done; the next one starts.
    pub fn next(&self) {
        self.bar.inc(1);
        let at = self.bar.position() as usize;
        if let Some(name) = self.names.get(at) {
            self.bar.set_message(*name);
        }
    }

    /// Prints a line above the bar (or plainly, without one) on stderr.
    pub fn println(&self, line: &str) {
        if self.bar.is_hidden() {
            eprintln!("{line}");
        } else {
            self.bar.suspend(|| eprintln!("{line}"));
        }
    }

    /// Removes the bar, leaving the terminal as it was.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
