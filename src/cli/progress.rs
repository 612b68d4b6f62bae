//! Progress bars on standard error (indicatif): only when stderr is a
//! terminal ([`braidworm::progress::enabled`], set in [`super::dispatch`]);
//! in a pipe or CI log the commands print no progress at all, and nothing
//! of it ever goes to standard output.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::Duration;

/// The layout of every bar: what runs, time so far, the bar, the
/// estimated time left, the message (simulated time; cut to the
/// terminal's width).
pub const TEMPLATE: &str = "{prefix} {elapsed:>4} [{bar:24}] ETA {eta:>4}  {wide_msg}";

/// A bar of `len` steps on stderr with `prefix` (the command) and a first
/// `message`, hidden unless progress is on.
pub fn bar(prefix: &str, len: u64, message: String) -> ProgressBar {
    if !braidworm::progress::enabled() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(TEMPLATE) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(prefix.to_string());
    bar.set_message(message);
    // redraw (elapsed time, ETA) while a long chunk runs
    bar.enable_steady_tick(Duration::from_millis(250));
    bar
}

/// Units of simulated time on a bar: milliseconds.
pub fn ms(seconds: f64) -> u64 {
    (seconds * 1000.0).round().max(0.0) as u64
}

/// A bar over `duration` s of simulated time ([`set_time`]).
pub fn simulated(prefix: &str, duration: f64) -> ProgressBar {
    bar(prefix, ms(duration), time_message(0.0, duration))
}

/// Moves a [`simulated`] bar to simulated time `t` of `duration` s.
pub fn set_time(bar: &ProgressBar, t: f64, duration: f64) {
    if bar.is_hidden() {
        return;
    }
    bar.set_position(ms(t));
    bar.set_message(time_message(t, duration));
}

fn time_message(t: f64, duration: f64) -> String {
    format!("{t:.2}/{duration:.2} s simulated")
}
