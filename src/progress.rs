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
