//! The tool's progress displays (on stderr; indicatif hides them when stderr is not a terminal).

use std::time::Duration;

/// A spinner with `message` and the elapsed time, ticking on its own while long work runs in one
/// call; hidden with `quiet`.
pub(crate) fn spinner(quiet: bool, message: String) -> indicatif::ProgressBar {
    let s = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new_spinner()
    };
    s.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    s.set_message(message);
    s.enable_steady_tick(Duration::from_millis(200));
    s
}

/// A bar over `steps` steps counted in `unit` (for example "solves"); hidden with `quiet`.
pub(crate) fn bar(quiet: bool, steps: usize, unit: &str) -> indicatif::ProgressBar {
    let b = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(steps as u64)
    };
    b.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{msg:>24}} [{{bar:30}}] {{pos}}/{{len}} {unit} ({{elapsed}})"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b
}

/// The library's [`Progress`](clip::imaging::progress::Progress) drawn as one bar: the stage's
/// name as its message, its units of work as its length; hidden with `quiet`, cleared when
/// dropped.
pub(crate) struct StageBar {
    bar: indicatif::ProgressBar,
}

impl StageBar {
    /// A bar counting `unit` (for example "steps"); hidden with `quiet`.
    pub(crate) fn new(quiet: bool, unit: &str) -> Self {
        StageBar {
            bar: bar(quiet, 1, unit),
        }
    }
}

impl clip::imaging::progress::Progress for StageBar {
    fn update(&mut self, stage: clip::imaging::progress::Stage, done: usize, total: usize) {
        if done == 0 {
            self.bar.set_message(stage.name());
            self.bar.set_length(total as u64);
        }
        self.bar.set_position(done as u64);
    }
}

impl Drop for StageBar {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}
