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

/// Range checks shared by all profiles.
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

    /// Each `(key, value, min, max)`: finite and within `[min, max]`.
    pub fn ranges(&self, checks: &[(&str, f64, f64, f64)]) -> Result<(), ProfileError> {
        checks
            .iter()
            .try_for_each(|(key, value, min, max)| self.range(key, *value, *min, *max))
    }

    /// Finite and strictly positive.
    pub fn positive(&self, key: &str, value: f64) -> Result<(), ProfileError> {
        if !value.is_finite() {
            return Err(self.invalid(key, value, "must be a finite number".into()));
        }
        if value <= 0.0 {
            return Err(self.invalid(key, value, "must be greater than 0".into()));
        }
        Ok(())
    }

    /// Finite and ≥ 0.
    pub fn non_negative(&self, key: &str, value: f64) -> Result<(), ProfileError> {
        if !value.is_finite() {
            return Err(self.invalid(key, value, "must be a finite number".into()));
        }
        if value < 0.0 {
            return Err(self.invalid(key, value, "must not be negative".into()));
        }
        Ok(())
    }

    /// The tick length.
    pub fn dt_ns(&self, key: &str, dt_ns: u64) -> Result<(), ProfileError> {
        if !(MIN_DT_NS..=MAX_DT_NS).contains(&dt_ns) {
            return Err(ProfileError::Invalid {
                file: self.file.to_string(),
                key: key.to_string(),
                value: dt_ns.to_string(),
                why: format!("must lie in [{MIN_DT_NS}, {MAX_DT_NS}] ns"),
            });
        }
        Ok(())
    }
}

/// Shortest tick accepted, ns (10 µs: 100 kHz).
pub const MIN_DT_NS: u64 = 10_000;
/// Longest tick accepted, ns (50 ms: 20 Hz).
pub const MAX_DT_NS: u64 = 50_000_000;
