//! Progress bars for long runs: drawn on a terminal, silent otherwise (CI, pipes).

use indicatif::{ProgressBar, ProgressStyle};

/// Steps of a bar: fractions are shown in tenths of a percent.
const STEPS: u64 = 1000;

/// A bar labelled `label`, drawn on stderr only when it is a terminal.
pub fn bar(label: &str) -> ProgressBar {
    let bar = ProgressBar::new(STEPS);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>15} [{bar:40}] {percent:>3}% {elapsed_precise} (eta {eta})",
        )
        .expect("the template is valid")
        .progress_chars("=> "),
    );
    bar.set_prefix(label.to_string());
    bar
}

/// Set the fraction done, 0..=1.
pub fn set(bar: &ProgressBar, fraction: f64) {
    bar.set_position((fraction.clamp(0.0, 1.0) * STEPS as f64) as u64);
}
