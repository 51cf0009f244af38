//! Progress bars on stderr (`indicatif`), drawn only when stderr is a
//! terminal: piped or redirected, a long job prints nothing but its result.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar for `what`, showing `count` (e.g. `{pos}/{len} cases`); hidden
/// unless stderr is a terminal (indicatif's stderr target checks).
fn styled(what: &str, count: &str) -> ProgressBar {
    let b = ProgressBar::new(0);
    let style = ProgressStyle::with_template(&format!(
        "{what} [{{bar:30}}] {count}, {{elapsed_precise}}, ETA {{eta}}"
    ))
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .progress_chars("#>-");
    b.set_style(style);
    b
}

/// A bar counting `unit`s.
pub fn bar(what: &str, unit: &str) -> ProgressBar {
    styled(what, &format!("{{pos}}/{{len}} {unit}"))
}

/// A bar over a recording's sim time (ns), shown as a share.
pub fn time_bar(what: &str) -> ProgressBar {
    styled(what, "{percent} % of the recording")
}

/// The callback that moves `b` to (done, total).
pub fn callback(b: &ProgressBar) -> impl Fn(u64, u64) + Sync + '_ {
    move |done, total| {
        if b.length() != Some(total) {
            b.set_length(total);
        }
        b.set_position(done);
    }
}
