//! What every profile shares: its error type, TOML parsing with errors
//! that name the file, line, table and key, the `[sim]` table and the range
//! checks of its values.

use rt_core::cueing::validate::show;
use serde::Deserialize;
use thiserror::Error;

/// A profile could not be loaded.
#[derive(Debug, Error)]
pub enum ProfileError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// File.
        file: String,
        /// OS error.
        source: std::io::Error,
    },
    /// TOML syntax, an unknown or missing key, a wrong type.
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        /// File.
        file: String,
        /// 1-based line of the offending key or table.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was wrong, naming the key.
        message: String,
    },
    /// A value is out of range or not finite.
    #[error("{file}: `{key}` = {value}: {why}")]
    Invalid {
        /// File.
        file: String,
        /// Dotted key path (`vehicle.body_mass_kg`).
        key: String,
        /// The value as given.
        value: String,
        /// What is allowed.
        why: String,
    },
    /// A platform profile's numbers do not make a usable platform.
    #[error("{file}: `{key}`: {message}")]
    Platform {
        /// File.
        file: String,
        /// Dotted key.
        key: String,
        /// What is wrong, with the values.
        message: String,
    },
    /// Neither a bundled name nor a file that exists.
    #[error("`{spec}`: no bundled {what} of that name and no such file (bundled: {bundled})")]
    NotFound {
        /// What was asked for.
        spec: String,
        /// "profile" or "platform".
        what: &'static str,
        /// The bundled names, comma-separated.
        bundled: String,
    },
    /// The `model` key names no known model.
    #[error("{file}: `model` = \"{model}\": unknown model (known: mfu, bm21, ags17, ww4)")]
    UnknownModel {
        /// File.
        file: String,
        /// The name given.
        model: String,
    },
}

/// `[sim]`: executive settings.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimSettings {
    /// Tick length, ns (integer: sim time is tick · dt_ns).
    pub dt_ns: u64,
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

/// Reads a profile or platform file, or names the bundled ones when `spec`
/// is neither one of them nor a file.
pub(crate) fn read_spec(
    spec: &str,
    what: &'static str,
    bundled: &[(&str, &str)],
) -> Result<String, ProfileError> {
    std::fs::read_to_string(spec).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            ProfileError::NotFound {
                spec: spec.to_string(),
                what,
                bundled: bundled
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", "),
            }
        } else {
            ProfileError::Io {
                file: spec.to_string(),
                source,
            }
        }
    })
}

pub(crate) fn parse_error(file: &str, text: &str, e: toml::de::Error) -> ProfileError {
    let (line, column) = e.span().map_or((0, 0), |s| line_col(text, s.start));
    let mut message = e.message().trim().to_string();
    if let Some(span) = e.span() {
        // Name the table the error is in, when toml did not.
        let start = span.start.min(text.len());
        let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
        let upto = &text[..line_end];
        // Name the key too when the error is on a `key = value` line and
        // toml did not (a wrong type, a duplicate).
        let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        if let Some((key, _)) = text[line_start..line_end].split_once('=') {
            let key = key.trim();
            let bare = !key.is_empty()
                && key
                    .bytes()
                    .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-' || b == b'.');
            if bare && !message.contains(&format!("`{key}`")) {
                message = format!("`{key}`: {message}");
            }
        }
        if let Some(table) = upto.lines().rev().find(|l| l.trim_start().starts_with('[')) {
            message = format!("in {}: {message}", table.trim());
        }
    }
    ProfileError::Parse {
        file: file.to_string(),
        line,
        column,
        message,
    }
}

/// Deserialises `text` into `T`, mapping errors to [`ProfileError::Parse`].
pub(crate) fn parse_as<T: for<'de> Deserialize<'de>>(
    file: &str,
    text: &str,
) -> Result<T, ProfileError> {
    toml::from_str::<T>(text).map_err(|e| parse_error(file, text, e))
}

/// A range that other keys set (each key's own range is in its table:
/// [`crate::keys`]).
pub(crate) struct Check<'a> {
    pub file: &'a str,
}

impl Check<'_> {
    fn invalid(&self, key: &str, value: f64, why: String) -> ProfileError {
        ProfileError::Invalid {
            file: self.file.to_string(),
            key: key.to_string(),
            value: show(value),
            why,
        }
    }

    /// Finite and within `[min, max]`.
    pub fn range(&self, key: &str, value: f64, min: f64, max: f64) -> Result<(), ProfileError> {
        if !value.is_finite() {
            return Err(self.invalid(key, value, "must be a finite number".into()));
        }
        if value < min || value > max {
            return Err(self.invalid(
                key,
                value,
                format!("must lie in [{}, {}]", show(min), show(max)),
            ));
        }
        Ok(())
    }
}

/// Shortest tick accepted, ns (10 µs: 100 kHz).
pub const MIN_DT_NS: u64 = 10_000;
/// Longest tick accepted, ns (50 ms: 20 Hz).
pub const MAX_DT_NS: u64 = 50_000_000;
